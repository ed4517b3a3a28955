#include "perception/skeleton_subscriber.hpp"

#include "lcmtypes/channel.hpp"
#include "perception/lcm_datagram.hpp"
#include "perception/skeleton_lcm.hpp"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <thread>

namespace dynzone::perception {

struct SkeletonSubscriber::Impl {
  SkeletonLimits limits;
  lcm::LCM bus;
  std::atomic<bool> stop{false};
  std::thread thread;
  SkeletonList decoded;  // LCM thread only

  mutable std::mutex mutex;  // guards the fields below
  SkeletonList newest;
  std::chrono::steady_clock::time_point arrived;
  std::uint64_t sequence = 0;
  SubscriberStats stats;

  std::optional<int> port;  // the udpm port, for the kernel's drop count

  Impl(const std::string& url, const SkeletonLimits& l) : limits(l), bus(url), port(lcm_udpm_port(url)) {}

  // liblcm's C callback: the C++ wrapper's subscriptions fail UBSan's vptr check (LCM 1.3.1).
  static void on_message(const lcm_recv_buf_t* rbuf, const char*, void* self) { static_cast<Impl*>(self)->handle(rbuf); }

  void handle(const lcm_recv_buf_t* rbuf) {
    const auto now = std::chrono::steady_clock::now();
    const auto bytes = lcm_message_bytes(rbuf->data, rbuf->data_size);
    SkeletonDecode d;
    if (bytes)
      d = decode_skeleton_list(*bytes, decoded);
    else
      d.error = "malformed datagram: liblcm reports an impossible size of " + std::to_string(rbuf->data_size) + " bytes";
    SkeletonCheck check;
    if (d.ok) check = check_skeletons(decoded, limits);
    std::lock_guard lock(mutex);
    ++stats.received;
    if (!d.ok) {
      ++stats.decode_errors;
      if (stats.first_problem.empty()) stats.first_problem = "message " + std::to_string(stats.received) + ": " + d.error;
      return;
    }
    if (!check.ok()) {
      stats.rejected.add(check.reason);
      if (stats.first_problem.empty()) stats.first_problem = "message " + std::to_string(stats.received) + ": " + check.describe(limits);
      return;
    }
    ++stats.accepted;
    std::swap(newest, decoded);
    arrived = now;
    ++sequence;
  }

  void run() {
    while (!stop.load(std::memory_order_relaxed))
      if (bus.handleTimeout(50) < 0) break;
  }
};

SkeletonSubscriber::SkeletonSubscriber(const std::string& lcm_url, const std::string& channel, const SkeletonLimits& limits) {
  limits.validate();
  if (const std::string why = lcmtypes::literal_channel_problem(channel); !why.empty()) throw std::invalid_argument("the skeleton " + why);
  impl_ = std::make_unique<Impl>(lcm_url, limits);
  if (!impl_->bus.good()) throw std::runtime_error("cannot open the LCM bus '" + lcm_url + "'");
  impl_->newest.bodies.reserve(static_cast<size_t>(limits.max_bodies));
  impl_->decoded.bodies.reserve(static_cast<size_t>(limits.max_bodies));
  if (lcm_subscribe(impl_->bus.getUnderlyingLCM(), channel.c_str(), &Impl::on_message, impl_.get()) == nullptr)
    throw std::runtime_error("liblcm cannot subscribe the skeleton channel '" + channel + "'");
  impl_->thread = std::thread([impl = impl_.get()] { impl->run(); });
}

SkeletonSubscriber::~SkeletonSubscriber() {
  impl_->stop = true;
  impl_->thread.join();
}

std::uint64_t SkeletonSubscriber::latest(std::uint64_t after_sequence, SkeletonList& out,
                                         std::chrono::steady_clock::time_point& arrived) const {
  std::lock_guard lock(impl_->mutex);
  if (impl_->sequence <= after_sequence) return after_sequence;
  out.utime_us = impl_->newest.utime_us;
  out.capture_utime_us = impl_->newest.capture_utime_us;
  out.source = impl_->newest.source;
  out.frame_id = impl_->newest.frame_id;
  out.bodies.assign(impl_->newest.bodies.begin(), impl_->newest.bodies.end());
  arrived = impl_->arrived;
  return impl_->sequence;
}

SubscriberStats SkeletonSubscriber::stats() const {
  const std::optional<std::int64_t> drops = impl_->port ? udp_receive_drops(*impl_->port) : std::nullopt;
  std::lock_guard lock(impl_->mutex);
  SubscriberStats st = impl_->stats;
  st.receive_drops = drops.value_or(-1);
  return st;
}

}  // namespace dynzone::perception
