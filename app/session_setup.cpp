#include "app/session_setup.hpp"

#include "app/scenario.hpp"
#include "app/session_video.hpp"
#include "safety/task_generator.hpp"

#include <cstdio>
#include <stdexcept>

namespace dynzone::app {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

safety::Approach parse_approach(const std::string& text) {
  if (text == "1") return safety::Approach::kOptimized;
  if (text == "2") return safety::Approach::kTentative;
  if (text == "3") return safety::Approach::kStaticIso;
  throw std::runtime_error("--approach '" + text + "' is not an approach (1, 2 or 3)");
}

safety::StopSolver parse_solver(const std::string& text) {
  if (text == "exact") return safety::StopSolver::kExact;
  if (text == "ipopt") return safety::StopSolver::kIpopt;
  throw std::runtime_error("--solver '" + text + "' is not a solver (exact or ipopt)");
}

robot::StopEnd parse_stop_end(const std::string& text) {
  if (text == "free") return robot::StopEnd::kMinimumJerk;
  if (text == "initial") return robot::StopEnd::kInitial;
  throw std::runtime_error("--stop-end '" + text +
                           "' is not a stop end (free: the minimum-jerk free end; initial: the paper's q_s,f = q_s,i)");
}

void RuleOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--stop-end", stop_end, "where a stop ends: free (minimum-jerk free end) or initial (the paper's literal q_s,f = q_s,i)")
      ->capture_default_str();
  cmd.add_option("--directed-speed", directed_speed,
                 "robot speed in the zones: auto (end-caps for approaches 1 and 3, undirected for 2), end-caps (eq. 9), conservative "
                 "(every point of the capsule) or undirected")
      ->capture_default_str();
  cmd.add_option("--static-zones", static_zones, "Approach 3's zones: per-capsule or uniform (one radius for all, as the paper states)")
      ->capture_default_str();
  cmd.add_option("--torque-margin", torque_margin, "stops are planned against (1 - margin) tau_max, leaving the controller room")
      ->capture_default_str();
  cmd.add_option("--tracking-error", tracking_error_m,
                 "the arm's largest tracking error, added to xi [m] (measure it on a real robot: docs/safety.md)")
      ->capture_default_str();
}

void RuleOptions::apply(safety::SupervisorParams& p) const {
  p.stop_time.stop_end = parse_stop_end(stop_end);
  if (directed_speed == "auto")
    p.separation.directed_speed = safety::default_directed_speed(p.approach);
  else if (directed_speed == "end-caps")
    p.separation.directed_speed = safety::DirectedSpeed::kEndCaps;
  else if (directed_speed == "conservative")
    p.separation.directed_speed = safety::DirectedSpeed::kConservative;
  else if (directed_speed == "undirected")
    p.separation.directed_speed = safety::DirectedSpeed::kUndirected;
  else
    throw std::runtime_error("--directed-speed '" + directed_speed + "' is not auto, end-caps, conservative or undirected");
  if (static_zones == "per-capsule")
    p.static_zones = safety::StaticZoneShape::kPerCapsule;
  else if (static_zones == "uniform")
    p.static_zones = safety::StaticZoneShape::kUniform;
  else
    throw std::runtime_error("--static-zones '" + static_zones + "' is not per-capsule or uniform");
  if (!(torque_margin >= 0.0 && torque_margin <= 0.5))
    throw std::runtime_error("--torque-margin " + num(torque_margin) + " must be in [0, 0.5]");
  p.stop_time.torque_margin = torque_margin;
  if (!(tracking_error_m >= 0.0 && tracking_error_m <= 0.1))
    throw std::runtime_error("--tracking-error " + num(tracking_error_m) + " must be in [0, 0.1] m");
  p.tracking_error_m = tracking_error_m;
}

void FreshnessOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--max-age", max_age_s, "human data captured longer ago than this means 'human unknown': stop [s]")->capture_default_str();
  cmd.add_option("--max-gap", max_gap_s, "no skeleton list for longer than this means 'human unknown': stop [s]")->capture_default_str();
  cmd.add_option("--late-allowance", late_allowance,
                 "cycle lateness the zones are sized for [s], or auto (0 on the simulated clock, 0.010 in real time)")
      ->capture_default_str();
  cmd.add_option("--restart-dwell", restart_dwell_s, "the restart's look-ahead must be clear this long before it starts [s]")
      ->capture_default_str();
  cmd.add_option("--restart-margin", restart_margin_m, "... by at least this clearance [m]")->capture_default_str();
  cmd.add_option("--forget-after", forget_after_s,
                 "a person not reported this long whose reach stays outside the workspace is forgotten [s]")
      ->capture_default_str();
}

void FreshnessOptions::apply(safety::SupervisorParams& p, bool realtime) const {
  auto in = [](double v, double lo, double hi, const char* option, const char* unit) {
    if (!(v >= lo && v <= hi))
      throw std::runtime_error(std::string(option) + " " + num(v) + " must be in [" + num(lo) + ", " + num(hi) + "] " + unit);
  };
  // Upper limits: beyond them the zones grow past the workspace and the watchdog means nothing.
  in(max_age_s, 1e-3, 2.0, "--max-age", "s");
  in(max_gap_s, 1e-3, 2.0, "--max-gap", "s");
  in(restart_dwell_s, 0.0, 10.0, "--restart-dwell", "s");
  in(restart_margin_m, 0.0, 1.0, "--restart-margin", "m");
  in(forget_after_s, 1e-3, 60.0, "--forget-after", "s");
  p.max_human_age_s = max_age_s;
  p.max_human_gap_s = max_gap_s;
  p.restart_dwell_s = restart_dwell_s;
  p.restart_margin_m = restart_margin_m;
  if (late_allowance == "auto") {
    p.late_allowance_s = realtime ? kRealtimeLateAllowance_s : 0.0;
  } else {
    double v = 0.0;
    try {
      size_t used = 0;
      v = std::stod(late_allowance, &used);
      if (used != late_allowance.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::runtime_error("--late-allowance '" + late_allowance + "' is not a number of seconds or auto");
    }
    in(v, 0.0, 0.1, "--late-allowance", "s");
    p.late_allowance_s = v;
  }
}

std::string describe_rules(const safety::SupervisorParams& p, bool realtime) {
  char b[400];
  std::snprintf(b, sizeof b,
                "  human data up to %.2f s old (capture to now) with lists at most %.2f s apart; stop end %s, %s speed, torque margin "
                "%.0f %%; restart after %.2f s clear by %.2f m",
                p.max_human_age_s, p.max_human_gap_s, robot::to_string(p.stop_time.stop_end),
                safety::to_string(p.separation.directed_speed), 100.0 * p.stop_time.torque_margin, p.restart_dwell_s, p.restart_margin_m);
  std::string out = b;
  if (realtime) {
    std::snprintf(b, sizeof b, "\n  real time: zones sized for cycles up to %.1f ms late; %s", 1e3 * p.late_allowance_s,
                  p.deadline == safety::DeadlineRule::kOff ? "later cycles are measured (the simulated robot is not stopped for them)"
                                                           : "a later cycle stops the robot");
    out += b;
  }
  return out + "\n";
}

void add_video_options(CLI::App& cmd, SessionVideoOptions& o) {
  cmd.add_flag("--video", o.video, "render the session overlay (robot, zones, person) into OUT/session.mp4");
  cmd.add_option("--stream-images", o.stream_url, "publish the overlay as JPEG bot_core.image_t on OVERLAY_IMAGE at this LCM URL");
  cmd.add_option("--stream-rate", o.stream_rate_hz, "images per second of session time on the stream")->capture_default_str();
}

void check_video_options(const SessionVideoOptions& o) {
  if (!(o.stream_rate_hz > 0.0 && o.stream_rate_hz <= 1000.0))
    throw std::runtime_error("--stream-rate " + num(o.stream_rate_hz) + " must be in (0, 1000] images per second");
}

std::string TaskChoice::describe() const { return seed >= 0 ? "random task seed " + std::to_string(seed) : "scenario '" + task + "'"; }

TaskChoice choose_task(const robot::Model& model, const std::string& scenario_path, std::uint64_t seed, int num_waypoints) {
  TaskChoice c;
  if (!scenario_path.empty()) {
    const Scenario s = load_scenario(scenario_path, model);
    c.waypoints = s.waypoints_rad;
    c.t_wp_s = s.t_wp_s;
    c.task = s.name;
    return c;
  }
  if (num_waypoints < 1 || num_waypoints > robot::WaypointTrajectory::kMaxWaypoints)
    throw std::runtime_error("--waypoints = " + std::to_string(num_waypoints) + " must be in [1, " +
                             std::to_string(robot::WaypointTrajectory::kMaxWaypoints) + "]");
  safety::TaskGeneratorParams params;
  params.num_waypoints = num_waypoints;
  const safety::GeneratedTask task = safety::generate_random_task(model, seed, params);
  c.waypoints = task.waypoints;
  c.t_wp_s = task.t_wp_s;
  c.task = "random";
  c.seed = static_cast<std::int64_t>(seed);
  return c;
}

}  // namespace dynzone::app
