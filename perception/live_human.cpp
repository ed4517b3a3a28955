#include "perception/live_human.hpp"

namespace dynzone::perception {

LiveHuman::LiveHuman(const perception::SkeletonSubscriber& subscriber, const perception::HumanBodyParams& body,
                     std::optional<Eigen::Isometry3d> X_BaseCamera, int max_bodies, const perception::PersonTrackerParams& tracker)
    : subscriber_(subscriber), body_(body), X_BaseCamera_(X_BaseCamera), tracker_(tracker) {
  body_.validate();
  list_.bodies.reserve(static_cast<size_t>(std::max(max_bodies, 1)));
  list_.frame_id.reserve(64);
}

void LiveHuman::observe(double t_s, HumanObservation& out) {
  std::chrono::steady_clock::time_point arrived;
  const std::uint64_t seq = subscriber_.latest(sequence_, list_, arrived);
  if (seq != sequence_) {
    sequence_ = seq;
    const bool in_base = list_.frame_id == perception::kBaseFrameId;
    if (!in_base && !X_BaseCamera_) {
      ++frame_rejects_;  // does not refresh: the human ages and goes stale
    } else {
      const Eigen::Isometry3d X = in_base ? Eigen::Isometry3d::Identity() : *X_BaseCamera_;
      HumanFault fault = HumanFault::kNone;
      capsules_.count = 0;
      if (list_.bodies.size() > static_cast<size_t>(perception::kMaxTrackedPeople)) fault = HumanFault::kTooManyPeople;
      for (size_t b = 0; b < list_.bodies.size() && fault == HumanFault::kNone; ++b) {
        perception::PersonCapsules person;
        if (!perception::human_capsules_from_skeleton(list_.bodies[b], body_, person)) {
          fault = HumanFault::kUnplaceable;
          break;
        }
        for (const Capsule& c : person.capsules)
          capsules_.capsules[static_cast<size_t>(capsules_.count++)] = {{X * c.axis.a_m, X * c.axis.b_m}, c.radius_m};
      }
      // The arrival on the session clock; the capture earlier by the tracker's stated latency.
      const double arrival_s = t_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - arrived).count();
      const double latency_s = list_.capture_utime_us > 0 ? 1e-6 * static_cast<double>(list_.utime_us - list_.capture_utime_us) : 0.0;
      tracker_.update(std::span(capsules_.capsules.data(), static_cast<size_t>(capsules_.count)), arrival_s - latency_s, arrival_s, fault);
      ++lists_used_;
    }
  }
  out.has_floor_pose = false;
  tracker_.observe(t_s, out.input, &out.sighted);
  out.tracks = tracker_.summary();
}

}  // namespace dynzone::perception
