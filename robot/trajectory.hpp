#pragma once
// Joint-space trajectories of the paper (§3, §4.3): quintic segments, the nominal way-point task,
// the restart trajectory after a safety stop and the stop trajectory itself.
//
// All times in seconds from the start of the trajectory; evaluation clamps t to [0, duration]
// (before the start the initial state, after the end the final state with its end velocity and
// acceleration). Evaluation is allocation-free.

#include "robot/model.hpp"

#include <vector>

namespace dynzone::robot {

/// Joint positions, velocities and accelerations at one instant.
struct JointState {
  Vector7d q_rad = Vector7d::Zero();
  Vector7d qd_radps = Vector7d::Zero();
  Vector7d qdd_radps2 = Vector7d::Zero();
};

/// A quintic polynomial per joint, q(t) = sum_k c_k t^k on [0, duration], fixed by position,
/// velocity and acceleration at both ends.
class Quintic {
 public:
  Quintic() = default;
  /// Throws std::invalid_argument unless duration_s > 0 and every input is finite.
  Quintic(const JointState& start, const JointState& end, double duration_s);

  double duration_s() const { return duration_s_; }
  JointState at(double t_s) const;
  Vector7d jerk(double t_s) const;  ///< d^3 q / dt^3 [rad/s^3]
  const JointState& start() const { return start_; }

 private:
  JointState start_;
  std::array<Vector7d, 6> c_{};  // c_[k] multiplies t^k
  double duration_s_ = 0.0;
};

/// Peak |velocity| and |acceleration| of a rest-to-rest quintic over displacement d and time T:
/// 15/8 d/T and 10/sqrt(3) d/T^2 (at t = T/2 and t = T (1/2 -+ sqrt(3)/6)).
inline constexpr double kQuinticPeakVelocityFactor = 1.875;
inline constexpr double kQuinticPeakAccelerationFactor = 5.773502691896258;  // 10 / sqrt(3)
inline constexpr double kQuinticPeakJerkFactor = 60.0;

/// The nominal task (paper §4.3): way points joined by rest-to-rest quintics of t_wp each.
/// Whether the arm can follow it (velocity, torque, floor) is checked by the scenario reader
/// (app/scenario.hpp) and `dynzone task check`, which know the model.
class WaypointTrajectory {
 public:
  /// Shortest and longest segment time accepted [s]: below 1 ms no real joint moves any distance
  /// (and t / t_wp would overflow an index), above a day it is a typing error.
  static constexpr double kMinSegmentTime_s = 1e-3;
  static constexpr double kMaxSegmentTime_s = 86400.0;
  /// Most way points in one task (docs/parameters.md): 10,000 segments of 2 s are 5.5 h of motion.
  static constexpr int kMaxWaypoints = 10000;

  /// waypoints[0] is the start configuration. Throws std::invalid_argument for fewer than two
  /// way points or more than kMaxWaypoints, a segment time outside [kMinSegmentTime_s,
  /// kMaxSegmentTime_s] or a non-finite way point.
  WaypointTrajectory(std::vector<Vector7d> waypoints, double t_wp_s);

  JointState at(double t_s) const;
  double duration_s() const { return t_wp_s_ * static_cast<double>(segments_.size()); }
  double t_wp_s() const { return t_wp_s_; }
  const std::vector<Vector7d>& waypoints() const { return waypoints_; }
  const std::vector<Quintic>& segments() const { return segments_; }
  /// Index (1..n) of the way point the segment active at time t leads to.
  int target_waypoint(double t_s) const;

 private:
  std::vector<Vector7d> waypoints_;
  std::vector<Quintic> segments_;
  double t_wp_s_;
};

/// Restart after a stop (paper §4.3): a rest-to-rest quintic from q_from to q_to whose duration
/// is the larger of the time that brings one joint exactly to its velocity limit and the time
/// that brings one joint exactly to its acceleration limit; never shorter than min_duration_s.
Quintic restart_trajectory(const Model& model, const Vector7d& q_from_rad, const Vector7d& q_to_rad, double min_duration_s = 0.01);

/// Where the stop trajectory ends (design brief, "Open choices").
enum class StopEnd {
  kMinimumJerk,  ///< Free end q_f = q_i + qd_i t_s / 2 + qdd_i t_s^2 / 12: the quintic's t^5 term vanishes.
  kInitial,      ///< The paper's literal q_f = q_i (the arm turns back to where the stop began).
};
/// "free" (kMinimumJerk) or "initial": the command line's and the result files' names.
const char* to_string(StopEnd rule);

/// Final position of the stop trajectory from `start` in t_s under `rule`.
Vector7d stop_end_position(const JointState& start, double t_stop_s, StopEnd rule);

/// Stop trajectory (paper §3): from `start` to rest (zero velocity and acceleration) in t_stop_s.
Quintic stop_trajectory(const JointState& start, double t_stop_s, StopEnd rule = StopEnd::kMinimumJerk);

/// The stop trajectory's state at the fraction sigma in [0, 1] of its duration, as a function of
/// the duration: templated on its scalar so that automatic differentiation yields d/dt_s of the
/// state at a fixed fraction (what the Ipopt stop-time solver's Jacobian needs). Equals
/// stop_trajectory(start, t_stop_s, rule).at(sigma * t_stop_s) for T = double.
template <typename T>
void stop_state_at(const JointState& start, StopEnd rule, const T& t_stop_s, double sigma, Vector7<T>& q, Vector7<T>& qd, Vector7<T>& qdd) {
  const T& D = t_stop_s;
  const T t = sigma * D;
  for (int i = 0; i < kNumJoints; ++i) {
    const double q0 = start.q_rad[i], v0 = start.qd_radps[i], a0 = start.qdd_radps2[i];
    const T h = rule == StopEnd::kInitial ? T(0.0) : T(v0 * D / 2.0 + a0 * D * D / 12.0);
    const T D2 = D * D, D3 = D2 * D;
    const T c3 = (20.0 * h - 12.0 * v0 * D - 3.0 * a0 * D2) / (2.0 * D3);
    const T c4 = (-30.0 * h + 16.0 * v0 * D + 3.0 * a0 * D2) / (2.0 * D3 * D);
    const T c5 = (12.0 * h - 6.0 * v0 * D - a0 * D2) / (2.0 * D3 * D2);
    q[i] = q0 + t * (v0 + t * (0.5 * a0 + t * (c3 + t * (c4 + t * c5))));
    qd[i] = v0 + t * (a0 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5)));
    qdd[i] = a0 + t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5));
  }
}

}  // namespace dynzone::robot
