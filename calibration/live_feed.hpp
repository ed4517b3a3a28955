#pragma once
// The robot state and camera images of a calibration session, live from an LCM bus: the same two
// messages as a recorded session (robot_log.hpp), drake.lcmt_panda_status and bot_core.image_t,
// received by liblcm on a background thread.
//
// Why a thread: the wizard spends tens of milliseconds per tag detection; meanwhile the driver
// publishes 1 kHz states and the camera large fragmented images. The thread keeps draining the
// socket, so nothing piles up in the kernel's receive buffer and lost fragments do not cost
// images. It keeps only the newest state, the newest image (undecoded) and when the robot came to
// rest: the capture logic needs no history.
//
// "At rest" uses the states' own utime (driver clock), not the receive time, so a session replayed
// faster by lcm-logplayer has the same rest periods as the live one.
//
// Thread contract: construct, read and destroy from one thread; snapshot() and newest_image() are
// safe while the receiver runs (one mutex, held only to copy). Messages that fail the checked
// decode are counted and the last reason kept, never thrown from the thread.

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "calibration/image.hpp"

namespace dynzone::calibration {

/// Receive buffer the feed asks the kernel for on a udpm:// bus (capped at net.core.rmem_max;
/// liblcm warns when it gets less; lcm-proj.github.io/multicast_setup.html). The default 208 KiB
/// holds less than one raw 640x480 grey image, whose fragments arrive back to back: a replayed
/// session at 20 Hz lost 3 and 20 of 39 such images in two runs with it, none with 4 MiB.
inline constexpr int kLiveReceiveBufferBytes = 4 * 1024 * 1024;

/// The URL the feed opens: `url`, or $LCM_DEFAULT_URL, or LCM's default udpm URL when empty; a
/// udpm:// URL without recv_buf_size gets recv_buf_size=kLiveReceiveBufferBytes appended.
std::string live_feed_url(const std::string& url);

/// Where and how to listen.
struct LiveFeedParams {
  /// liblcm URL; empty = LCM's default ($LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0). [--lcm-url]
  std::string lcm_url;
  std::string status_channel = "PANDA_STATUS";  ///< [--status-channel]
  std::string image_channel = "CAMERA";         ///< [--image-channel]
  double max_joint_speed_radps = 0.02;          ///< At rest: max_i |qd_i| below this.
  int num_joints = 7;                           ///< Joint count the states must have.

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The newest state of the feed.
struct LiveSnapshot {
  std::int64_t states = 0;        ///< States received (all, decoded or not).
  std::int64_t images = 0;        ///< Images received.
  std::int64_t bad_messages = 0;  ///< Messages on either channel that failed the checked decode, or malformed datagrams of impossible size
                                  ///< (perception/lcm_datagram.hpp).
  std::string last_problem;       ///< The reason of the last of those, with its channel.
  bool has_state = false;
  std::int64_t state_utime_us = 0;   ///< utime of the newest state.
  Eigen::VectorXd q_rad;             ///< Its joint positions …
  double max_joint_speed_radps = 0;  ///< … and max |qd|.
  bool at_rest = false;
  /// Start (utime) of the current rest period; at_rest_s = state_utime_us - rest_start_utime_us.
  std::int64_t rest_start_utime_us = 0;
  double at_rest_s = 0.0;
  std::int64_t image_sequence = 0;   ///< Increments with every image received; 0 = none yet.
  double seconds_since_message = 0;  ///< Wall time since the last message on either channel (or since start).
};

/// A received image, decoded to grey.
struct LiveImage {
  std::int64_t sequence = 0;
  std::int64_t utime_us = 0;
  GrayImage image;
};

class LiveFeed {
 public:
  /// Opens the bus and subscribes; throws std::runtime_error naming the URL when liblcm cannot
  /// open it, std::invalid_argument for invalid params.
  explicit LiveFeed(const LiveFeedParams& params);
  ~LiveFeed();  ///< Stops and joins the receiver.
  LiveFeed(const LiveFeed&) = delete;
  LiveFeed& operator=(const LiveFeed&) = delete;

  LiveSnapshot snapshot() const;
  /// The newest image if its sequence number is above `after_sequence`, decoded (GRAY, RGB, BGR,
  /// MJPEG). A message that does not decode is counted as bad and gives nullopt.
  std::optional<LiveImage> newest_image(std::int64_t after_sequence);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::calibration
