#include "robot/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dynzone::robot {

Quintic::Quintic(const JointState& start, const JointState& end, double duration_s) : start_(start), duration_s_(duration_s) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s))
    throw std::invalid_argument("quintic duration_s = " + std::to_string(duration_s) + " must be > 0 and finite");
  const bool finite = start.q_rad.allFinite() && start.qd_radps.allFinite() && start.qdd_radps2.allFinite() && end.q_rad.allFinite() &&
                      end.qd_radps.allFinite() && end.qdd_radps2.allFinite();
  if (!finite) throw std::invalid_argument("quintic boundary conditions must be finite");
  const double T = duration_s, T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const Vector7d h = end.q_rad - start.q_rad;
  const Vector7d& v0 = start.qd_radps;
  const Vector7d& v1 = end.qd_radps;
  const Vector7d& a0 = start.qdd_radps2;
  const Vector7d& a1 = end.qdd_radps2;
  c_[0] = start.q_rad;
  c_[1] = v0;
  c_[2] = 0.5 * a0;
  c_[3] = (20.0 * h - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T3);
  c_[4] = (-30.0 * h + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / (2.0 * T4);
  c_[5] = (12.0 * h - 6.0 * (v1 + v0) * T + (a1 - a0) * T2) / (2.0 * T5);
}

JointState Quintic::at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  JointState s;
  s.q_rad = c_[0] + t * (c_[1] + t * (c_[2] + t * (c_[3] + t * (c_[4] + t * c_[5]))));
  s.qd_radps = c_[1] + t * (2.0 * c_[2] + t * (3.0 * c_[3] + t * (4.0 * c_[4] + t * 5.0 * c_[5])));
  s.qdd_radps2 = 2.0 * c_[2] + t * (6.0 * c_[3] + t * (12.0 * c_[4] + t * 20.0 * c_[5]));
  return s;
}

Vector7d Quintic::jerk(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  return 6.0 * c_[3] + t * (24.0 * c_[4] + t * 60.0 * c_[5]);
}

WaypointTrajectory::WaypointTrajectory(std::vector<Vector7d> waypoints, double t_wp_s) : waypoints_(std::move(waypoints)), t_wp_s_(t_wp_s) {
  if (waypoints_.size() < 2)
    throw std::invalid_argument("a way-point task needs a start and at least one way point (has " + std::to_string(waypoints_.size()) +
                                ")");
  if (!(t_wp_s >= kMinSegmentTime_s && t_wp_s <= kMaxSegmentTime_s)) {
    std::ostringstream text;
    text << "t_wp_s = " << t_wp_s << " s must lie in [" << kMinSegmentTime_s << ", " << kMaxSegmentTime_s << "] s";
    throw std::invalid_argument(text.str());
  }
  if (waypoints_.size() > static_cast<size_t>(kMaxWaypoints) + 1)
    throw std::invalid_argument("a way-point task of " + std::to_string(waypoints_.size() - 1) + " way points has more than " +
                                std::to_string(kMaxWaypoints));
  for (size_t k = 0; k < waypoints_.size(); ++k)
    if (!waypoints_[k].allFinite()) throw std::invalid_argument("way point " + std::to_string(k) + " is not finite");
  for (size_t k = 0; k + 1 < waypoints_.size(); ++k) {
    JointState a, b;
    a.q_rad = waypoints_[k];
    b.q_rad = waypoints_[k + 1];
    segments_.emplace_back(a, b, t_wp_s_);
  }
}

int WaypointTrajectory::target_waypoint(double t_s) const {
  // Clamped as a double before the cast, which would be undefined for t / t_wp beyond int's range
  // (and for NaN, which fmax maps to 0).
  const double n = static_cast<double>(segments_.size());
  const double k = std::clamp(std::floor(std::fmax(t_s, 0.0) / t_wp_s_), 0.0, n - 1.0);
  return static_cast<int>(k) + 1;
}

JointState WaypointTrajectory::at(double t_s) const {
  const int k = target_waypoint(t_s) - 1;
  return segments_[k].at(t_s - t_wp_s_ * k);
}

Quintic restart_trajectory(const Model& model, const Vector7d& q_from_rad, const Vector7d& q_to_rad, double min_duration_s) {
  const Vector7d d = (q_to_rad - q_from_rad).cwiseAbs();
  const double t_velocity_s = kQuinticPeakVelocityFactor * (d.array() / model.limits.qd_max_radps.array()).maxCoeff();
  const double t_acceleration_s = std::sqrt(kQuinticPeakAccelerationFactor * (d.array() / model.limits.qdd_max_radps2.array()).maxCoeff());
  JointState from, to;
  from.q_rad = q_from_rad;
  to.q_rad = q_to_rad;
  return Quintic(from, to, std::max({t_velocity_s, t_acceleration_s, min_duration_s}));
}

const char* to_string(StopEnd rule) { return rule == StopEnd::kInitial ? "initial" : "free"; }

Vector7d stop_end_position(const JointState& start, double t_stop_s, StopEnd rule) {
  if (rule == StopEnd::kInitial) return start.q_rad;
  return start.q_rad + start.qd_radps * (t_stop_s / 2.0) + start.qdd_radps2 * (t_stop_s * t_stop_s / 12.0);
}

Quintic stop_trajectory(const JointState& start, double t_stop_s, StopEnd rule) {
  JointState end;
  end.q_rad = stop_end_position(start, t_stop_s, rule);
  return Quintic(start, end, t_stop_s);
}

}  // namespace dynzone::robot
