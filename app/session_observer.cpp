#include "app/session_observer.hpp"

#include <cmath>
#include <cstdio>

namespace dynzone::app {

SessionTelemetry::SessionTelemetry(safety::Approach approach, telemetry::TelemetryPublisher* publisher, bool print_events)
    : approach_(approach), publisher_(publisher), print_events_(print_events) {}

void SessionTelemetry::on_cycle(const Cycle& c) {
  const double t = c.out.t_s;
  const auto utime = static_cast<std::int64_t>(std::llround(t * 1e6));
  if (publisher_) {
    telemetry::CycleSnapshot& s = snapshot_;
    s.utime_us = utime;
    s.q_rad = c.measured.q_rad;
    s.qd_radps = c.measured.qd_radps;
    s.tau_Nm = c.tau_Nm;
    s.reference = c.reference;
    s.state = c.out.state;
    s.fault = safety::forces_stop(c.out.status);
    s.approach = approach_;
    s.t_stop_s = c.out.t_stop_s;
    s.solver_status = c.out.solver_status;
    s.solver_fallback = c.out.status == safety::CycleStatus::kSolverFallback;
    s.solver_iterations = c.out.solver_iterations;
    s.compute_time_s = c.out.compute_time_s;
    s.zones = c.out.zones;
    s.human = c.human.input.capsules;
    publisher_->publish_cycle(s);
  }
  telemetry::MetricsSnapshot& m = metrics_;
  ++m.cycles;
  m.utime_us = utime;
  m.t_task_s = t;
  if (c.out.stop_engaged) ++m.num_stops;
  if (c.out.status == safety::CycleStatus::kDeadlineMissed) ++m.deadline_misses;
  m.cycle_lateness_max_s = std::max(m.cycle_lateness_max_s, c.out.late_s);
  t_stop_sq_ += c.out.t_stop_s * c.out.t_stop_s;
  for (int z = 0; z < robot::kNumCapsules; ++z) r_sq_[z] += c.out.zones[z].r_sz_m * c.out.zones[z].r_sz_m;
  const bool active = c.measured.qd_radps.norm() >= 1e-3;
  if (!active) ++idle_cycles_;
  if (sim::human_in_workspace(c.human.input.capsules, sim::MetricsParams{}.r_ws_m)) {
    ++ws_cycles_;
    if (active) ++ws_active_cycles_;
  }
  if (on_cycle_hook) on_cycle_hook(c);
  if (t >= next_metrics_s_) {
    next_metrics_s_ += 1.0;
    publish_metrics();
  }
}

void SessionTelemetry::on_event(const sim::SessionEvent& e) {
  if (publisher_) publisher_->publish_event(std::llround(e.t_s * 1e6), static_cast<int>(e.kind), e.text);
  if (print_events_) std::printf("  %8.3f s  %-11s %s\n", e.t_s, sim::to_string(e.kind), e.text.c_str());
}

void SessionTelemetry::publish_metrics() {
  telemetry::MetricsSnapshot& m = metrics_;
  const double n = static_cast<double>(std::max<std::int64_t>(m.cycles, 1));
  m.r_idle_pct = 100.0 * static_cast<double>(idle_cycles_) / n;
  m.c_act_ws_pct = ws_cycles_ > 0 ? 100.0 * static_cast<double>(ws_active_cycles_) / static_cast<double>(ws_cycles_) : std::nan("");
  m.t_stop_rms_s = std::sqrt(t_stop_sq_ / n);
  for (int z = 0; z < robot::kNumCapsules; ++z) m.r_sz_rms_m[z] = std::sqrt(r_sq_[z] / n);
  if (inputs_rejected) m.inputs_rejected = inputs_rejected();
  if (publisher_) publisher_->publish_metrics(m);
}

void SessionTelemetry::finish() {
  publish_metrics();
  if (publisher_) publisher_->close();
}

}  // namespace dynzone::app
