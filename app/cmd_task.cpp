// `dynzone task check`: checks a way-point task (the paper's Table 1 by default) and a freshly
// generated random task against every limit of the model and prints, per segment, how close each
// comes to its velocity and torque limits and how much clearance it keeps to itself and the floor.
#include "app/cli.hpp"
#include "app/scenario.hpp"
#include "robot/dynamics.hpp"
#include "robot/kinematics.hpp"
#include "robot/trajectory.hpp"
#include "safety/geometry.hpp"
#include "safety/task_generator.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

namespace dynzone::app {
namespace {

using robot::Vector7d;

void print_task(const robot::Model& m, const std::string& title, const std::vector<Vector7d>& waypoints, double t_wp_s) {
  const robot::WaypointTrajectory task(waypoints, t_wp_s);
  std::printf("\n%s: %zu way points, %.1f s per segment, %.1f s in all\n", title.c_str(), waypoints.size() - 1, t_wp_s,
              task.duration_s());
  std::printf("  %-7s %-22s %-22s %-18s %s\n", "segment", "peak |qd|/limit", "peak |tau|/limit", "self gap [m]", "floor gap [m]");
  for (size_t k = 0; k < task.segments().size(); ++k) {
    const robot::Quintic& seg = task.segments()[k];
    double v = 0, tau = 0, self_gap = 1e9, floor_gap = 1e9;
    int v_joint = 0, tau_joint = 0;
    for (int step = 0; step <= 2000; ++step) {
      const robot::JointState s = seg.at(seg.duration_s() * step / 2000.0);
      const Vector7d vr = s.qd_radps.cwiseAbs().cwiseQuotient(m.limits.qd_max_radps);
      const Vector7d tr = robot::inverse_dynamics<double>(m, s.q_rad, s.qd_radps, s.qdd_radps2).cwiseAbs().cwiseQuotient(m.limits.tau_max_Nm);
      int j = 0;
      if (vr.maxCoeff(&j) > v) v = vr[j], v_joint = j;
      if (tr.maxCoeff(&j) > tau) tau = tr[j], tau_joint = j;
      const robot::RobotCapsules caps = robot::robot_capsules(m, robot::forward_kinematics(m, s.q_rad));
      for (const auto& pair : safety::kSelfCollisionPairs) {
        const safety::Capsule a{caps[pair[0]].a_Base_m, caps[pair[0]].b_Base_m, caps[pair[0]].radius_m};
        const safety::Capsule b{caps[pair[1]].a_Base_m, caps[pair[1]].b_Base_m, caps[pair[1]].radius_m};
        self_gap = std::min(self_gap, safety::capsule_distance_m(a, b));
      }
      for (int c = 1; c < robot::kNumCapsules; ++c)
        floor_gap = std::min(floor_gap, std::min(caps[c].a_Base_m.z(), caps[c].b_Base_m.z()) - caps[c].radius_m);
    }
    std::printf("  %zu -> %zu  %6.3f (joint %d)         %6.3f (joint %d)         %8.3f           %8.3f\n", k, k + 1, v,
                v_joint + 1, tau, tau_joint + 1, self_gap, floor_gap);
  }
}

}  // namespace

void add_task_commands(CLI::App& app) {
  struct Options {
    std::string scenario = data_dir() + "/scenarios/table1.yaml";
    std::uint64_t seed = 1;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* task_cmd = app.add_subcommand("task", "Way-point tasks");
  task_cmd->require_subcommand(1);
  CLI::App* demo = task_cmd->add_subcommand("check", "Check a scenario and a random task against every limit of the model");
  demo->add_option("--scenario", opt->scenario, "way-point scenario to check")->capture_default_str();
  demo->add_option("--seed", opt->seed, "seed of the random task")->capture_default_str();
  demo->callback([opt] {
    const robot::Model m = robot::load_model(default_urdf_path(), default_params_path());
    std::printf("dynzone task check — model '%s', %.3f kg, %d capsules\n", m.name.c_str(), m.total_mass_kg(), robot::kNumCapsules);
    const Scenario s = load_scenario(opt->scenario, m);
    print_task(m, "scenario '" + s.name + "' (" + opt->scenario + ")", s.waypoints_rad, s.t_wp_s);
    const auto start = std::chrono::steady_clock::now();
    const safety::GeneratedTask task = safety::generate_random_task(m, opt->seed);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    print_task(m, "random task, seed " + std::to_string(opt->seed), task.waypoints, task.t_wp_s);
    std::printf("  generated in %.0f ms from %d draws: %s\n", ms, task.draws, task.rejected.summary().c_str());
    std::printf("\nA valid task keeps every ratio <= 1 and both gaps >= 0; the paper's generator makes one joint\n"
                "reach its velocity limit (ratio 1.000) in every segment.\n");
  });
}

}  // namespace dynzone::app
