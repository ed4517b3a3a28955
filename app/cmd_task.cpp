// `dynzone task check`: checks a way-point task (the paper's Table 1 by default) and a freshly
// generated random task against every limit of the model and prints, per segment, how close each
// comes to its velocity and torque limits and how much clearance it keeps to itself and the floor.
// Exits 1 when a ratio exceeds 1 or a gap is negative (the task is infeasible), after the table.
#include "app/cli.hpp"
#include "app/scenario.hpp"
#include "robot/dynamics.hpp"
#include "robot/kinematics.hpp"
#include "robot/trajectory.hpp"
#include "core/capsule.hpp"
#include "safety/task_generator.hpp"

#include <CLI/CLI.hpp>

#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace dynzone::app {
namespace {

using robot::Vector7d;

// Prints the table; returns the first infeasible segment, described, or "".
std::string print_task(const robot::Model& m, const std::string& title, const std::vector<Vector7d>& waypoints, double t_wp_s,
                       double floor_z_m) {
  const std::vector<SegmentCheck> checks = check_task(m, waypoints, t_wp_s, floor_z_m);
  std::printf("\n%s: %zu way points, %.1f s per segment, %.1f s in all\n", title.c_str(), waypoints.size() - 1, t_wp_s,
              t_wp_s * static_cast<double>(checks.size()));
  if (floor_z_m != 0.0) std::printf("  floor at z = %.3f m in the base frame (the scenario's floor_z_m)\n", floor_z_m);
  std::printf("  %-7s %-22s %-22s %-18s %s\n", "segment", "peak |qd|/limit", "peak |tau|/limit", "self gap [m]", "floor gap [m]");
  std::string first;
  for (size_t k = 0; k < checks.size(); ++k) {
    const SegmentCheck& c = checks[k];
    const std::string why = c.violation();
    std::printf("  %zu -> %zu  %6.3f (joint %d)         %6.3f (joint %d)         %8.3f           %8.3f%s\n", k, k + 1, c.velocity_ratio,
                c.velocity_joint, c.torque_ratio, c.torque_joint, c.self_gap_m, c.floor_gap_m, why.empty() ? "" : "  INFEASIBLE");
    if (first.empty() && !why.empty()) first = "segment " + std::to_string(k) + " -> " + std::to_string(k + 1) + ": " + why;
  }
  return first;
}

}  // namespace

void add_task_commands(CLI::App& app) {
  struct Options {
    std::string scenario = data_dir() + "/scenarios/table1.yaml";
    std::string seed = "1";  // text: CLI11 would wrap "-1" into 2^64 - 1
  };
  auto opt = std::make_shared<Options>();
  CLI::App* task_cmd = app.add_subcommand("task", "Way-point tasks");
  task_cmd->require_subcommand(1);
  CLI::App* demo = task_cmd->add_subcommand("check", "Check a scenario and a random task against every limit of the model");
  demo->add_option("--scenario", opt->scenario, "way-point scenario to check")->capture_default_str();
  demo->add_option("--seed", opt->seed, "seed of the random task")->capture_default_str();
  demo->callback([opt] {
    std::uint64_t seed = 0;
    const char* end = opt->seed.data() + opt->seed.size();
    const auto parsed = std::from_chars(opt->seed.data(), end, seed);
    if (opt->seed.empty() || !std::isdigit(static_cast<unsigned char>(opt->seed[0])) || parsed.ec != std::errc() || parsed.ptr != end)
      throw std::runtime_error("--seed = '" + opt->seed + "' must be an integer in [0, 2^64 - 1]");
    const robot::Model m = robot::load_model(default_urdf_path(), default_params_path());
    std::printf("dynzone task check — model '%s', %.3f kg, %d capsules\n", m.name.c_str(), m.total_mass_kg(), robot::kNumCapsules);
    const Scenario s = read_scenario(opt->scenario, m);
    const std::string scenario_problem =
        print_task(m, "scenario '" + s.name + "' (" + opt->scenario + ")", s.waypoints_rad, s.t_wp_s, s.floor_z_m);
    const auto start = std::chrono::steady_clock::now();
    const safety::GeneratedTask task = safety::generate_random_task(m, seed);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::string random_problem = print_task(m, "random task, seed " + std::to_string(seed), task.waypoints, task.t_wp_s, 0.0);
    std::printf("  generated in %.0f ms from %d draws: %s\n", ms, task.draws, task.rejected.summary().c_str());
    std::printf(
        "\nA valid task keeps every ratio <= 1 and both gaps >= 0; the paper's generator makes one joint\n"
        "reach its velocity limit (ratio 1.000) in every segment.\n");
    if (!scenario_problem.empty())
      throw std::runtime_error("scenario '" + opt->scenario + "' is infeasible: " + scenario_problem +
                               " (t_wp_s = " + std::to_string(s.t_wp_s) + " s); sim, replay and live refuse it");
    if (!random_problem.empty())
      throw std::runtime_error("the random task of seed " + std::to_string(seed) + " is infeasible: " + random_problem);
  });
}

}  // namespace dynzone::app
