#include "telemetry/telemetry.hpp"

#include "hrc/event_t.hpp"
#include "hrc/human_capsules_list_t.hpp"
#include "hrc/metrics_t.hpp"
#include "hrc/robot_state_t.hpp"
#include "hrc/zones_t.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

namespace dynzone::telemetry {
namespace {

enum class SlotKind { kCycle, kEvent, kMetrics };

struct EventData {
  std::int64_t utime_us = 0;
  int kind = 0;
  std::array<char, 256> text{};
  std::size_t length = 0;
};

struct Slot {
  SlotKind kind = SlotKind::kCycle;
  CycleSnapshot cycle;
  EventData event;
  MetricsSnapshot metrics;
};

void copy7(double (&dst)[7], const robot::Vector7d& v) {
  for (int i = 0; i < robot::kNumJoints; ++i) dst[i] = v[i];
}
void copy3(double (&dst)[3], const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) dst[i] = v[i];
}

std::int8_t state_code(const CycleSnapshot& c) {
  if (c.fault) return hrc::robot_state_t::STATE_FAULT;
  switch (c.state) {
    case safety::SupervisorState::kTracking:
      return hrc::robot_state_t::STATE_TRACKING;
    case safety::SupervisorState::kStopping:
      return hrc::robot_state_t::STATE_STOPPING;
    case safety::SupervisorState::kStopped:
      return hrc::robot_state_t::STATE_STOPPED;
    case safety::SupervisorState::kRestarting:
      return hrc::robot_state_t::STATE_RESTARTING;
    case safety::SupervisorState::kFinished:
      return hrc::robot_state_t::STATE_STOPPED;
  }
  return hrc::robot_state_t::STATE_UNKNOWN;
}

std::int8_t solver_code(const CycleSnapshot& c) {
  if (c.solver_fallback) return hrc::zones_t::FALLBACK_WORST_CASE;
  switch (c.solver_status) {
    case safety::StopTimeStatus::kOptimal:
    case safety::StopTimeStatus::kFirstFeasible:
      return hrc::zones_t::SOLVER_OK;
    case safety::StopTimeStatus::kInfeasibleFallback:
      return hrc::zones_t::FALLBACK_WORST_CASE;
    case safety::StopTimeStatus::kInvalidInput:
      return hrc::zones_t::SOLVER_FAILED;
  }
  return hrc::zones_t::SOLVER_FAILED;
}

}  // namespace

void TelemetryParams::validate() const {
  if (lcm_url.empty()) throw std::invalid_argument("telemetry: lcm_url must not be empty");
  if (queue_capacity < 2 || queue_capacity > 1 << 16)
    throw std::invalid_argument("telemetry: queue_capacity = " + std::to_string(queue_capacity) + " must lie in [2, 65536]");
}

struct TelemetryPublisher::Impl {
  lcm::LCM bus;
  std::vector<Slot> ring;
  std::atomic<std::uint64_t> head{0};  // next slot to write (producer)
  std::atomic<std::uint64_t> tail{0};  // next slot to read (worker)
  std::atomic<bool> closing{false};
  std::atomic<std::int64_t> queued{0}, published{0}, dropped{0}, errors{0};
  std::thread worker;
  // Worker-only message buffers (reused).
  hrc::robot_state_t state_msg;
  hrc::zones_t zones_msg;
  hrc::human_capsules_list_t human_msg;
  hrc::event_t event_msg;
  hrc::metrics_t metrics_msg;

  explicit Impl(const TelemetryParams& p) : bus(p.lcm_url), ring(static_cast<size_t>(p.queue_capacity)) {}

  Slot* claim() noexcept {
    const std::uint64_t h = head.load(std::memory_order_relaxed);
    if (h - tail.load(std::memory_order_acquire) >= ring.size()) {
      dropped.fetch_add(1, std::memory_order_relaxed);
      return nullptr;
    }
    return &ring[h % ring.size()];
  }
  void commit() noexcept {
    head.store(head.load(std::memory_order_relaxed) + 1, std::memory_order_release);
    queued.fetch_add(1, std::memory_order_relaxed);
  }

  template <class Message>
  void send(const char* channel, const Message& m) {
    if (bus.publish(channel, &m) == 0)
      published.fetch_add(1, std::memory_order_relaxed);
    else
      errors.fetch_add(1, std::memory_order_relaxed);
  }

  void publish(const Slot& s) {
    switch (s.kind) {
      case SlotKind::kCycle:
        publish_cycle(s.cycle);
        break;
      case SlotKind::kEvent:
        event_msg.utime = s.event.utime_us;
        event_msg.kind = static_cast<std::int8_t>(s.event.kind);
        event_msg.text.assign(s.event.text.data(), s.event.length);
        send(kEventsChannel, event_msg);
        break;
      case SlotKind::kMetrics:
        publish_metrics(s.metrics);
        break;
    }
  }

  void publish_cycle(const CycleSnapshot& c) {
    state_msg.utime = c.utime_us;
    copy7(state_msg.q_rad, c.q_rad);
    copy7(state_msg.qd_radps, c.qd_radps);
    copy7(state_msg.tau_Nm, c.tau_Nm);
    copy7(state_msg.q_ref_rad, c.reference.q_rad);
    copy7(state_msg.qd_ref_radps, c.reference.qd_radps);
    copy7(state_msg.qdd_ref_radps2, c.reference.qdd_radps2);
    state_msg.supervisor_state = state_code(c);
    send(kRobotStateChannel, state_msg);

    const int n_human = std::clamp(c.human.count, 0, kMaxHumanCapsules);
    zones_msg.utime = c.utime_us;
    zones_msg.approach = static_cast<std::int8_t>(c.approach);
    zones_msg.t_stop_s = c.t_stop_s;
    zones_msg.solver_status = solver_code(c);
    zones_msg.solver_iterations = c.solver_iterations;
    zones_msg.compute_time_s = c.compute_time_s;
    zones_msg.num_zones = robot::kNumCapsules;
    zones_msg.zones.resize(robot::kNumCapsules);
    for (int z = 0; z < robot::kNumCapsules; ++z) {
      const safety::ZoneTerms& t = c.zones[static_cast<size_t>(z)];
      hrc::zone_t& m = zones_msg.zones[static_cast<size_t>(z)];
      copy3(m.a_m, t.zone.axis.a_m);
      copy3(m.b_m, t.zone.axis.b_m);
      m.r_v_m = t.r_v_m;
      m.S_r_m = t.S_r_m;
      m.S_s_m = t.S_s_m;
      m.S_h_m = t.S_h_m;
      m.r_sz_m = t.r_sz_m;
      double d = std::numeric_limits<double>::infinity();
      for (int h = 0; h < n_human; ++h) d = std::min(d, capsule_distance_m(t.zone, c.human.capsules[static_cast<size_t>(h)]));
      m.distance_to_human_m = n_human > 0 ? d : std::numeric_limits<double>::infinity();
      m.intersects = n_human > 0 && d <= 0.0;
    }
    send(kZonesChannel, zones_msg);

    human_msg.utime = c.utime_us;
    human_msg.capture_utime = c.utime_us;
    human_msg.frame_id = "panda_link0";
    human_msg.num_bodies = (n_human + 5) / 6;
    human_msg.bodies.resize(static_cast<size_t>(human_msg.num_bodies));
    for (int b = 0; b < human_msg.num_bodies; ++b) {
      hrc::human_capsules_t& body = human_msg.bodies[static_cast<size_t>(b)];
      body = hrc::human_capsules_t{};
      body.body_id = b;
      for (int k = 0; k < 6; ++k) {
        const int h = 6 * b + k;
        if (h >= n_human) break;
        const Capsule& cap = c.human.capsules[static_cast<size_t>(h)];
        copy3(body.capsules[k].a_m, cap.axis.a_m);
        copy3(body.capsules[k].b_m, cap.axis.b_m);
        body.capsules[k].radius_m = cap.radius_m;
      }
    }
    send(kHumanCapsulesChannel, human_msg);
  }

  void publish_metrics(const MetricsSnapshot& s) {
    hrc::metrics_t& m = metrics_msg;
    m.utime = s.utime_us;
    m.t_task_s = s.t_task_s;
    m.r_idle_percent = s.r_idle_pct;
    m.c_act_ws_percent = s.c_act_ws_pct;
    m.num_stops = s.num_stops;
    m.t_stop_rms_s = s.t_stop_rms_s;
    m.num_zones = robot::kNumCapsules;
    m.r_sz_rms_m.assign(s.r_sz_rms_m.begin(), s.r_sz_rms_m.end());
    m.cycles = s.cycles;
    m.deadline_misses = s.deadline_misses;
    m.cycle_lateness_max_s = s.cycle_lateness_max_s;
    m.telemetry_drops = dropped.load(std::memory_order_relaxed);
    m.inputs_rejected = s.inputs_rejected;
    send(kMetricsChannel, m);
  }

  void run() {
    for (;;) {
      const std::uint64_t t = tail.load(std::memory_order_relaxed);
      if (t == head.load(std::memory_order_acquire)) {
        if (closing.load(std::memory_order_acquire) && t == head.load(std::memory_order_acquire)) return;
        std::this_thread::sleep_for(std::chrono::microseconds(500));
        continue;
      }
      publish(ring[t % ring.size()]);
      tail.store(t + 1, std::memory_order_release);
    }
  }
};

TelemetryPublisher::TelemetryPublisher(const TelemetryParams& params) {
  params.validate();
  impl_ = std::make_unique<Impl>(params);
  if (!impl_->bus.good()) throw std::runtime_error("telemetry: cannot open the LCM bus '" + params.lcm_url + "'");
  impl_->worker = std::thread([impl = impl_.get()] { impl->run(); });
}

TelemetryPublisher::~TelemetryPublisher() { close(); }

void TelemetryPublisher::close() {
  if (!impl_ || !impl_->worker.joinable()) return;
  impl_->closing.store(true, std::memory_order_release);
  impl_->worker.join();
}

bool TelemetryPublisher::publish_cycle(const CycleSnapshot& cycle) noexcept {
  Slot* s = impl_->claim();
  if (!s) return false;
  s->kind = SlotKind::kCycle;
  s->cycle = cycle;
  impl_->commit();
  return true;
}

bool TelemetryPublisher::publish_event(std::int64_t utime_us, int kind, std::string_view text) noexcept {
  Slot* s = impl_->claim();
  if (!s) return false;
  s->kind = SlotKind::kEvent;
  s->event.utime_us = utime_us;
  s->event.kind = kind;
  s->event.length = std::min(text.size(), s->event.text.size() - 1);
  std::memcpy(s->event.text.data(), text.data(), s->event.length);
  impl_->commit();
  return true;
}

bool TelemetryPublisher::publish_metrics(const MetricsSnapshot& metrics) noexcept {
  Slot* s = impl_->claim();
  if (!s) return false;
  s->kind = SlotKind::kMetrics;
  s->metrics = metrics;
  impl_->commit();
  return true;
}

TelemetryStats TelemetryPublisher::stats() const {
  TelemetryStats s;
  s.queued = impl_->queued.load(std::memory_order_relaxed);
  s.published = impl_->published.load(std::memory_order_relaxed);
  s.dropped = impl_->dropped.load(std::memory_order_relaxed);
  s.errors = impl_->errors.load(std::memory_order_relaxed);
  return s;
}

}  // namespace dynzone::telemetry
