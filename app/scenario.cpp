#include "app/scenario.hpp"

#include "robot/dynamics.hpp"
#include "robot/kinematics.hpp"
#include "robot/trajectory.hpp"
#include "robot/yaml_unique_keys.hpp"
#include "core/capsule.hpp"
#include "safety/task_generator.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace dynzone::app {
namespace {

// A scenario is a few hundred bytes; a larger file is not one (and is not read into memory).
constexpr std::uintmax_t kScenarioMaxBytes = 4u << 20;

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw std::runtime_error("scenario '" + path + "': " + what); }

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::string SegmentCheck::violation() const {
  // The random task generator puts one joint exactly at its velocity limit: rounding must not fail it.
  constexpr double kRatioTolerance = 1e-9;
  char text[160];
  if (!(velocity_ratio <= 1.0 + kRatioTolerance))
    std::snprintf(text, sizeof text, "peak |qd|/limit = %.3f at joint %d exceeds 1", velocity_ratio, velocity_joint);
  else if (!(torque_ratio <= 1.0 + kRatioTolerance))
    std::snprintf(text, sizeof text, "peak |tau|/limit = %.3f at joint %d exceeds 1", torque_ratio, torque_joint);
  else if (!(self_gap_m >= 0.0))
    std::snprintf(text, sizeof text, "self gap = %.3f m is negative (the arm's capsules intersect)", self_gap_m);
  else if (!(floor_gap_m >= 0.0))
    std::snprintf(text, sizeof text, "floor gap = %.3f m is negative (the arm goes through the floor)", floor_gap_m);
  else
    return "";
  return text;
}

std::vector<SegmentCheck> check_task(const robot::Model& m, const std::vector<robot::Vector7d>& waypoints_rad, double t_wp_s,
                                     double floor_z_m) {
  const robot::WaypointTrajectory task(waypoints_rad, t_wp_s);
  constexpr int kSteps = 2000;
  std::vector<SegmentCheck> out;
  for (const robot::Quintic& seg : task.segments()) {
    SegmentCheck c;
    c.self_gap_m = c.floor_gap_m = INFINITY;
    for (int step = 0; step <= kSteps; ++step) {
      const robot::JointState s = seg.at(seg.duration_s() * step / kSteps);
      const robot::Vector7d vr = s.qd_radps.cwiseAbs().cwiseQuotient(m.limits.qd_max_radps);
      const robot::Vector7d tr =
          robot::inverse_dynamics<double>(m, s.q_rad, s.qd_radps, s.qdd_radps2).cwiseAbs().cwiseQuotient(m.limits.tau_max_Nm);
      int j = 0;
      if (vr.maxCoeff(&j) > c.velocity_ratio) c.velocity_ratio = vr[j], c.velocity_joint = j + 1;
      if (tr.maxCoeff(&j) > c.torque_ratio) c.torque_ratio = tr[j], c.torque_joint = j + 1;
      if (!vr.allFinite()) c.velocity_ratio = INFINITY;
      if (!tr.allFinite()) c.torque_ratio = INFINITY;
      const robot::RobotCapsules caps = robot::robot_capsules(m, robot::forward_kinematics(m, s.q_rad));
      for (const auto& pair : safety::kSelfCollisionPairs) {
        const Capsule& a = caps[pair[0]];
        const Capsule& b = caps[pair[1]];
        c.self_gap_m = std::min(c.self_gap_m, capsule_distance_m(a, b));
      }
      // The first capsule stands on the base; the floor concerns the moving ones.
      for (int k = 1; k < robot::kNumCapsules; ++k)
        c.floor_gap_m = std::min(c.floor_gap_m, std::min(caps[k].axis.a_m.z(), caps[k].axis.b_m.z()) - caps[k].radius_m - floor_z_m);
    }
    out.push_back(c);
  }
  return out;
}

Scenario read_scenario(const std::string& path, const robot::Model& model) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail(path, std::filesystem::exists(path, ec) ? "is not a regular file" : "file does not exist");
  if (const std::uintmax_t bytes = std::filesystem::file_size(path, ec); !ec && bytes > kScenarioMaxBytes)
    fail(path, "the file has " + std::to_string(bytes) + " bytes, more than " + std::to_string(kScenarioMaxBytes));
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) fail(path, "cannot be read");
  return parse_scenario(text.str(), path, model);
}

Scenario parse_scenario(const std::string& text, const std::string& path, const robot::Model& model) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(path, std::string("malformed YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(path, "the top level must be a mapping");
  robot::detail::reject_duplicate_keys(root, "scenario '" + path + "'");
  const std::set<std::string> known = {"name", "t_wp_s", "waypoints_rad", "floor_z_m"};
  for (const auto& kv : root)
    if (!known.count(kv.first.as<std::string>())) fail(path, "unknown key '" + kv.first.as<std::string>() + "'");
  for (const char* key : {"name", "t_wp_s", "waypoints_rad"})
    if (!root[key]) fail(path, std::string("missing key '") + key + "'");

  Scenario s;
  try {
    s.name = root["name"].as<std::string>();
    s.t_wp_s = root["t_wp_s"].as<double>();
  } catch (const YAML::Exception&) {
    fail(path, "'name' must be a string and 't_wp_s' a number");
  }
  if (root["floor_z_m"]) {
    try {
      s.floor_z_m = root["floor_z_m"].as<double>();
    } catch (const YAML::Exception&) {
      fail(path, "'floor_z_m' must be a number");
    }
    if (!(s.floor_z_m >= kMinFloorZ_m && s.floor_z_m <= 0.0))
      fail(path, "floor_z_m = " + num(s.floor_z_m) + " m must lie in [" + num(kMinFloorZ_m) + ", 0] m");
  }
  using Task = robot::WaypointTrajectory;
  if (!(s.t_wp_s >= Task::kMinSegmentTime_s && s.t_wp_s <= Task::kMaxSegmentTime_s))
    fail(path,
         "t_wp_s = " + num(s.t_wp_s) + " s must lie in [" + num(Task::kMinSegmentTime_s) + ", " + num(Task::kMaxSegmentTime_s) + "] s");
  const YAML::Node wps = root["waypoints_rad"];
  if (!wps.IsSequence() || wps.size() < 2) fail(path, "'waypoints_rad' must list the start and at least one way point");
  if (wps.size() > static_cast<std::size_t>(Task::kMaxWaypoints) + 1)
    fail(path, "'waypoints_rad' lists " + std::to_string(wps.size() - 1) + " way points, more than " + std::to_string(Task::kMaxWaypoints));
  for (size_t k = 0; k < wps.size(); ++k) {
    const std::string where = "waypoints_rad[" + std::to_string(k) + "]";
    if (!wps[k].IsSequence() || wps[k].size() != robot::kNumJoints)
      fail(path, where + " must have " + std::to_string(robot::kNumJoints) + " numbers");
    robot::Vector7d q;
    for (int i = 0; i < robot::kNumJoints; ++i) {
      try {
        q[i] = wps[k][i].as<double>();
      } catch (const YAML::Exception&) {
        fail(path, where + "[" + std::to_string(i) + "] is not a number");
      }
      if (!std::isfinite(q[i])) fail(path, where + "[" + std::to_string(i) + "] is not finite");
      if (q[i] < model.limits.q_min_rad[i] || q[i] > model.limits.q_max_rad[i])
        fail(path, where + " joint " + std::to_string(i + 1) + " = " + num(q[i]) + " rad is outside [" + num(model.limits.q_min_rad[i]) +
                       ", " + num(model.limits.q_max_rad[i]) + "]");
    }
    s.waypoints_rad.push_back(q);
  }
  return s;
}

Scenario load_scenario(const std::string& path, const robot::Model& model) {
  Scenario s = read_scenario(path, model);
  const std::vector<SegmentCheck> checks = check_task(model, s.waypoints_rad, s.t_wp_s, s.floor_z_m);
  for (size_t k = 0; k < checks.size(); ++k)
    if (const std::string why = checks[k].violation(); !why.empty())
      fail(path, "segment " + std::to_string(k) + " -> " + std::to_string(k + 1) + ": " + why + " with t_wp_s = " + num(s.t_wp_s) +
                     " s; the arm cannot follow this task (`dynzone task check --scenario " + path + "` shows every segment)");
  return s;
}

}  // namespace dynzone::app
