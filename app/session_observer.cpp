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
  const session::MetricsAccumulator& a = c.metrics;
  m.utime_us = utime;
  m.t_task_s = t;
  m.cycles = a.cycles();
  m.num_stops = a.stops();
  m.deadline_misses = a.deadline_misses();
  m.cycle_lateness_max_s = a.late_max_s();
  if (t >= next_metrics_s_) {
    next_metrics_s_ += 1.0;
    m.r_idle_pct = a.r_idle_pct();
    m.c_act_ws_pct = a.c_act_ws_pct();
    m.t_stop_rms_s = a.t_stop_rms_s();
    m.r_sz_rms_m = a.r_sz_rms_m();
    publish_metrics();
  }
}

void SessionTelemetry::on_event(const session::SessionEvent& e) {
  if (publisher_) publisher_->publish_event(std::llround(e.t_s * 1e6), static_cast<int>(e.kind), e.text);
  if (print_events_) std::printf("  %8.3f s  %-11s %s\n", e.t_s, session::to_string(e.kind), e.text.c_str());
}

void SessionTelemetry::publish_metrics() {
  if (inputs_rejected) metrics_.inputs_rejected = inputs_rejected();
  if (publisher_) publisher_->publish_metrics(metrics_);
}

void SessionTelemetry::finish(const session::SessionMetrics& final_metrics) {
  telemetry::MetricsSnapshot& m = metrics_;
  m.t_task_s = final_metrics.t_time_s;
  m.r_idle_pct = final_metrics.r_idle_pct;
  m.c_act_ws_pct = final_metrics.c_act_ws_pct;
  m.num_stops = final_metrics.r_stops;
  m.t_stop_rms_s = final_metrics.t_stop_rms_s;
  m.r_sz_rms_m = final_metrics.r_sz_rms_m;
  publish_metrics();
  if (publisher_) publisher_->close();
}

}  // namespace dynzone::app
