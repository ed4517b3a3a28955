#pragma once
// What `sim`, `replay` and `live` share: parsing the approach and solver, choosing the task (a
// scenario file or a seeded random task) and writing a session's outputs.

#include "robot/model.hpp"
#include "safety/supervisor.hpp"
#include "sim/metrics.hpp"
#include "sim/sim_runner.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace dynzone::app {

struct SessionVideoOptions;
/// --video, --stream-images URL, --stream-rate HZ, --video-size WxH.
void add_video_options(CLI::App& cmd, SessionVideoOptions& options);

/// "1", "2" or "3"; throws std::runtime_error naming --approach otherwise.
safety::Approach parse_approach(const std::string& text);
/// "exact" or "ipopt"; throws std::runtime_error naming --solver otherwise.
safety::StopSolver parse_solver(const std::string& text);

struct TaskChoice {
  std::vector<robot::Vector7d> waypoints;   ///< [0] is the start configuration.
  double t_wp_s = 2.0;
  std::string task;                         ///< The scenario's name or "random".
  std::int64_t seed = -1;                   ///< The random task's seed; -1 for a scenario.
  /// "scenario 'table1'" or "random task seed 7".
  [[nodiscard]] std::string describe() const;
};
/// The scenario at `scenario_path` if it is not empty, else the random task of `seed`.
TaskChoice choose_task(const robot::Model& model, const std::string& scenario_path, std::uint64_t seed, int num_waypoints);

/// Writes DIR/control.csv, cycles.csv, events.json and metrics.json (see sim/sim_runner.hpp).
void write_session_files(const std::string& dir, const sim::SimResult& result, const sim::RunInfo& info);

}  // namespace dynzone::app
