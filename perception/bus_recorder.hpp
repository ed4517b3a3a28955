#pragma once
// `dynzone record`: writes what arrives on an LCM bus to an event log in lcm-logger's format
// (event_log.hpp), so that a live session (skeletons, and robot state with a real robot) can be
// replayed later; lcm-logplayer plays the file and `dynzone replay` reads it.
//
// Events are stamped with LCM's receipt time (as lcm-logger does) and written in arrival order.
// The file is flushed to the operating system at least every flush_interval (100 ms by default,
// lcm-logger's default too), so a crash or a kill loses at most that much.
//
// A malformed datagram (lcm_datagram.hpp) is counted in bad_datagrams and not recorded; recording
// goes on. Messages liblcm drops on its own (a full subscription queue) cannot be counted; the
// kernel's drops on the bus's port can (receive_drops).
//
// Thread contract: run() blocks the calling thread; `stop` may be set from another thread or a
// signal handler (it is polled at least every 20 ms).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>

namespace dynzone::perception {

struct RecorderParams {
  std::string lcm_url;          ///< Empty: LCM's default ($LCM_DEFAULT_URL or udpm://239.255.76.67:7667).
  std::string channels = ".*";  ///< Channel regular expression (LCM's: GLib PCRE, anchored).
  std::chrono::milliseconds flush_interval{100};
  double duration_s = 0.0;              ///< Stop after this long; 0: until `stop`.
  std::function<void()> on_subscribed;  ///< Called once the subscription is in place (optional).

  /// Throws std::invalid_argument naming the field and value (a channel expression that does not
  /// compile names the expression and the compiler's reason).
  void validate() const;
};

struct RecorderStats {
  std::int64_t events = 0;
  std::int64_t bytes = 0;
  std::int64_t flushes = 0;
  std::map<std::string, std::int64_t> per_channel;
  std::int64_t bad_datagrams = 0;   ///< Malformed datagrams liblcm delivered with an impossible size (lcm_datagram.hpp); not recorded.
  std::int64_t receive_drops = -1;  ///< Datagrams the kernel dropped on the bus's port (udp_receive_drops()); -1: not measurable.
  std::string first_problem;        ///< The first bad datagram, described; empty if none.
};

/// Records into `path` (created or truncated) until `stop` is set or the duration has passed.
/// Throws std::runtime_error naming the URL or the path when the bus cannot be opened or the file
/// cannot be written; what was written before a write error has been flushed.
RecorderStats record_bus(const RecorderParams& params, const std::string& path, const std::atomic<bool>& stop);

}  // namespace dynzone::perception
