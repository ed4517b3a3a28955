#pragma once

// Loading the skeletons of a recorded session: an LCM event log (event_log.hpp) whose
// skeleton channel carries hrc.human_skeleton_list_t messages. Sessions come from
// `dynzone session from-bvh`, from lcm-logger on a live bus, or from any tool that writes the
// LCM log format.
//
// Nothing bad in the log is fatal here; everything is skipped and counted, with the first
// problem described, so that replay can report it and decide (a corrupt log is an error for
// `dynzone session info`; in live mode a rejected message simply does not refresh the human):
//  - corrupt or truncated log regions (LogReadStats);
//  - events on the skeleton channel whose fingerprint is not a skeleton list's;
//  - skeleton messages that do not decode (bad lengths, truncated);
//  - skeleton lists that fail check_skeletons() (NaN, > 20 m, too many bodies, ...).
// Events on other channels are counted and ignored.

#include "perception/event_log.hpp"
#include "perception/skeleton.hpp"
#include "perception/skeleton_check.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dynzone::perception {

/// Log times a session may use: after 1970 (LCM stamps µs since the epoch; from-bvh starts at 0)
/// and before 2200, so that differences of two never overflow.
inline constexpr std::int64_t kLatestLogTime_us = 7'258'118'400'000'000;

/// One valid skeleton list and when the log recorded it.
struct SessionSkeletons {
  std::int64_t log_utime_us = 0;  ///< The log event's timestamp (receipt time), µs.
  SkeletonList list;
};

struct SessionLoadStats {
  LogReadStats log;
  std::int64_t other_channel_events = 0;  ///< Events on other channels (ignored).
  std::int64_t unknown_fingerprints = 0;  ///< Skeleton-channel events that are not skeleton lists.
  std::int64_t decode_errors = 0;         ///< Skeleton lists that did not decode.
  SkeletonRejectCounts rejected;          ///< Decoded lists that failed check_skeletons().
  std::string first_problem;              ///< First skipped message, described; empty if none.

  /// Messages on the skeleton channel that were skipped.
  [[nodiscard]] std::int64_t skipped() const { return unknown_fingerprints + decode_errors + rejected.rejected(); }
  /// No corrupt log region and nothing skipped.
  [[nodiscard]] bool clean() const { return log.clean() && skipped() == 0; }
};

struct SkeletonSession {
  std::vector<SessionSkeletons> skeletons;  ///< In log order.
  SessionLoadStats stats;
};

/// Loads the skeleton lists on `channel` from a log held in memory.
[[nodiscard]] SkeletonSession load_skeleton_session(std::span<const std::uint8_t> log, std::string_view channel,
                                                    const SkeletonLimits& limits);

}  // namespace dynzone::perception
