#pragma once
// What `sim`, `replay` and `live` share: parsing the approach and solver, choosing the task (a
// scenario file or a seeded random task), the video options. The files a session writes are
// app/session_outputs.hpp's.

#include "robot/model.hpp"
#include "safety/supervisor.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace dynzone::app {

struct SessionVideoOptions;
/// --video, --stream-images URL, --stream-rate HZ.
void add_video_options(CLI::App& cmd, SessionVideoOptions& options);
/// Throws std::runtime_error naming --stream-rate when it is not in (0, 1000] images per second.
void check_video_options(const SessionVideoOptions& options);

/// The supervisor's rules that a user may switch, shared by `sim`, `replay`, `live` and (the stop
/// end) `campaign`: --stop-end, --directed-speed, --static-zones, --torque-margin, --tracking-error.
struct RuleOptions {
  std::string stop_end = "free";
  std::string directed_speed = "auto";
  std::string static_zones = "per-capsule";
  double torque_margin = safety::StopTimeParams{}.torque_margin;
  double tracking_error_m = safety::kTrackingErrorBound_m;
  void add_to(CLI::App& cmd);
  /// Sets them in `p` (whose approach is already chosen); throws std::runtime_error naming the
  /// option and value that is not one.
  void apply(safety::SupervisorParams& p) const;
};
/// "free" or "initial"; throws std::runtime_error naming --stop-end otherwise.
robot::StopEnd parse_stop_end(const std::string& text);

/// How `replay` and `live` judge the human input and the cycle's timing: --max-age, --max-gap,
/// --late-allowance ("auto": 0 on the simulated clock, 10 ms in real time; docs/safety.md), the
/// restart's --restart-dwell and --restart-margin, and the person tracker's --forget-after.
struct FreshnessOptions {
  double max_age_s = safety::SupervisorParams{}.max_human_age_s;
  double max_gap_s = safety::SupervisorParams{}.max_human_gap_s;
  std::string late_allowance = "auto";
  double restart_dwell_s = safety::SupervisorParams{}.restart_dwell_s;
  double restart_margin_m = safety::SupervisorParams{}.restart_margin_m;
  double forget_after_s = 0.5;
  void add_to(CLI::App& cmd);
  /// Throws std::runtime_error naming the option that is out of range.
  void apply(safety::SupervisorParams& p, bool realtime) const;
};
/// The lateness allowance of real-time sessions: measured on the development VM, where a 5 ms
/// periodic thread wakes up to about 6 ms late every few seconds (docs/safety.md).
inline constexpr double kRealtimeLateAllowance_s = 0.010;

/// One line for the start of a session: the rules and limits in force.
std::string describe_rules(const safety::SupervisorParams& p, bool realtime);

/// "1", "2" or "3"; throws std::runtime_error naming --approach otherwise.
safety::Approach parse_approach(const std::string& text);
/// "exact" or "ipopt"; throws std::runtime_error naming --solver otherwise.
safety::StopSolver parse_solver(const std::string& text);

struct TaskChoice {
  std::vector<robot::Vector7d> waypoints;  ///< [0] is the start configuration.
  double t_wp_s = 2.0;
  std::string task;        ///< The scenario's name or "random".
  std::int64_t seed = -1;  ///< The random task's seed; -1 for a scenario.
  /// "scenario 'table1'" or "random task seed 7".
  [[nodiscard]] std::string describe() const;
};
/// The scenario at `scenario_path` if it is not empty, else the random task of `seed`.
TaskChoice choose_task(const robot::Model& model, const std::string& scenario_path, std::uint64_t seed, int num_waypoints);

}  // namespace dynzone::app
