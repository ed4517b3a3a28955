#pragma once
// The oracle for session::MetricsAccumulator: the metrics of session/metrics.hpp computed the other way,
// from the whole series after the session — interval lists built first from every cycle, then
// one pass over the samples with a cursor per list, lateness percentiles by sorting. This was
// dynzone's own computation before the metrics were accumulated while a session runs; tests hold
// the running figures to it, bit for bit.
#include "session/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace dynzone::session::oracle {

inline SessionMetrics batch_metrics(const TimeSeries& series, const MetricsParams& params) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  params.validate();
  if (series.control.empty() || series.cycles.empty()) throw std::invalid_argument("compute_metrics: the time series is empty");
  SessionMetrics m;
  m.finished = series.finished;
  m.end_reason = series.end_reason;
  m.t_time_s = series.t_end_s;

  const std::vector<Interval> braking = braking_intervals(series), standstill = standstill_intervals(series);
  m.r_stops = static_cast<int>(braking.size());
  m.tau_stop_max_Nm.setConstant(braking.empty() ? kNaN : 0.0);

  long samples = 0, idle = 0, in_ws = 0, in_ws_active = 0;
  double tracking_sq = 0.0;
  bool moving_contact_before = false, fast_contact_before = false, too_fast_before = false;
  m.min_distance_m = std::numeric_limits<double>::infinity();
  m.contact_qd_max_radps = kNaN;
  // Braking and standstill intervals are in time order and do not overlap (a stop ends before the
  // next begins): one cursor each.
  size_t next_brake = 0, next_still = 0;
  for (const ControlSample& s : series.control) {
    if (s.t_s >= series.t_end_s) break;
    ++samples;
    const double qd_norm = s.qd_radps.norm();
    const bool active = qd_norm >= params.idle_threshold_radps;
    idle += !active;
    in_ws += s.human_in_workspace;
    in_ws_active += s.human_in_workspace && active;
    const robot::Vector7d e = s.q_rad - s.q_ref_rad;
    tracking_sq += e.squaredNorm();
    m.tracking_max_rad = std::max(m.tracking_max_rad, e.cwiseAbs().maxCoeff());
    m.tracking_max_m = std::max(m.tracking_max_m, s.tracking_error_m);
    m.tau_clamped_steps += s.tau_clamped;
    m.min_distance_m = std::min(m.min_distance_m, s.min_distance_m);
    m.human_fastest_mps = std::max(m.human_fastest_mps, s.human_speed_mps);
    m.human_too_fast_events += s.human_too_fast && !too_fast_before;
    too_fast_before = s.human_too_fast;
    while (next_still < standstill.size() && s.t_s >= standstill[next_still].end_s) ++next_still;
    const bool at_standstill = next_still < standstill.size() && standstill[next_still].contains(s.t_s);
    const bool contact = s.min_distance_m <= 0.0;
    if (contact) m.contact_qd_max_radps = std::isnan(m.contact_qd_max_radps) ? qd_norm : std::max(m.contact_qd_max_radps, qd_norm);
    const bool moving_contact = contact && !at_standstill, fast_contact = contact && active;
    if (moving_contact && !moving_contact_before) {
      if (s.human_too_fast)
        ++m.contacts_fast_human;
      else
        ++m.contacts_while_moving;
    }
    m.contacts_above_idle_speed += fast_contact && !fast_contact_before;
    moving_contact_before = moving_contact;
    fast_contact_before = fast_contact;
    while (next_brake < braking.size() && s.t_s >= braking[next_brake].end_s) ++next_brake;
    if (next_brake < braking.size() && braking[next_brake].contains(s.t_s))
      m.tau_stop_max_Nm = m.tau_stop_max_Nm.cwiseMax(s.tau_Nm.cwiseAbs());
  }
  if (samples == 0) throw std::invalid_argument("compute_metrics: no control sample before T-TIME");
  m.r_idle_pct = 100.0 * static_cast<double>(idle) / static_cast<double>(samples);
  m.c_act_ws_pct = in_ws > 0 ? 100.0 * static_cast<double>(in_ws_active) / static_cast<double>(in_ws) : kNaN;
  m.human_in_workspace_s = static_cast<double>(in_ws) * series.dt_s;
  m.tracking_rms_rad = std::sqrt(tracking_sq / (static_cast<double>(samples) * robot::kNumJoints));

  std::vector<double> late_s;
  late_s.reserve(series.cycles.size());
  for (const CycleSample& c : series.cycles) {
    if (c.t_s >= series.t_end_s && series.finished) break;
    late_s.push_back(c.late_s);
    if (!c.stop_engaged) continue;
    if (c.status == safety::CycleStatus::kDeadlineMissed)
      ++m.stops_for_deadline;
    else if (safety::forces_stop(c.status))
      ++m.stops_for_input;
    else
      ++m.stops_for_person;
  }
  if (!late_s.empty()) {
    // The k-th smallest by sorting, at the histogram's resolution (session/metrics.hpp).
    std::sort(late_s.begin(), late_s.end());
    m.late_max_ms = 1e3 * late_s.back();
    auto percentile = [&](double p) {
      const double v = late_s[static_cast<size_t>(std::floor(p * static_cast<double>(late_s.size() - 1)))];
      const long bin = lateness_bin(v);
      return bin < kLatenessBins ? static_cast<double>(bin) / kLatenessBinsPerMs : m.late_max_ms;
    };
    m.late_p99_ms = percentile(0.99);
    m.late_p50_ms = percentile(0.5);
  }
  m.stops_per_min = m.t_time_s > 0.0 ? 60.0 * m.r_stops / m.t_time_s : 0.0;

  long cycles = 0;
  double t_stop_sq = 0.0;
  std::array<double, robot::kNumCapsules> r_sq{};
  int target = series.cycles.front().target_waypoint;
  for (const CycleSample& c : series.cycles) {
    if (c.target_waypoint != target) {
      m.waypoint_times_s.push_back(c.t_s);
      target = c.target_waypoint;
    }
    if (c.t_s >= series.t_end_s) break;
    ++cycles;
    t_stop_sq += c.t_stop_s * c.t_stop_s;
    for (int k = 0; k < robot::kNumCapsules; ++k) r_sq[k] += c.r_sz_m[k] * c.r_sz_m[k];
  }
  if (series.finished) m.waypoint_times_s.push_back(series.t_end_s);
  const double n = static_cast<double>(std::max(cycles, 1L));
  m.t_stop_rms_s = std::sqrt(t_stop_sq / n);
  for (int k = 0; k < robot::kNumCapsules; ++k) m.r_sz_rms_m[k] = std::sqrt(r_sq[k] / n);
  return m;
}

}  // namespace dynzone::session::oracle
