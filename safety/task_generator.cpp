#include "safety/task_generator.hpp"

#include "robot/dynamics.hpp"
#include "robot/kinematics.hpp"
#include "robot/trajectory.hpp"
#include "core/capsule.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace dynzone::safety {
namespace {

using robot::kNumJoints;
using robot::Vector7d;

enum class Verdict { kOk, kPosition, kAcceleration, kJerk, kTorque, kSelfCollision, kFloor };

void count(TaskRejections& r, Verdict v) {
  switch (v) {
    case Verdict::kPosition:
      ++r.position;
      break;
    case Verdict::kAcceleration:
      ++r.acceleration;
      break;
    case Verdict::kJerk:
      ++r.jerk;
      break;
    case Verdict::kTorque:
      ++r.torque;
      break;
    case Verdict::kSelfCollision:
      ++r.self_collision;
      break;
    case Verdict::kFloor:
      ++r.floor;
      break;
    case Verdict::kOk:
      break;
  }
}

bool pairs_apart(const robot::RobotCapsules& caps, double min_gap_m) {
  for (const auto& pair : kSelfCollisionPairs) {
    const Capsule& a = caps[pair[0]];
    const Capsule& b = caps[pair[1]];
    if (!(capsule_distance_m(a, b) >= min_gap_m)) return false;
  }
  return true;
}

Verdict collision_verdict(const robot::Model& model, const Vector7d& q, const TaskGeneratorParams& p) {
  const robot::RobotCapsules caps = robot::robot_capsules(model, robot::forward_kinematics(model, q));
  if (!pairs_apart(caps, p.min_capsule_gap_m)) return Verdict::kSelfCollision;
  // The base capsule stands on the floor by construction; every other capsule stays above it.
  for (int k = 1; k < robot::kNumCapsules; ++k) {
    const double lowest = std::min(caps[k].axis.a_m.z(), caps[k].axis.b_m.z()) - caps[k].radius_m;
    if (lowest < p.floor_z_m + p.min_capsule_gap_m) return Verdict::kFloor;
  }
  return Verdict::kOk;
}

Verdict check_static(const robot::Model& model, const Vector7d& q, const TaskGeneratorParams& p) {
  if (!model.within_position_limits(q)) return Verdict::kPosition;
  const Vector7d g = robot::gravity_torque(model, q);
  if ((g.cwiseAbs().array() > model.limits.tau_max_Nm.array()).any()) return Verdict::kTorque;
  return collision_verdict(model, q, p);
}

Verdict check_segment(const robot::Model& model, const Vector7d& from, const Vector7d& to, const TaskGeneratorParams& p) {
  if (!model.within_position_limits(to)) return Verdict::kPosition;  // quintic rest-to-rest: monotone between ends
  const double T = p.t_wp_s;
  const Vector7d d = (to - from).cwiseAbs();
  if (((robot::kQuinticPeakAccelerationFactor / (T * T)) * d.array() > model.limits.qdd_max_radps2.array()).any())
    return Verdict::kAcceleration;
  if (((robot::kQuinticPeakJerkFactor / (T * T * T)) * d.array() > model.limits.qddd_max_radps3.array()).any()) return Verdict::kJerk;
  robot::JointState a, b;
  a.q_rad = from;
  b.q_rad = to;
  const robot::Quintic segment(a, b, T);
  const int steps = static_cast<int>(std::ceil(T / p.grid_dt_s));
  for (int k = 0; k <= steps; ++k) {
    const robot::JointState s = segment.at(T * k / steps);
    const Vector7d tau = robot::inverse_dynamics<double>(model, s.q_rad, s.qd_radps, s.qdd_radps2);
    if ((tau.cwiseAbs().array() > model.limits.tau_max_Nm.array()).any()) return Verdict::kTorque;
    const Verdict c = collision_verdict(model, s.q_rad, p);
    if (c != Verdict::kOk) return c;
  }
  return Verdict::kOk;
}

}  // namespace

void TaskGeneratorParams::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (num_waypoints < 1) fail("num_waypoints = " + std::to_string(num_waypoints) + " must be >= 1");
  if (!(t_wp_s > 0.0)) fail("t_wp_s = " + std::to_string(t_wp_s) + " must be > 0");
  if (!(grid_dt_s > 0.0) || grid_dt_s > t_wp_s) fail("grid_dt_s = " + std::to_string(grid_dt_s) + " must be in (0, t_wp_s]");
  if (!(velocity_reach > 0.0 && velocity_reach <= 1.0)) fail("velocity_reach = " + std::to_string(velocity_reach) + " must be in (0, 1]");
  if (!std::isfinite(floor_z_m)) fail("floor_z_m must be finite");
  if (!(min_capsule_gap_m >= 0.0)) fail("min_capsule_gap_m = " + std::to_string(min_capsule_gap_m) + " must be >= 0");
  if (max_draws < 1) fail("max_draws = " + std::to_string(max_draws) + " must be >= 1");
}

std::string TaskRejections::summary() const {
  return std::to_string(total()) + " rejected (position " + std::to_string(position) + ", acceleration " + std::to_string(acceleration) +
         ", jerk " + std::to_string(jerk) + ", torque " + std::to_string(torque) + ", self-collision " + std::to_string(self_collision) +
         ", floor " + std::to_string(floor) + ")";
}

bool self_collision_free(const robot::Model& model, const robot::Vector7d& q_rad, double min_gap_m) {
  return pairs_apart(robot::robot_capsules(model, robot::forward_kinematics(model, q_rad)), min_gap_m);
}

std::string collision_reason(const robot::Model& model, const Vector7d& q_rad, const TaskGeneratorParams& params) {
  switch (collision_verdict(model, q_rad, params)) {
    case Verdict::kSelfCollision:
      return "self_collision";
    case Verdict::kFloor:
      return "floor";
    default:
      return "";
  }
}

GeneratedTask generate_random_task(const robot::Model& model, std::uint64_t seed, const TaskGeneratorParams& params) {
  params.validate();
  std::mt19937_64 rng(seed);
  const robot::JointLimits& L = model.limits;
  auto draw_q = [&] {
    Vector7d q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = std::uniform_real_distribution<double>(L.q_min_rad[i], L.q_max_rad[i])(rng);
    return q;
  };
  GeneratedTask task;
  task.t_wp_s = params.t_wp_s;
  auto exhausted = [&] {
    if (task.draws < params.max_draws) return false;
    throw std::runtime_error("random task generator: no valid task after " + std::to_string(task.draws) + " draws (seed " +
                             std::to_string(seed) + "): " + task.rejected.summary());
  };

  Vector7d start;
  for (;;) {
    exhausted();
    ++task.draws;
    start = draw_q();
    const Verdict v = check_static(model, start, params);
    if (v == Verdict::kOk) break;
    count(task.rejected, v);
  }
  task.waypoints.push_back(start);

  // Displacement that brings the fastest joint exactly to velocity_reach of its limit.
  const Vector7d d_max = L.qd_max_radps * (params.velocity_reach * params.t_wp_s / robot::kQuinticPeakVelocityFactor);
  while (static_cast<int>(task.waypoints.size()) <= params.num_waypoints) {
    exhausted();
    ++task.draws;
    const Vector7d& from = task.waypoints.back();
    const Vector7d direction = draw_q() - from;
    const double scale = 1.0 / (direction.cwiseAbs().array() / d_max.array()).maxCoeff();
    const Vector7d to = from + scale * direction;
    const Verdict v = check_segment(model, from, to, params);
    if (v == Verdict::kOk)
      task.waypoints.push_back(to);
    else
      count(task.rejected, v);
  }
  return task;
}

}  // namespace dynzone::safety
