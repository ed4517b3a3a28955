#pragma once
// Skeleton sessions made in code for tests: a standing person with every keypoint, and sessions of
// lists at a tracker's rate with its latency, each list's bodies chosen by a function of time (so a
// test can drop, move, swap or duplicate people per list).

#include "perception/skeleton_session.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace dynzone::test {

/// A standing person with every keypoint, chest axis at (x, y) on the floor, facing +x.
inline perception::Skeleton standing_person(double x_m, double y_m, std::int32_t body_id = 0) {
  using perception::Coco18;
  perception::Skeleton s;
  s.body_id = body_id;
  auto set = [&](Coco18 k, double dx, double dy, double z) {
    s.p_m[perception::index(k)] = Eigen::Vector3d(x_m + dx, y_m + dy, z);
    s.confidence[perception::index(k)] = 0.9;
  };
  set(Coco18::kNose, 0.1, 0.0, 1.65);
  set(Coco18::kNeck, 0.0, 0.0, 1.50);
  set(Coco18::kRightShoulder, 0.0, -0.2, 1.45);
  set(Coco18::kRightElbow, 0.0, -0.25, 1.15);
  set(Coco18::kRightWrist, 0.2, -0.25, 1.0);
  set(Coco18::kLeftShoulder, 0.0, 0.2, 1.45);
  set(Coco18::kLeftElbow, 0.0, 0.25, 1.15);
  set(Coco18::kLeftWrist, 0.2, 0.25, 1.0);
  set(Coco18::kRightHip, 0.0, -0.1, 0.95);
  set(Coco18::kLeftHip, 0.0, 0.1, 0.95);
  set(Coco18::kRightEar, 0.0, -0.08, 1.62);
  set(Coco18::kLeftEar, 0.0, 0.08, 1.62);
  return s;
}

/// A list in the base frame with one valid person 2 m in front of the robot: every keypoint
/// present, stacked up a vertical line (what the skeleton checks accept, nothing more).
inline perception::SkeletonList one_valid_list(std::int64_t utime_us = 0) {
  perception::SkeletonList l;
  l.utime_us = l.capture_utime_us = utime_us;
  l.frame_id = "panda_link0";
  perception::Skeleton body;
  for (int k = 0; k < perception::kNumCoco18; ++k) {
    body.p_m[k] = Eigen::Vector3d(2.0, 0.0, 1.0 + 0.03 * k);
    body.confidence[k] = 1.0;
  }
  l.bodies.push_back(body);
  return l;
}

/// `n` lists at `rate_hz` from log time 1e15 µs (a plausible epoch), captured latency_us before
/// they were logged; list i holds bodies(i, t_i) with t_i = i / rate_hz.
inline perception::SkeletonSession tracker_session(int n, double rate_hz, std::int64_t latency_us,
                                                   const std::function<std::vector<perception::Skeleton>(int, double)>& bodies,
                                                   const std::string& frame = "panda_link0") {
  perception::SkeletonSession s;
  const std::int64_t t0_us = 1'000'000'000'000'000;
  for (int i = 0; i < n; ++i) {
    perception::SessionSkeletons e;
    const double t_s = i / rate_hz;
    e.log_utime_us = t0_us + static_cast<std::int64_t>(std::llround(1e6 * t_s));
    e.list.utime_us = e.log_utime_us;
    e.list.capture_utime_us = e.log_utime_us - latency_us;
    e.list.frame_id = frame;
    e.list.bodies = bodies(i, t_s);
    s.skeletons.push_back(std::move(e));
  }
  return s;
}

}  // namespace dynzone::test
