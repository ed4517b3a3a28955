// BVH -> COCO-18 skeleton lists (perception/bvh_to_coco.hpp) on the real CMU walks: rigid
// bones after resampling, the documented frames and placement, latency, seeded noise.
#include "perception/bvh_to_coco.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace dynzone::perception {
namespace {

const std::string kMocap = std::string(DYNZONE_THIRD_PARTY_DIR) + "/mocap/cmu-131/";

Bvh load_trimmed(const std::string& name) {
  Bvh bvh = load_bvh(kMocap + name);
  trim_trailing_duplicate_frames(bvh);
  return bvh;
}

Eigen::Vector3d mid_hip(const Skeleton& s) { return 0.5 * (s.at(Coco18::kRightHip) + s.at(Coco18::kLeftHip)); }

TEST(BvhToCoco, BoneLengthsStayWithinAMillimetreAtTheCameraRate) {
  // Pairs that one rigid BVH bone (or the head's frame) links. Neck-shoulder and nose-neck are
  // not rigid: the collar, lower-neck and head joints turn between them.
  const std::pair<Coco18, Coco18> bones[] = {{Coco18::kRightShoulder, Coco18::kRightElbow},
                                             {Coco18::kRightElbow, Coco18::kRightWrist},
                                             {Coco18::kLeftShoulder, Coco18::kLeftElbow},
                                             {Coco18::kLeftElbow, Coco18::kLeftWrist},
                                             {Coco18::kRightHip, Coco18::kRightKnee},
                                             {Coco18::kRightKnee, Coco18::kRightAnkle},
                                             {Coco18::kLeftHip, Coco18::kLeftKnee},
                                             {Coco18::kLeftKnee, Coco18::kLeftAnkle},
                                             {Coco18::kRightHip, Coco18::kLeftHip},
                                             {Coco18::kRightEar, Coco18::kLeftEar},
                                             {Coco18::kNose, Coco18::kRightEar},
                                             {Coco18::kRightEye, Coco18::kLeftEye}};
  for (const char* name : {"scaled_131_01.bvh", "scaled_131_02.bvh", "scaled_131_03.bvh"}) {
    const std::vector<SkeletonList> lists = bvh_to_skeletons(load_trimmed(name), {});
    for (const auto& [a, b] : bones) {
      double lo = INFINITY, hi = 0.0;
      for (const SkeletonList& l : lists) {
        const double d = (l.bodies[0].at(a) - l.bodies[0].at(b)).norm();
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
      EXPECT_LT(hi - lo, 1e-3) << name << " " << coco18_name(index(a)) << "-" << coco18_name(index(b));
      EXPECT_GT(lo, 0.03) << name << " " << coco18_name(index(a)) << "-" << coco18_name(index(b));
    }
  }
}

TEST(BvhToCoco, FrameCountsAtTheCameraRate) {
  // 131_01: 994 frames after trimming = 993/120 s = 8.275 s -> 249 lists at 30 Hz (t = 0 .. 8.267 s).
  const Bvh bvh = load_trimmed("scaled_131_01.bvh");
  EXPECT_EQ(bvh_to_skeletons(bvh, {}).size(), 249u);
  BvhSessionParams p;
  p.rate_hz = 15.0;
  EXPECT_EQ(bvh_to_skeletons(bvh, p).size(), 125u);
  p.rate_hz = 1.0 / bvh.frame_time_s;  // the capture rate (the file says 0.008333 s): exactly the BVH frames
  EXPECT_EQ(bvh_to_skeletons(bvh, p).size(), 994u);
  EXPECT_EQ(bvh_to_skeletons(load_trimmed("scaled_131_03.bvh"), {}).size(), 276u);  // 1101/120 s
}

TEST(BvhToCoco, TheWalkerCoversAboutFourAndAHalfMetres) {
  // data/third_party/mocap/cmu-131/README.md: in 131_01 the walker covers about 4.5 m, in 131_02 about 2 m.
  // Measured on the floor at 10 Hz (finer sampling adds the sway of every step): the BVH root,
  // and the COCO mid-hip, which sits a few cm in front of the root and so also swings with the
  // pelvis' turns.
  std::vector<BvhLocalPose> poses;
  std::vector<Eigen::Isometry3d> X;
  for (const auto& [name, expected_m] : {std::pair{"scaled_131_01.bvh", 4.5}, std::pair{"scaled_131_02.bvh", 2.0}}) {
    const Bvh bvh = load_trimmed(name);
    double root_m = 0.0, hip_m = 0.0;
    Eigen::Vector2d last = Eigen::Vector2d::Zero();
    for (double t = 0.0; t <= bvh.duration_s(); t += 0.1) {
      bvh_local_poses(bvh, t, poses);
      bvh_forward_kinematics(bvh, poses, X);
      const Eigen::Vector2d floor(X[0].translation().x(), X[0].translation().z());
      if (t > 0.0) root_m += (floor - last).norm();
      last = floor;
    }
    BvhSessionParams p;
    p.rate_hz = 10.0;
    const std::vector<SkeletonList> lists = bvh_to_skeletons(bvh, p);
    for (std::size_t k = 1; k < lists.size(); ++k)
      hip_m += (mid_hip(lists[k].bodies[0]) - mid_hip(lists[k - 1].bodies[0])).head<2>().norm();
    EXPECT_NEAR(root_m, expected_m, 0.05 * expected_m) << name;
    EXPECT_GT(hip_m, root_m) << name;
    EXPECT_LT(hip_m, 1.1 * root_m) << name;
  }
}

TEST(BvhToCoco, ZIsUpAndTheWalkHeadsAlongPlusX) {
  const std::vector<SkeletonList> lists = bvh_to_skeletons(load_trimmed("scaled_131_02.bvh"), {});
  const Skeleton& first = lists.front().bodies[0];
  // A small subject (about 1.45-1.5 m): nose 1.2-1.45 m above the floor, ankles below 0.15 m.
  EXPECT_GT(first.at(Coco18::kNose).z(), 1.2);
  EXPECT_LT(first.at(Coco18::kNose).z(), 1.45);
  EXPECT_LT(first.at(Coco18::kLeftAnkle).z(), 0.15);
  EXPECT_GT(first.at(Coco18::kNeck).z(), mid_hip(first).z() + 0.3);
  // Facing +X: the nose is in front of the neck, the left shoulder on +Y.
  EXPECT_GT(first.at(Coco18::kNose).x() - first.at(Coco18::kNeck).x(), 0.02);
  EXPECT_GT(first.at(Coco18::kLeftShoulder).y(), first.at(Coco18::kRightShoulder).y() + 0.2);
  // The walk (about 1.7 m net) goes along +X and starts at the origin.
  const Eigen::Vector3d d = mid_hip(lists.back().bodies[0]) - mid_hip(first);
  EXPECT_GT(d.x(), 1.5);
  EXPECT_LT(std::abs(d.y()), 0.2);
  EXPECT_LT(mid_hip(first).head<2>().norm(), 0.1);  // the mid-hip is a few cm from the root
  EXPECT_EQ(lists.front().frame_id, "panda_link0");
  EXPECT_EQ(lists.front().source, SkeletonSource::kSimulation);
}

TEST(BvhToCoco, PlacementIsARigidMotionOfTheWalkFrame) {
  const Bvh bvh = load_trimmed("scaled_131_01.bvh");
  const std::vector<SkeletonList> at_origin = bvh_to_skeletons(bvh, {});
  BvhSessionParams p;
  p.place = {2.9, 0.9, std::numbers::pi * 0.8};
  const std::vector<SkeletonList> placed = bvh_to_skeletons(bvh, p);
  ASSERT_EQ(placed.size(), at_origin.size());
  const Eigen::Matrix3d R = Eigen::AngleAxisd(p.place.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double worst_m = 0.0;
  for (std::size_t i = 0; i < placed.size(); ++i)
    for (int k = 0; k < kNumCoco18; ++k) {
      const Eigen::Vector3d expected = R * at_origin[i].bodies[0].p_m[static_cast<std::size_t>(k)] + Eigen::Vector3d(2.9, 0.9, 0);
      worst_m = std::max(worst_m, (placed[i].bodies[0].p_m[static_cast<std::size_t>(k)] - expected).norm());
    }
  EXPECT_LT(worst_m, 1e-12);
}

TEST(BvhToCoco, LatencyShiftsThePublishTime) {
  BvhSessionParams p;
  p.latency_s = 0.085;
  p.start_utime_us = 1'000'000;
  const std::vector<SkeletonList> lists = bvh_to_skeletons(load_trimmed("scaled_131_02.bvh"), p);
  for (std::size_t k = 0; k < lists.size(); ++k) {
    EXPECT_EQ(lists[k].capture_utime_us, 1'000'000 + std::llround(static_cast<double>(k) * 1e6 / 30.0));
    EXPECT_EQ(lists[k].utime_us - lists[k].capture_utime_us, 85'000);
  }
}

TEST(BvhToCoco, NoiseIsSeededGaussian) {
  const Bvh bvh = load_trimmed("scaled_131_02.bvh");
  const std::vector<SkeletonList> clean = bvh_to_skeletons(bvh, {});
  BvhSessionParams p;
  p.noise_sigma_m = 0.02;
  p.seed = 42;
  const std::vector<SkeletonList> a = bvh_to_skeletons(bvh, p), b = bvh_to_skeletons(bvh, p);
  p.seed = 43;
  const std::vector<SkeletonList> c = bvh_to_skeletons(bvh, p);
  double sum = 0.0, sum2 = 0.0, n = 0.0;
  bool differs = false;
  for (std::size_t i = 0; i < clean.size(); ++i)
    for (std::size_t k = 0; k < kNumCoco18; ++k) {
      const Eigen::Vector3d e = a[i].bodies[0].p_m[k] - clean[i].bodies[0].p_m[k];
      sum += e.sum();
      sum2 += e.squaredNorm();
      n += 3;
      EXPECT_EQ(a[i].bodies[0].p_m[k], b[i].bodies[0].p_m[k]);
      differs |= a[i].bodies[0].p_m[k] != c[i].bodies[0].p_m[k];
    }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * 0.02 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.02, 0.02 * 0.03);  // n = 33,804 samples: sd of the estimate about 0.4 %
  EXPECT_TRUE(differs);
}

TEST(BvhToCoco, BadParametersAndMissingJointsAreNamed) {
  const Bvh bvh = load_trimmed("scaled_131_02.bvh");
  const auto error_of = [&bvh](const BvhSessionParams& p) -> std::string {
    try {
      (void)bvh_to_skeletons(bvh, p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  BvhSessionParams p;
  p.rate_hz = 0.0;
  EXPECT_EQ(error_of(p), "rate_hz = 0.000000 must be in (0.000000, 1000.000000]");
  p = {};
  p.latency_s = -0.1;
  EXPECT_NE(error_of(p).find("latency_s = -0.100000 must be in [0"), std::string::npos);
  p = {};
  p.noise_sigma_m = NAN;
  EXPECT_NE(error_of(p).find("noise_sigma_m = nan"), std::string::npos);
  p = {};
  p.place.yaw_rad = INFINITY;
  EXPECT_NE(error_of(p).find("placement"), std::string::npos);
  p = {};
  p.mapping.left_wrist = "LWrist";
  EXPECT_EQ(error_of(p), "BVH has no joint 'LWrist' (needed for LWrist)");
  p = {};
  p.mapping.head = "Neck";
  EXPECT_EQ(error_of(p), "BVH joint 'Neck' has no End Site (the top of the head)");
}

}  // namespace
}  // namespace dynzone::perception
