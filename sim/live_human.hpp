#pragma once
// Live skeletons as the session runner's human source (`dynzone live --human lcm`): the newest
// valid list from a SkeletonSubscriber (perception/skeleton_subscriber.hpp), turned into the six
// capsules per person like a recorded session (sim/recorded_human.hpp, same frame rules).
//
// Age. The age of the human is the time since the list arrived (steady clock) plus the tracker's
// own latency (its utime minus capture_utime, when it gives both and the difference is in
// [0, 1] s). The session runs in real time, so the supervisor sees it grow between lists; past its
// max_human_age_s the human is unknown and the robot stops. Before the first list the human is
// unknown.
//
// Thread contract: observe() on the session thread only. It copies a list only when a new one
// has arrived, into storage reserved for the subscriber's max_bodies, so it does not allocate
// after the first list.

#include "perception/human_capsules.hpp"
#include "perception/skeleton_subscriber.hpp"
#include "sim/human_source.hpp"

#include <Eigen/Geometry>

#include <chrono>
#include <cstdint>
#include <optional>

namespace dynzone::sim {

class LiveHuman final : public HumanSource {
 public:
  /// `subscriber` must outlive the source. Lists not in the base frame need X_BaseCamera; without
  /// it they are counted (frame_rejects()) and do not refresh the human.
  LiveHuman(const perception::SkeletonSubscriber& subscriber, const perception::HumanBodyParams& body,
            std::optional<Eigen::Isometry3d> X_BaseCamera, int max_bodies);

  void observe(double t_s, HumanObservation& out) override;

  [[nodiscard]] std::int64_t lists_used() const { return lists_used_; }
  [[nodiscard]] std::int64_t frame_rejects() const { return frame_rejects_; }

 private:
  const perception::SkeletonSubscriber& subscriber_;
  perception::HumanBodyParams body_;
  std::optional<Eigen::Isometry3d> X_BaseCamera_;
  perception::SkeletonList list_;
  std::uint64_t sequence_ = 0;
  bool known_ = false;
  std::chrono::steady_clock::time_point arrived_{};
  double latency_s_ = 0.0;
  safety::HumanCapsules capsules_;
  std::int64_t lists_used_ = 0;
  std::int64_t frame_rejects_ = 0;
};

}  // namespace dynzone::sim
