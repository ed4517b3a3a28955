// `dynzone robot info` and `dynzone robot tau`: commands for users checking the model.
// `dynzone robot driver --sim`: the Bullet Panda behind drake-franka-driver's LCM protocol
// (bridge/driver_sim.hpp), the peer of `--robot lcm` sessions where there is no Panda.
#include "app/cli.hpp"
#include "app/scenario.hpp"
#include "app/session_setup.hpp"
#include "bridge/driver_sim.hpp"
#include "robot/dynamics.hpp"
#include "robot/model.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <iostream>
#include <memory>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dynzone::app {
namespace {

using robot::Vector7d;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

Vector7d parse_joint_vector(const std::string& text, const std::string& option) {
  std::istringstream in(text);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    try {
      size_t used = 0;
      values.push_back(std::stod(token, &used));
      if (used != token.size()) throw std::invalid_argument(token);
    } catch (const std::exception&) {
      throw std::runtime_error(option + ": '" + token + "' is not a number");
    }
  }
  if (values.size() != robot::kNumJoints)
    throw std::runtime_error(option + " needs " + std::to_string(robot::kNumJoints) + " numbers, got " + std::to_string(values.size()) +
                             " ('" + text + "')");
  Vector7d v;
  for (int i = 0; i < robot::kNumJoints; ++i) v[i] = values[i];
  if (!v.allFinite()) throw std::runtime_error(option + " has a non-finite entry ('" + text + "')");
  return v;
}

std::vector<double> to_list(const Vector7d& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

struct ModelOptions {
  std::string urdf = default_urdf_path();
  std::string params = default_params_path();
  void add_to(CLI::App& cmd) {
    cmd.add_option("--urdf", urdf, "URDF of the arm")->capture_default_str();
    cmd.add_option("--params", params, "YAML parameter file (limits, friction, capsules)")->capture_default_str();
  }
};

void print_info(const robot::Model& m, const ModelOptions& files) {
  std::printf("model        %s\nurdf         %s\nparameters   %s\n", m.name.c_str(), files.urdf.c_str(), files.params.c_str());
  std::printf("gravity      (%.5f, %.5f, %.5f) m/s^2\n", m.gravity_Base_mps2.x(), m.gravity_Base_mps2.y(), m.gravity_Base_mps2.z());
  std::printf("total mass   %.4f kg (links 1-7)\n\n", m.total_mass_kg());
  std::printf("%-13s %9s %9s %8s %8s %9s %7s %8s\n", "joint", "q_min", "q_max", "qd_max", "qdd_max", "qddd_max", "tau_max", "mass");
  std::printf("%-13s %9s %9s %8s %8s %9s %7s %8s\n", "", "[rad]", "[rad]", "[rad/s]", "[rad/s2]", "[rad/s3]", "[Nm]", "[kg]");
  const robot::JointLimits& L = m.limits;
  for (int i = 0; i < robot::kNumJoints; ++i)
    std::printf("%-13s %9.4f %9.4f %8.4f %8.2f %9.0f %7.1f %8.4f\n", m.joints[i].name.c_str(), L.q_min_rad[i], L.q_max_rad[i],
                L.qd_max_radps[i], L.qdd_max_radps2[i], L.qddd_max_radps3[i], L.tau_max_Nm[i], m.links[i].mass_kg);
  std::printf("\n%-15s %-12s %-26s %-26s %8s\n", "capsule", "link", "a [m, link frame]", "b [m, link frame]", "r_v [m]");
  for (const auto& c : m.capsules) {
    const std::string link = c.link == 0 ? "panda_link0" : m.links[c.link - 1].name;
    char a[64], b[64];
    std::snprintf(a, sizeof a, "(%.4f, %.4f, %.4f)", c.a_Link_m.x(), c.a_Link_m.y(), c.a_Link_m.z());
    std::snprintf(b, sizeof b, "(%.4f, %.4f, %.4f)", c.b_Link_m.x(), c.b_Link_m.y(), c.b_Link_m.z());
    std::printf("%-15s %-12s %-26s %-26s %8.3f\n", c.name.c_str(), link.c_str(), a, b, c.radius_m);
  }
}

struct DriverOptions {
  ModelOptions files;
  bool sim = false;
  std::string mode = "velocity";
  std::string scenario;
  std::int64_t seed = -1;
  int waypoints = 5;
  std::string q0;
  bridge::DriverSimParams params;
};

void run_driver(const DriverOptions& o) {
  if (!o.sim)
    throw std::runtime_error(
        "robot driver needs --sim: a real Panda is driven by drake-franka-driver's franka_driver_v4 "
        "(docs/sessions.md), which speaks the same protocol");
  const robot::Model model = robot::load_model(o.files.urdf, o.files.params);
  bridge::DriverSimParams p = o.params;
  p.mode = bridge::parse_control_mode(o.mode, "--control-mode");
  if (!(p.expire_s > 0.0 && p.expire_s <= 10.0)) throw std::runtime_error("--expire-sec " + num(p.expire_s) + " must be in (0, 10] s");
  if (o.seed < -1) throw std::runtime_error("--seed " + std::to_string(o.seed) + " must be >= 0");
  const std::string scenario = o.seed >= 0 ? "" : o.scenario.empty() ? data_dir() + "/scenarios/table1.yaml" : o.scenario;
  const TaskChoice task = o.q0.empty()
                              ? choose_task(model, scenario, static_cast<std::uint64_t>(std::max<std::int64_t>(o.seed, 0)), o.waypoints)
                              : TaskChoice{};
  p.q0_rad = o.q0.empty() ? task.waypoints.front() : parse_joint_vector(o.q0, "--q0");
  for (int i = 0; i < robot::kNumJoints; ++i)
    if (!(p.q0_rad[i] >= model.limits.q_min_rad[i] && p.q0_rad[i] <= model.limits.q_max_rad[i]))
      throw std::runtime_error("--q0[" + std::to_string(i + 1) + "] = " + num(p.q0_rad[i]) + " rad is outside joint " +
                               std::to_string(i + 1) + "'s range [" + num(model.limits.q_min_rad[i]) + ", " +
                               num(model.limits.q_max_rad[i]) + "]");
  const std::atomic<bool>& interrupt = catch_interrupts();
  const bridge::DriverSimStats st = bridge::run_driver_sim(model, p, interrupt, [&] {
    std::printf(
        "dynzone robot driver: simulated Panda on '%s': status on %s at %.0f Hz, commands on %s in %s mode, expire %.3f s, "
        "low-pass %.0f Hz; start %s; running, Ctrl-C ends\n",
        p.lcm_url.c_str(), p.status_channel.c_str(), 1.0 / p.tick_s, p.command_channel.c_str(), bridge::to_string(p.mode), p.expire_s,
        p.low_pass_hz, o.q0.empty() ? ("the first way point of " + task.describe()).c_str() : "--q0");
    std::fflush(stdout);
  });
  std::printf(
      "driver: %lld ticks (%lld skipped), %lld commands received (%lld did not decode), %lld ticks without a fresh command, "
      "joint travel %.4f rad\n",
      static_cast<long long>(st.ticks), static_cast<long long>(st.skipped_ticks), static_cast<long long>(st.commands),
      static_cast<long long>(st.undecodable), static_cast<long long>(st.expired_ticks), st.travel_rad);
  if (!st.error.empty()) throw std::runtime_error("the simulated robot went into its error state (robot_mode reflex): " + st.error);
}

}  // namespace

void add_robot_commands(CLI::App& app) {
  CLI::App* robot_cmd = app.add_subcommand("robot", "Inspect the robot model; run the simulated robot driver");
  robot_cmd->require_subcommand(1);

  auto info_files = std::make_shared<ModelOptions>();
  CLI::App* info = robot_cmd->add_subcommand("info", "Joints, limits, capsules and total mass of the model");
  info_files->add_to(*info);
  info->callback([info_files] { print_info(robot::load_model(info_files->urdf, info_files->params), *info_files); });

  struct TauOptions {
    ModelOptions files;
    std::string q, qd, qdd;
    bool json = false;
  };
  auto opt = std::make_shared<TauOptions>();
  CLI::App* tau = robot_cmd->add_subcommand("tau", "Joint torques by the paper's eq. (8), friction shown separately");
  opt->files.add_to(*tau);
  tau->add_option("--q", opt->q, "joint positions [rad], 7 numbers")->required();
  tau->add_option("--qd", opt->qd, "joint velocities [rad/s], 7 numbers")->required();
  tau->add_option("--qdd", opt->qdd, "joint accelerations [rad/s^2], 7 numbers")->required();
  tau->add_flag("--json", opt->json, "print JSON instead of a table");
  tau->callback([opt] {
    const Vector7d q = parse_joint_vector(opt->q, "--q");
    const Vector7d qd = parse_joint_vector(opt->qd, "--qd");
    const Vector7d qdd = parse_joint_vector(opt->qdd, "--qdd");
    const robot::Model m = robot::load_model(opt->files.urdf, opt->files.params);
    // The arm cannot be outside its joint range; speeds beyond the plausibility limits of any
    // robot file (docs/parameters.md) are typing errors, not states worth a torque.
    for (int i = 0; i < robot::kNumJoints; ++i) {
      const std::string j = "[" + std::to_string(i + 1) + "]";
      if (q[i] < m.limits.q_min_rad[i] || q[i] > m.limits.q_max_rad[i])
        throw std::runtime_error("--q" + j + " = " + num(q[i]) + " rad is outside joint " + std::to_string(i + 1) + "'s range [" +
                                 num(m.limits.q_min_rad[i]) + ", " + num(m.limits.q_max_rad[i]) + "]");
      if (std::abs(qd[i]) > robot::RobotFileLimits::kVelocityMax_radps)
        throw std::runtime_error("--qd" + j + " = " + num(qd[i]) + " rad/s exceeds the plausible " +
                                 num(robot::RobotFileLimits::kVelocityMax_radps) + " rad/s");
      if (std::abs(qdd[i]) > robot::RobotFileLimits::kAccelerationMax_radps2)
        throw std::runtime_error("--qdd" + j + " = " + num(qdd[i]) + " rad/s^2 exceeds the plausible " +
                                 num(robot::RobotFileLimits::kAccelerationMax_radps2) + " rad/s^2");
    }
    const Vector7d total = robot::inverse_dynamics<double>(m, q, qd, qdd);
    const Vector7d friction = robot::friction_torque<double>(m, qd);
    const Vector7d gravity = robot::gravity_torque(m, q);
    const Vector7d rigid = total - friction;
    if (opt->json) {
      nlohmann::json j;
      j["q_rad"] = to_list(q);
      j["qd_radps"] = to_list(qd);
      j["qdd_radps2"] = to_list(qdd);
      j["tau_Nm"] = to_list(total);
      j["tau_rigid_body_Nm"] = to_list(rigid);
      j["tau_gravity_Nm"] = to_list(gravity);
      j["tau_friction_Nm"] = to_list(friction);
      j["tau_max_Nm"] = to_list(m.limits.tau_max_Nm);
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%-6s %12s %12s %12s %12s %9s\n", "joint", "rigid [Nm]", "gravity", "friction", "total [Nm]", "limit");
    for (int i = 0; i < robot::kNumJoints; ++i)
      std::printf("%-6d %12.5f %12.5f %12.5f %12.5f %9.1f%s\n", i + 1, rigid[i], gravity[i], friction[i], total[i], m.limits.tau_max_Nm[i],
                  std::abs(total[i]) > m.limits.tau_max_Nm[i] ? "  over limit" : "");
    std::printf("rigid = M(q) qdd + C(q, qd) qd + g(q) (gravity shown on its own too); total = rigid + friction\n");
  });

  auto d = std::make_shared<DriverOptions>();
  CLI::App* driver =
      robot_cmd->add_subcommand("driver", "The robot behind drake-franka-driver's LCM protocol: --sim runs the Bullet Panda");
  d->files.add_to(*driver);
  driver->add_flag("--sim", d->sim, "simulate the Panda (Bullet) instead of driving one");
  driver->add_option("--lcm-url", d->params.lcm_url, "LCM bus (default: LCM's default, $LCM_DEFAULT_URL)");
  driver->add_option("--expire-sec", d->params.expire_s, "drop commands older than this [s]")->capture_default_str();
  driver->add_option("--control-mode", d->mode, "velocity or position (commands of another mode are an error)")->capture_default_str();
  driver->add_option("--status-channel", d->params.status_channel, "status channel")->capture_default_str();
  driver->add_option("--command-channel", d->params.command_channel, "command channel")->capture_default_str();
  CLI::Option* scenario =
      driver->add_option("--scenario", d->scenario, "start at this task's first way point (default: data/scenarios/table1.yaml)");
  CLI::Option* seed =
      driver->add_option("--seed", d->seed, "start at the first way point of the random task of this seed (as replay --seed)");
  driver->add_option("--waypoints", d->waypoints, "way points of that random task")->capture_default_str();
  driver->add_option("--q0", d->q0, "start here instead: 7 joint positions [rad]")->excludes(scenario)->excludes(seed);
  seed->excludes(scenario);
  driver->callback([d] { run_driver(*d); });
}

}  // namespace dynzone::app
