#include "sim/live_human.hpp"

namespace dynzone::sim {

LiveHuman::LiveHuman(const perception::SkeletonSubscriber& subscriber, const perception::HumanBodyParams& body,
                     std::optional<Eigen::Isometry3d> X_BaseCamera, int max_bodies)
    : subscriber_(subscriber), body_(body), X_BaseCamera_(X_BaseCamera) {
  body_.validate();
  list_.bodies.reserve(static_cast<size_t>(std::max(max_bodies, 1)));
  list_.frame_id.reserve(64);
}

void LiveHuman::observe(double, HumanObservation& out) {
  std::chrono::steady_clock::time_point arrived;
  const std::uint64_t seq = subscriber_.latest(sequence_, list_, arrived);
  if (seq != sequence_) {
    sequence_ = seq;
    const bool in_base = list_.frame_id == perception::kBaseFrameId;
    const bool too_many = list_.bodies.size() * perception::kNumHumanCapsules > static_cast<size_t>(safety::kMaxHumanCapsules);
    if ((!in_base && !X_BaseCamera_) || too_many) {
      ++frame_rejects_;   // does not refresh: the human ages and goes stale
    } else {
      const Eigen::Isometry3d X = in_base ? Eigen::Isometry3d::Identity() : *X_BaseCamera_;
      safety::HumanCapsules caps;
      bool placeable = true;
      for (const perception::Skeleton& s : list_.bodies) {
        perception::HumanCapsules person;
        if (!perception::human_capsules_from_skeleton(s, body_, person)) {
          placeable = false;
          break;
        }
        for (const safety::Capsule& c : person.capsules)
          caps.capsules[static_cast<size_t>(caps.count++)] = {{X * c.axis.a_m, X * c.axis.b_m}, c.radius_m};
      }
      capsules_ = caps;
      known_ = placeable;
      arrived_ = arrived;
      const double latency = 1e-6 * static_cast<double>(list_.utime_us - list_.capture_utime_us);
      latency_s_ = list_.capture_utime_us > 0 && latency >= 0.0 && latency <= 1.0 ? latency : 0.0;
      ++lists_used_;
    }
  }
  out.has_floor_pose = false;
  out.input.known = known_;
  out.input.capsules = capsules_;
  out.input.age_s = known_ ? std::chrono::duration<double>(std::chrono::steady_clock::now() - arrived_).count() + latency_s_ : 0.0;
}

}  // namespace dynzone::sim
