#include "perception/recorded_human.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dynzone::perception {
namespace {

Capsule transformed(const Capsule& c, const Eigen::Isometry3d& X) { return {{X * c.axis.a_m, X * c.axis.b_m}, c.radius_m}; }

}  // namespace

RecordedHuman::RecordedHuman(const perception::SkeletonSession& session, const RecordedHumanParams& params)
    : params_(params), tracker_(params.tracker) {
  params_.body.validate();
  if (session.skeletons.empty()) throw std::invalid_argument("the session holds no valid skeleton list");
  const std::int64_t t0_us = session.skeletons.front().log_utime_us;
  frames_.reserve(session.skeletons.size());
  for (size_t i = 0; i < session.skeletons.size(); ++i) {
    const perception::SessionSkeletons& s = session.skeletons[i];
    const perception::SkeletonList& list = s.list;
    auto plausible = [](std::int64_t t_us) { return t_us >= 0 && t_us < perception::kLatestLogTime_us; };
    if (!plausible(s.log_utime_us) || !plausible(list.utime_us) || !plausible(list.capture_utime_us))
      throw std::invalid_argument("skeleton list " + std::to_string(i) + ": a time stamp (log " + std::to_string(s.log_utime_us) +
                                  ", utime " + std::to_string(list.utime_us) + ", capture_utime " + std::to_string(list.capture_utime_us) +
                                  " µs) lies outside 1970 to 2200");
    Frame f;
    f.receipt_s = 1e-6 * static_cast<double>(s.log_utime_us - t0_us);
    if (!frames_.empty() && f.receipt_s < frames_.back().receipt_s)
      throw std::invalid_argument("skeleton list " + std::to_string(i) + ": log time goes back by " +
                                  std::to_string(frames_.back().receipt_s - f.receipt_s) + " s");
    // A negative latency (captured after publication) is kept as it is: the tracker rejects it.
    const std::int64_t latency_us = list.capture_utime_us > 0 ? list.utime_us - list.capture_utime_us : 0;
    f.capture_s = f.receipt_s - 1e-6 * static_cast<double>(latency_us);
    const bool in_base = list.frame_id == perception::kBaseFrameId;
    if (!in_base && !params_.X_BaseCamera)
      throw std::invalid_argument("skeleton list " + std::to_string(i) + " is in frame '" + list.frame_id + "', not '" +
                                  std::string(perception::kBaseFrameId) +
                                  "': a calibration (X_BaseCamera) is needed to place it in the robot base frame");
    const Eigen::Isometry3d X = in_base ? Eigen::Isometry3d::Identity() : *params_.X_BaseCamera;
    if (list.bodies.size() * perception::kNumHumanCapsules > static_cast<size_t>(kMaxHumanCapsules))
      throw std::invalid_argument("skeleton list " + std::to_string(i) + " holds " + std::to_string(list.bodies.size()) +
                                  " people, more than the supervisor's " + std::to_string(kMaxHumanCapsules / 6));
    max_people_ = std::max(max_people_, static_cast<int>(list.bodies.size()));
    for (const perception::Skeleton& body : list.bodies) {
      perception::PersonCapsules person;
      if (!perception::human_capsules_from_skeleton(body, params_.body, person)) {
        f.placeable = false;
        continue;
      }
      for (const Capsule& c : person.capsules) f.capsules.capsules[f.capsules.count++] = transformed(c, X);
    }
    if (!f.placeable) ++unplaceable_;
    frames_.push_back(f);
  }
  const double n = static_cast<double>(frames_.size());
  period_s_ = frames_.size() > 1 ? duration_s() * n / (n - 1.0) : 1.0 / 30.0;
}

double RecordedHuman::end_time_s() const { return params_.loop ? std::numeric_limits<double>::infinity() : period_s_; }

void RecordedHuman::observe(double t_s, HumanObservation& out) {
  out.has_floor_pose = false;
  if (t_s >= 0.0) {
    const long lap = params_.loop ? static_cast<long>(std::floor(t_s / period_s_)) : 0;
    if (lap != lap_) {
      lap_ = lap;
      next_ = 0;
      tracker_.reset();
    }
    const double t0_lap = static_cast<double>(lap) * period_s_;
    for (; next_ < frames_.size() && frames_[next_].receipt_s <= t_s - t0_lap; ++next_) {
      const Frame& f = frames_[next_];
      tracker_.update(std::span(f.capsules.capsules.data(), static_cast<size_t>(f.capsules.count)), t0_lap + f.capture_s,
                      t0_lap + f.receipt_s, f.placeable ? HumanFault::kNone : HumanFault::kUnplaceable);
    }
  }
  tracker_.observe(t_s, out.input, &out.sighted);
  out.tracks = tracker_.summary();
}

}  // namespace dynzone::perception
