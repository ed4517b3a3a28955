#pragma once
// Live skeletons as the session runner's human source (`dynzone live --human lcm`): the newest
// valid list from a SkeletonSubscriber (perception/skeleton_subscriber.hpp), turned into the six
// capsules per person like a recorded session (perception/recorded_human.hpp, same frame rules).
//
// Times. Each list reaches the person tracker (perception/person_tracker.hpp, the same rules as a
// recorded session) with its arrival time (steady clock, on the session clock) and its capture
// time: the arrival minus the tracker's own latency (its utime minus capture_utime, when it gives
// capture_utime; nothing is clipped: a list stamped as captured after its publication is a fault,
// and one stamped seconds ago is seconds old). The session runs in real time, so the supervisor
// sees age and gap grow between lists; past its limits the human is unknown and the robot stops.
// Before the first list the human is unknown.
//
// Thread contract: observe() on the session thread only. It copies a list only when a new one
// has arrived, into storage reserved for the subscriber's max_bodies, so it does not allocate
// after the first list.

#include "perception/human_capsules.hpp"
#include "perception/skeleton_subscriber.hpp"
#include "perception/human_source.hpp"

#include <Eigen/Geometry>

#include <chrono>
#include <cstdint>
#include <optional>

namespace dynzone::perception {

class LiveHuman final : public HumanSource {
 public:
  /// `subscriber` must outlive the source. Lists not in the base frame need X_BaseCamera; without
  /// it they are counted (frame_rejects()) and do not refresh the human.
  LiveHuman(const perception::SkeletonSubscriber& subscriber, const perception::HumanBodyParams& body,
            std::optional<Eigen::Isometry3d> X_BaseCamera, int max_bodies, const perception::PersonTrackerParams& tracker = {});

  void observe(double t_s, HumanObservation& out) override;

  [[nodiscard]] std::int64_t lists_used() const { return lists_used_; }
  [[nodiscard]] std::int64_t frame_rejects() const { return frame_rejects_; }

 private:
  const perception::SkeletonSubscriber& subscriber_;
  perception::HumanBodyParams body_;
  std::optional<Eigen::Isometry3d> X_BaseCamera_;
  perception::SkeletonList list_;
  std::uint64_t sequence_ = 0;
  perception::PersonTracker tracker_;
  HumanCapsules capsules_;
  std::int64_t lists_used_ = 0;
  std::int64_t frame_rejects_ = 0;
};

}  // namespace dynzone::perception
