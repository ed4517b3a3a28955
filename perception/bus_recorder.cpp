#include "perception/bus_recorder.hpp"

#include "perception/event_log.hpp"
#include "perception/lcm_datagram.hpp"

#include <glib.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <span>
#include <stdexcept>

namespace dynzone::perception {
namespace {

struct Recording {
  LogWriter writer;
  RecorderStats stats;
  std::exception_ptr error;  // a write error, rethrown outside LCM's C callback
  explicit Recording(const std::string& path) : writer(path) {}

  // liblcm's C callback: the C++ wrapper's subscriptions fail UBSan's vptr check (LCM 1.3.1).
  static void on_message(const lcm_recv_buf_t* rbuf, const char* channel_name, void* user) {
    auto* self = static_cast<Recording*>(user);
    const std::string channel(channel_name);
    if (self->error) return;
    const auto bytes = lcm_message_bytes(rbuf->data, rbuf->data_size);
    if (!bytes) {
      ++self->stats.bad_datagrams;
      if (self->stats.first_problem.empty())
        self->stats.first_problem = "a datagram on '" + channel + "' with impossible size " + std::to_string(rbuf->data_size) +
                                    " bytes (a channel name without its NUL?) was not recorded";
      return;
    }
    try {
      self->writer.write(rbuf->recv_utime, channel, *bytes);
    } catch (...) {
      self->error = std::current_exception();
      return;
    }
    ++self->stats.events;
    self->stats.bytes += static_cast<std::int64_t>(rbuf->data_size);
    ++self->stats.per_channel[channel];
  }
};

}  // namespace

void RecorderParams::validate() const {
  if (channels.empty()) throw std::invalid_argument("recorder: channels must be a non-empty regular expression");
  // Compiled as liblcm 1.3.1 compiles a subscription (GLib's PCRE, anchored), which otherwise only
  // prints the error and subscribes nothing.
  GError* error = nullptr;
  const std::string anchored = "^" + channels + "$";
  if (GRegex* regex = g_regex_new(anchored.c_str(), static_cast<GRegexCompileFlags>(0), static_cast<GRegexMatchFlags>(0), &error))
    g_regex_unref(regex);
  if (error != nullptr) {
    const std::string why = error->message;
    g_error_free(error);
    throw std::invalid_argument("recorder: channels = '" + channels + "' is not a valid regular expression: " + why);
  }
  if (flush_interval.count() <= 0 || flush_interval.count() > 10000)
    throw std::invalid_argument("recorder: flush_interval = " + std::to_string(flush_interval.count()) + " ms must lie in (0, 10000]");
  if (!(duration_s >= 0.0)) throw std::invalid_argument("recorder: duration_s = " + std::to_string(duration_s) + " must be >= 0");
}

RecorderStats record_bus(const RecorderParams& params, const std::string& path, const std::atomic<bool>& stop) {
  params.validate();
  lcm::LCM bus(params.lcm_url);
  if (!bus.good()) throw std::runtime_error("cannot open the LCM bus '" + params.lcm_url + "'");
  Recording rec(path);
  if (lcm_subscribe(bus.getUnderlyingLCM(), params.channels.c_str(), &Recording::on_message, &rec) == nullptr)
    throw std::invalid_argument("recorder: liblcm cannot subscribe channels = '" + params.channels + "'");
  if (params.on_subscribed) params.on_subscribed();
  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  Clock::time_point last_flush = begin;
  while (!stop.load(std::memory_order_relaxed)) {
    const Clock::time_point now = Clock::now();
    if (params.duration_s > 0.0 && now - begin >= std::chrono::duration<double>(params.duration_s)) break;
    if (now - last_flush >= params.flush_interval) {
      rec.writer.flush();
      ++rec.stats.flushes;
      last_flush = now;
    }
    const auto until_flush = std::chrono::duration_cast<std::chrono::milliseconds>(params.flush_interval - (now - last_flush));
    const int wait_ms = static_cast<int>(std::clamp<std::int64_t>(until_flush.count(), 1, 20));
    // A signal (Ctrl-C sets `stop`) interrupts liblcm's select(): that is the end, not a bus failure.
    if (bus.handleTimeout(wait_ms) < 0 && errno != EINTR)
      throw std::runtime_error("LCM bus '" + params.lcm_url + "' failed while recording '" + path + "': " + std::strerror(errno));
    if (rec.error) std::rethrow_exception(rec.error);
  }
  rec.writer.close();
  ++rec.stats.flushes;
  if (const auto port = lcm_udpm_port(params.lcm_url))
    if (const auto drops = udp_receive_drops(*port)) rec.stats.receive_drops = *drops;
  return rec.stats;
}

}  // namespace dynzone::perception
