#include "sim/metrics.hpp"

#include "safety/geometry.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dynzone::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json number(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

template <typename Range>
nlohmann::json numbers(const Range& values) {
  nlohmann::json out = nlohmann::json::array();
  for (double v : values) out.push_back(number(v));
  return out;
}

}  // namespace

void MetricsParams::validate() const {
  if (!(idle_threshold_radps > 0.0) || !std::isfinite(idle_threshold_radps))
    throw std::invalid_argument("idle_threshold_radps = " + std::to_string(idle_threshold_radps) + " must be > 0");
  if (!(r_ws_m > 0.0) || !std::isfinite(r_ws_m)) throw std::invalid_argument("r_ws_m = " + std::to_string(r_ws_m) + " must be > 0");
}

std::vector<Interval> braking_intervals(const TimeSeries& series) {
  std::vector<Interval> out;
  for (const CycleSample& c : series.cycles)
    if (c.stop_engaged) out.push_back({c.stop_start_s, c.stop_start_s + c.stop_duration_s});
  return out;
}

std::vector<Interval> stop_periods(const TimeSeries& series) {
  std::vector<Interval> out;
  for (const CycleSample& c : series.cycles) {
    if (c.stop_engaged) out.push_back({c.stop_start_s, std::max(c.stop_start_s, series.t_end_s)});
    if (c.restart_engaged && !out.empty()) out.back().end_s = c.t_s;
  }
  return out;
}

std::vector<Interval> standstill_intervals(const TimeSeries& series) {
  const std::vector<Interval> brake = braking_intervals(series), stops = stop_periods(series);
  std::vector<Interval> out;
  for (size_t i = 0; i < stops.size(); ++i) out.push_back({brake[i].end_s, std::max(brake[i].end_s, stops[i].end_s)});
  return out;
}

bool human_in_workspace(const safety::HumanCapsules& human, double r_ws_m) {
  for (int h = 0; h < human.count; ++h) {
    const safety::Capsule& c = human.capsules[h];
    if (safety::horizontal_distance_to_z_axis_m(c.axis) < r_ws_m + c.radius_m) return true;
  }
  return false;
}

double min_surface_distance_m(const robot::RobotCapsules& robot, const safety::HumanCapsules& human) {
  // Each capsule lies in the sphere about its axis's middle of radius half-length + radius, so a
  // pair whose spheres are farther apart than the nearest pair so far cannot be nearer: skipped.
  std::array<Eigen::Vector3d, safety::kMaxHumanCapsules> centre;
  std::array<double, safety::kMaxHumanCapsules> reach{};
  for (int h = 0; h < human.count; ++h) {
    const safety::Capsule& c = human.capsules[h];
    centre[h] = 0.5 * (c.axis.a_m + c.axis.b_m);
    reach[h] = 0.5 * (c.axis.b_m - c.axis.a_m).norm() + c.radius_m;
  }
  double d = std::numeric_limits<double>::infinity();
  for (const robot::CapsulePose& r : robot) {
    const safety::Capsule rc{safety::Segment{r.a_Base_m, r.b_Base_m}, r.radius_m};
    const Eigen::Vector3d rc_centre = 0.5 * (r.a_Base_m + r.b_Base_m);
    const double rc_reach = 0.5 * (r.b_Base_m - r.a_Base_m).norm() + r.radius_m;
    for (int h = 0; h < human.count; ++h) {
      if ((rc_centre - centre[h]).norm() - rc_reach - reach[h] >= d) continue;
      d = std::min(d, safety::capsule_distance_m(rc, human.capsules[h]));
    }
  }
  return d;
}

SimMetrics compute_metrics(const TimeSeries& series, const MetricsParams& params) {
  params.validate();
  if (series.control.empty() || series.cycles.empty()) throw std::invalid_argument("compute_metrics: the time series is empty");
  SimMetrics m;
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

  std::vector<double> late_ms;
  late_ms.reserve(series.cycles.size());
  for (const CycleSample& c : series.cycles) {
    if (c.t_s >= series.t_end_s && series.finished) break;
    late_ms.push_back(1e3 * c.late_s);
    if (!c.stop_engaged) continue;
    if (c.status == safety::CycleStatus::kDeadlineMissed)
      ++m.stops_for_deadline;
    else if (safety::forces_stop(c.status))
      ++m.stops_for_input;
    else
      ++m.stops_for_person;
  }
  if (!late_ms.empty()) {
    auto percentile = [&](double p) {
      const size_t k = static_cast<size_t>(std::floor(p * static_cast<double>(late_ms.size() - 1)));
      std::nth_element(late_ms.begin(), late_ms.begin() + static_cast<long>(k), late_ms.end());
      return late_ms[k];
    };
    m.late_max_ms = percentile(1.0);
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

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kStop:
      return "stop";
    case EventKind::kRestart:
      return "restart";
    case EventKind::kFallback:
      return "fallback";
    case EventKind::kStaleInput:
      return "stale_input";
    case EventKind::kError:
      return "error";
    case EventKind::kPerson:
      return "person";
  }
  return "unknown";
}

const char* to_string(EndReason reason) {
  switch (reason) {
    case EndReason::kFinished:
      return "finished";
    case EndReason::kTimeLimit:
      return "time_limit";
    case EndReason::kSourceEnded:
      return "source_ended";
    case EndReason::kInterrupted:
      return "interrupted";
    case EndReason::kRobotFault:
      return "robot_fault";
  }
  return "unknown";
}

std::string events_to_json(const std::vector<SessionEvent>& events) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const SessionEvent& e : events) {
    nlohmann::ordered_json row;
    row["t_s"] = e.t_s;
    row["kind"] = to_string(e.kind);
    row["text"] = e.text;
    j.push_back(std::move(row));
  }
  return j.dump(2) + "\n";
}

std::string metrics_to_json(const RunInfo& info, const SimMetrics& m) {
  nlohmann::ordered_json j;
  j["approach"] = info.approach;
  j["solver"] = info.solver;
  j["stop_end"] = info.stop_end;
  j["task"] = info.task;
  j["seed"] = info.seed;
  j["run"] = info.run;
  j["finished"] = m.finished;
  j["end_reason"] = to_string(m.end_reason);
  j["t_time_s"] = number(m.t_time_s);
  j["r_idle_pct"] = number(m.r_idle_pct);
  j["c_act_ws_pct"] = number(m.c_act_ws_pct);
  j["human_in_workspace_s"] = number(m.human_in_workspace_s);
  j["r_stops"] = m.r_stops;
  j["stops_per_min"] = number(m.stops_per_min);
  j["stops_for_person"] = m.stops_for_person;
  j["stops_for_input"] = m.stops_for_input;
  j["stops_for_deadline"] = m.stops_for_deadline;
  j["late_p50_ms"] = number(m.late_p50_ms);
  j["late_p99_ms"] = number(m.late_p99_ms);
  j["late_max_ms"] = number(m.late_max_ms);
  j["t_stop_rms_s"] = number(m.t_stop_rms_s);
  j["r_sz_rms_m"] = numbers(m.r_sz_rms_m);
  j["tau_stop_max_Nm"] = numbers(std::vector<double>(m.tau_stop_max_Nm.data(), m.tau_stop_max_Nm.data() + robot::kNumJoints));
  j["min_distance_m"] = number(m.min_distance_m);
  j["contacts_while_moving"] = m.contacts_while_moving;
  j["contacts_above_idle_speed"] = m.contacts_above_idle_speed;
  j["contact_qd_max_radps"] = number(m.contact_qd_max_radps);
  j["contacts_fast_human"] = m.contacts_fast_human;
  j["human_fastest_mps"] = number(m.human_fastest_mps);
  j["human_too_fast_events"] = m.human_too_fast_events;
  j["tracking_rms_rad"] = number(m.tracking_rms_rad);
  j["tracking_max_rad"] = number(m.tracking_max_rad);
  j["tracking_max_m"] = number(m.tracking_max_m);
  j["tau_clamped_steps"] = m.tau_clamped_steps;
  j["waypoint_times_s"] = numbers(m.waypoint_times_s);
  return j.dump(2) + "\n";
}

void metrics_from_json(const std::string& text, const std::string& where, RunInfo& info, SimMetrics& m) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(where + ": malformed JSON: " + e.what());
  }
  std::string field;
  auto num = [&](const nlohmann::json& v) { return v.is_null() ? kNaN : v.get<double>(); };
  auto get = [&](const char* key) -> const nlohmann::json& {
    field = key;
    if (!j.is_object() || !j.contains(key)) throw std::runtime_error(where + ": missing field '" + field + "'");
    return j.at(key);
  };
  try {
    info.approach = get("approach").get<int>();
    info.solver = get("solver").get<std::string>();
    info.task = get("task").get<std::string>();
    info.seed = get("seed").get<std::int64_t>();
    info.run = get("run").get<int>();
    m.finished = get("finished").get<bool>();
    m.end_reason = m.finished ? EndReason::kFinished : EndReason::kTimeLimit;
    if (j.is_object() && j.contains("end_reason"))
      for (const EndReason r :
           {EndReason::kFinished, EndReason::kTimeLimit, EndReason::kSourceEnded, EndReason::kInterrupted, EndReason::kRobotFault})
        if (j.at("end_reason") == to_string(r)) m.end_reason = r;
    m.t_time_s = num(get("t_time_s"));
    m.r_idle_pct = num(get("r_idle_pct"));
    m.c_act_ws_pct = num(get("c_act_ws_pct"));
    m.human_in_workspace_s = num(get("human_in_workspace_s"));
    m.r_stops = get("r_stops").get<int>();
    m.t_stop_rms_s = num(get("t_stop_rms_s"));
    const nlohmann::json& r = get("r_sz_rms_m");
    if (r.size() != robot::kNumCapsules) throw std::runtime_error(where + ": 'r_sz_rms_m' needs 4 entries");
    for (int k = 0; k < robot::kNumCapsules; ++k) m.r_sz_rms_m[k] = num(r[k]);
    const nlohmann::json& tau = get("tau_stop_max_Nm");
    if (tau.size() != robot::kNumJoints) throw std::runtime_error(where + ": 'tau_stop_max_Nm' needs 7 entries");
    for (int i = 0; i < robot::kNumJoints; ++i) m.tau_stop_max_Nm[i] = num(tau[i]);
    m.min_distance_m = num(get("min_distance_m"));
    m.contacts_while_moving = get("contacts_while_moving").get<int>();
    m.contacts_above_idle_speed = get("contacts_above_idle_speed").get<int>();
    m.contact_qd_max_radps = num(get("contact_qd_max_radps"));
    m.tracking_rms_rad = num(get("tracking_rms_rad"));
    m.tracking_max_rad = num(get("tracking_max_rad"));
    m.tau_clamped_steps = get("tau_clamped_steps").get<int>();
    // Fields added after the first release: optional, so older results still read.
    auto optional_num = [&](const char* key, double fallback) {
      field = key;
      return j.contains(key) ? num(j.at(key)) : fallback;
    };
    auto optional_int = [&](const char* key) {
      field = key;
      return j.contains(key) ? j.at(key).get<int>() : 0;
    };
    field = "stop_end";
    info.stop_end = j.contains("stop_end") ? j.at("stop_end").get<std::string>() : "free";
    m.stops_per_min = optional_num("stops_per_min", 0.0);
    m.stops_for_person = optional_int("stops_for_person");
    m.stops_for_input = optional_int("stops_for_input");
    m.stops_for_deadline = optional_int("stops_for_deadline");
    m.late_p50_ms = optional_num("late_p50_ms", 0.0);
    m.late_p99_ms = optional_num("late_p99_ms", 0.0);
    m.late_max_ms = optional_num("late_max_ms", 0.0);
    m.contacts_fast_human = optional_int("contacts_fast_human");
    m.tracking_max_m = optional_num("tracking_max_m", 0.0);
    m.human_fastest_mps = optional_num("human_fastest_mps", 0.0);
    m.human_too_fast_events = optional_int("human_too_fast_events");
    m.waypoint_times_s.clear();
    for (const auto& t : get("waypoint_times_s")) m.waypoint_times_s.push_back(num(t));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(where + ": field '" + field + "' has the wrong type: " + e.what());
  }
}

}  // namespace dynzone::sim
