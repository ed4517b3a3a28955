#pragma once
// Live skeletons from an LCM bus (`dynzone live --human lcm`): any tracker that publishes
// hrc.human_skeleton_list_t on the skeleton channel (docs/sessions.md maps CubeMOS, OpenPose,
// Azure Kinect and Nuitrack joints to COCO-18 by joint name, [k4abt] and [nuitrack] in docs/references.md).
//
// A thread of its own runs LCM's handler loop. Each message is decoded with the checked decoder
// and checked with check_skeletons(); a message that fails either is counted and dropped (it does
// not refresh the human, so the freshness watchdog stops the robot if nothing valid follows).
// The newest valid list is kept with its steady-clock arrival time for latest().
//
// Thread contract: latest() and stats() may be called from any thread; they take a short lock
// the LCM thread holds only while swapping in a new list.

#include "perception/skeleton.hpp"
#include "perception/skeleton_check.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

namespace dynzone::perception {

struct SubscriberStats {
  std::int64_t received = 0;  ///< Messages on the channel.
  std::int64_t accepted = 0;  ///< Valid lists.
  std::int64_t decode_errors =
      0;  ///< Did not decode (wrong fingerprint, truncated, bad length, a malformed datagram of impossible size: lcm_datagram.hpp).
  SkeletonRejectCounts rejected;  ///< Decoded but failed check_skeletons().
  std::string first_problem;      ///< First dropped message, described; empty if none.
  std::int64_t receive_drops =
      -1;  ///< Datagrams the kernel dropped on the bus's port (udp_receive_drops(), read by stats()); -1: not measurable.
};

class SkeletonSubscriber {
 public:
  /// Opens the bus at `lcm_url` (e.g. "udpm://239.255.76.67:7667?ttl=0", "file:///path?speed=1")
  /// and subscribes `channel`. Throws std::runtime_error naming the URL if LCM cannot open it,
  /// std::invalid_argument for bad limits or a channel that is not a literal name
  /// (lcmtypes/channel.hpp).
  SkeletonSubscriber(const std::string& lcm_url, const std::string& channel, const SkeletonLimits& limits);
  ~SkeletonSubscriber();
  SkeletonSubscriber(const SkeletonSubscriber&) = delete;
  SkeletonSubscriber& operator=(const SkeletonSubscriber&) = delete;

  /// If a valid list newer than `after_sequence` has arrived, copies it into `out` (reusing its
  /// storage), sets `arrived` to its steady-clock arrival and returns its sequence number (1, 2,
  /// ...); otherwise returns `after_sequence` and leaves the outputs alone.
  std::uint64_t latest(std::uint64_t after_sequence, SkeletonList& out, std::chrono::steady_clock::time_point& arrived) const;

  [[nodiscard]] SubscriberStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::perception
