#include "calibration/live_feed.hpp"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <span>
#include <stdexcept>
#include <thread>
#include <vector>

#include "calibration/detail/lcm_messages.hpp"
#include "perception/lcm_datagram.hpp"

namespace dynzone::calibration {

void LiveFeedParams::validate() const {
  if (status_channel.empty()) throw std::invalid_argument("--status-channel must not be empty");
  if (image_channel.empty()) throw std::invalid_argument("--image-channel must not be empty");
  if (status_channel == image_channel) {
    throw std::invalid_argument("--status-channel and --image-channel are both '" + status_channel + "'");
  }
  if (!(max_joint_speed_radps > 0.0)) {
    throw std::invalid_argument("max_joint_speed_radps = " + std::to_string(max_joint_speed_radps) + " must be > 0");
  }
  if (num_joints < 1) throw std::invalid_argument("num_joints = " + std::to_string(num_joints) + " must be >= 1");
}

std::string live_feed_url(const std::string& url) {
  std::string u = url;
  if (u.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    u = env != nullptr && *env != '\0' ? env : "udpm://239.255.76.67:7667?ttl=0";
  }
  if (u.rfind("udpm://", 0) != 0 || u.find("recv_buf_size=") != std::string::npos) return u;
  return u + (u.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=" + std::to_string(kLiveReceiveBufferBytes);
}

struct LiveFeed::Impl {
  using Clock = std::chrono::steady_clock;

  explicit Impl(const LiveFeedParams& p) : params(p), lcm(live_feed_url(p.lcm_url)), last_message(Clock::now()) {
    if (!lcm.good()) {
      throw std::runtime_error("cannot open the LCM bus '" + (p.lcm_url.empty() ? std::string("(default)") : p.lcm_url) + "'");
    }
    // liblcm's C callbacks: the C++ wrapper's subscriptions fail UBSan's vptr check (LCM 1.3.1).
    if (lcm_subscribe(lcm.getUnderlyingLCM(), params.status_channel.c_str(), &Impl::status_callback, this) == nullptr)
      throw std::invalid_argument("--status-channel '" + params.status_channel + "' is not a channel liblcm can subscribe");
    if (lcm_subscribe(lcm.getUnderlyingLCM(), params.image_channel.c_str(), &Impl::image_callback, this) == nullptr)
      throw std::invalid_argument("--image-channel '" + params.image_channel + "' is not a channel liblcm can subscribe");
    receiver = std::thread([this] {
      while (!stop.load()) lcm.handleTimeout(50);
    });
  }
  ~Impl() {
    stop.store(true);
    receiver.join();
  }

  static void status_callback(const lcm_recv_buf_t* buffer, const char* channel, void* self) {
    auto* impl = static_cast<Impl*>(self);
    if (const auto bytes = perception::lcm_message_bytes(buffer->data, buffer->data_size))
      impl->on_status(*bytes, channel);
    else
      impl->on_malformed(channel, buffer->data_size);
  }
  static void image_callback(const lcm_recv_buf_t* buffer, const char* channel, void* self) {
    auto* impl = static_cast<Impl*>(self);
    if (const auto bytes = perception::lcm_message_bytes(buffer->data, buffer->data_size))
      impl->on_image(*bytes);
    else
      impl->on_malformed(channel, buffer->data_size);
  }

  void on_malformed(const std::string& channel, std::uint32_t data_size) {
    const std::lock_guard<std::mutex> lock(mutex);
    ++snap.bad_messages;
    snap.last_problem = channel + ": malformed datagram, liblcm reports an impossible size of " + std::to_string(data_size) + " bytes";
  }

  void on_status(std::span<const std::uint8_t> bytes, const std::string& channel) {
    detail::RobotStatusSample sample;
    const std::string why = detail::decode_robot_status(bytes, params.num_joints, sample);
    const std::lock_guard<std::mutex> lock(mutex);
    last_message = Clock::now();
    ++snap.states;
    if (!why.empty()) {
      ++snap.bad_messages;
      snap.last_problem = channel + ": " + why;
      return;
    }
    const bool rest = sample.max_joint_speed_radps < params.max_joint_speed_radps;
    if (rest && !snap.at_rest) snap.rest_start_utime_us = sample.utime_us;
    snap.at_rest = rest;
    snap.has_state = true;
    snap.state_utime_us = sample.utime_us;
    snap.q_rad = sample.q_rad;
    snap.max_joint_speed_radps = sample.max_joint_speed_radps;
    snap.at_rest_s = rest ? 1e-6 * static_cast<double>(sample.utime_us - snap.rest_start_utime_us) : 0.0;
  }

  void on_image(std::span<const std::uint8_t> bytes) {
    const std::lock_guard<std::mutex> lock(mutex);
    last_message = Clock::now();
    ++snap.images;
    snap.image_sequence = snap.images;
    image_bytes.assign(bytes.begin(), bytes.end());
  }

  LiveFeedParams params;
  lcm::LCM lcm;
  std::thread receiver;
  std::atomic<bool> stop{false};
  mutable std::mutex mutex;
  LiveSnapshot snap;
  std::vector<std::uint8_t> image_bytes;
  Clock::time_point last_message;
};

LiveFeed::LiveFeed(const LiveFeedParams& params) {
  params.validate();
  impl_ = std::make_unique<Impl>(params);
}

LiveFeed::~LiveFeed() = default;

LiveSnapshot LiveFeed::snapshot() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  LiveSnapshot s = impl_->snap;
  s.seconds_since_message = std::chrono::duration<double>(Impl::Clock::now() - impl_->last_message).count();
  return s;
}

std::optional<LiveImage> LiveFeed::newest_image(std::int64_t after_sequence) {
  std::vector<std::uint8_t> bytes;
  LiveImage out;
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->snap.image_sequence <= after_sequence) return std::nullopt;
    out.sequence = impl_->snap.image_sequence;
    bytes = impl_->image_bytes;
  }
  if (std::string why = detail::decode_image(bytes, out.image, out.utime_us); !why.empty()) {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    ++impl_->snap.bad_messages;
    impl_->snap.last_problem = impl_->params.image_channel + ": " + why;
    return std::nullopt;
  }
  return out;
}

}  // namespace dynzone::calibration
