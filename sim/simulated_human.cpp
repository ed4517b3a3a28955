#include "sim/simulated_human.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dynzone::sim {
namespace {

constexpr double kPi = std::numbers::pi;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) throw std::invalid_argument(std::string(name) + " = " + num(value) + " must be > 0");
}

void require_finite(double value, const char* name) {
  if (!std::isfinite(value)) throw std::invalid_argument(std::string(name) + " = " + num(value) + " must be finite");
}

/// Quintic smoothstep 10x^3 - 15x^4 + 6x^5 on [0, 1], clamped outside.
double smoothstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

ArmAngles swing(const ArmMotion& m, double activity, double phase_rad, double sign) {
  const double k = sign * activity * std::sin(phase_rad);
  ArmAngles a = m.posture;
  a.flexion_rad += k * m.swing_amplitude.flexion_rad;
  a.abduction_rad += k * m.swing_amplitude.abduction_rad;
  a.rotation_rad += k * m.swing_amplitude.rotation_rad;
  a.elbow_rad += k * m.swing_amplitude.elbow_rad;
  return a;
}

void validate_angles(const ArmAngles& a, const char* what) {
  const std::string w(what);
  require_finite(a.flexion_rad, (w + ".flexion_rad").c_str());
  require_finite(a.abduction_rad, (w + ".abduction_rad").c_str());
  require_finite(a.rotation_rad, (w + ".rotation_rad").c_str());
  require_finite(a.elbow_rad, (w + ".elbow_rad").c_str());
}

}  // namespace

void HumanBody::validate() const {
  require_positive(stature_m, "stature_m");
  require_positive(shoulder_height_m, "shoulder_height_m");
  require_positive(chin_height_m, "chin_height_m");
  require_positive(shoulder_spacing_m, "shoulder_spacing_m");
  require_positive(chest_radius_m, "chest_radius_m");
  require_positive(head_radius_m, "head_radius_m");
  require_positive(upper_arm_length_m, "upper_arm_length_m");
  require_positive(upper_arm_radius_m, "upper_arm_radius_m");
  require_positive(forearm_length_m, "forearm_length_m");
  require_positive(forearm_radius_m, "forearm_radius_m");
  if (!(chest_radius_m < shoulder_height_m))
    throw std::invalid_argument("chest_radius_m = " + num(chest_radius_m) + " must be below shoulder_height_m = " + num(shoulder_height_m));
  if (!(chin_height_m < stature_m - head_radius_m))
    throw std::invalid_argument("chin_height_m = " + num(chin_height_m) +
                                " must be below stature_m - head_radius_m = " + num(stature_m - head_radius_m));
}

void ArmMotion::validate() const {
  validate_angles(posture, "arms.posture");
  validate_angles(swing_amplitude, "arms.swing_amplitude");
  require_positive(swing_period_s, "arms.swing_period_s");
}

void HumanPath::validate() const {
  require_positive(length_m, "path.length_m");
  require_positive(width_m, "path.width_m");
  require_positive(lap_time_s, "path.lap_time_s");
  require_positive(v_peak_mps, "path.v_peak_mps");
  if (!centre_Base_m.allFinite()) throw std::invalid_argument("path.centre_Base_m must be finite");
  require_finite(yaw_rad, "path.yaw_rad");
  require_finite(start_time_s, "path.start_time_s");
  const double perimeter = 2.0 * (length_m + width_m);
  const double t_accel = (lap_time_s - perimeter / v_peak_mps) / 4.0;
  if (!(t_accel > 0.0))
    throw std::invalid_argument("path.lap_time_s = " + num(lap_time_s) + " is too short: the perimeter " + num(perimeter) +
                                " m at path.v_peak_mps = " + num(v_peak_mps) + " takes " + num(perimeter / v_peak_mps) + " s");
  if (v_peak_mps * t_accel > std::min(length_m, width_m))
    throw std::invalid_argument("path.width_m = " + num(std::min(length_m, width_m)) +
                                " is too short for a trapezoid reaching path.v_peak_mps (needs " + num(v_peak_mps * t_accel) + " m)");
}

void HumanParams::validate() const {
  body.validate();
  arms.validate();
  path.validate();
}

const char* human_capsule_name(int index) {
  switch (index) {
    case kChest:
      return "chest";
    case kHead:
      return "head";
    case kLeftUpperArm:
      return "left_upper_arm";
    case kLeftForearm:
      return "left_forearm";
    case kRightUpperArm:
      return "right_upper_arm";
    case kRightForearm:
      return "right_forearm";
    default:
      return "unknown";
  }
}

SimulatedHuman::SimulatedHuman(const HumanParams& params) : params_(params) {
  params_.validate();
  const HumanPath& p = params_.path;
  const double v = p.v_peak_mps;
  t_accel_s_ = (p.lap_time_s - 2.0 * (p.length_m + p.width_m) / v) / 4.0;
  side_length_m_ = {p.width_m, p.length_m, p.width_m, p.length_m};
  double t = 0.0;
  for (int i = 0; i < 4; ++i) {
    corner_time_s_[i] = t;
    side_time_s_[i] = side_length_m_[i] / v + t_accel_s_;
    t += side_time_s_[i];
  }

  // The fastest capsule end point over one lap, by central differences on a 1 ms grid.
  constexpr double kStep = 1e-3, kH = 1e-5;
  for (double t_s = 0.0; t_s < p.lap_time_s; t_s += kStep) {
    const HumanCapsules before = capsules(t_s - kH), after = capsules(t_s + kH);
    for (int c = 0; c < kNumHumanCapsules; ++c) {
      const Segment& a = before.capsules[c].axis;
      const Segment& b = after.capsules[c].axis;
      const double speed = std::max((b.a_m - a.a_m).norm(), (b.b_m - a.b_m).norm()) / (2.0 * kH);
      if (speed > max_speed_mps_) {
        max_speed_mps_ = speed;
        max_speed_capsule_ = c;
        max_speed_time_s_ = t_s;
      }
    }
  }
}

HumanPose SimulatedHuman::pose(double t_s) const {
  const HumanPath& p = params_.path;
  const double x = t_s + p.start_time_s;
  const double laps = std::floor(x / p.lap_time_s);
  const double tau = x - laps * p.lap_time_s;
  int side = 3;
  while (side > 0 && tau < corner_time_s_[side]) --side;
  const double local = tau - corner_time_s_[side];
  const double T = side_time_s_[side], L = side_length_m_[side], ta = t_accel_s_, v = p.v_peak_mps, acc = v / ta;

  double s, speed;
  if (local < ta) {
    s = 0.5 * acc * local * local;
    speed = acc * local;
  } else if (local < T - ta) {
    s = 0.5 * v * ta + v * (local - ta);
    speed = v;
  } else {
    const double rest = std::max(T - local, 0.0);
    s = L - 0.5 * acc * rest * rest;
    speed = acc * rest;
  }

  // Corners counter-clockwise from (+L/2, -W/2) in the rectangle's frame; side i heads at pi/2 (i + 1).
  const Eigen::Vector2d corners[4] = {{0.5 * p.length_m, -0.5 * p.width_m},
                                      {0.5 * p.length_m, 0.5 * p.width_m},
                                      {-0.5 * p.length_m, 0.5 * p.width_m},
                                      {-0.5 * p.length_m, -0.5 * p.width_m}};
  const Eigen::Vector2d dir = (corners[(side + 1) & 3] - corners[side]) / L;
  const Eigen::Rotation2Dd R_BaseRect(p.yaw_rad);

  HumanPose out;
  out.p_Base_m = p.centre_Base_m + R_BaseRect * (corners[side] + s * dir);
  out.speed_mps = speed;
  // Heading: pi/2 per corner, blended over [t_corner - t_a, t_corner + t_a]; corner 4 is the next lap's 0.
  double heading = p.yaw_rad + laps * 2.0 * kPi;
  for (int k = 0; k <= 4; ++k) {
    const double t_corner = k < 4 ? corner_time_s_[k] : p.lap_time_s;
    heading += 0.5 * kPi * smoothstep((tau - t_corner + ta) / (2.0 * ta));
  }
  out.heading_rad = heading;
  const double slack = 1.0 - speed / v;
  const double phase = 2.0 * kPi * x / params_.arms.swing_period_s;
  out.left = swing(params_.arms, slack * slack, phase, 1.0);
  out.right = swing(params_.arms, slack * slack, phase, -1.0);
  return out;
}

HumanCapsules SimulatedHuman::capsules(double t_s) const { return capsules(params_.body, pose(t_s)); }

HumanCapsules SimulatedHuman::capsules(const HumanBody& body, const HumanPose& pose) {
  const Eigen::Vector3d p_BaseH(pose.p_Base_m.x(), pose.p_Base_m.y(), 0.0);
  const Eigen::Matrix3d R_BaseH = Eigen::AngleAxisd(pose.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto to_base = [&](const Eigen::Vector3d& p_H) -> Eigen::Vector3d { return p_BaseH + R_BaseH * p_H; };
  const Eigen::Vector3d down(0.0, 0.0, -1.0);

  HumanCapsules out;
  out.count = kNumHumanCapsules;
  out.capsules[kChest] = {{to_base({0.0, 0.0, body.chest_radius_m}), to_base({0.0, 0.0, body.shoulder_height_m})}, body.chest_radius_m};
  out.capsules[kHead] = {{to_base({0.0, 0.0, body.chin_height_m}), to_base({0.0, 0.0, body.stature_m - body.head_radius_m})},
                         body.head_radius_m};
  // side = +1: left arm (+y), -1: right arm. Abduction turns the arm away from the body, humeral
  // rotation (positive) turns the flexed forearm toward the body's midline.
  auto arm = [&](const ArmAngles& q, double side, int upper, int fore) {
    const Eigen::Vector3d shoulder_H(0.0, side * 0.5 * body.shoulder_spacing_m, body.shoulder_height_m);
    const Eigen::Matrix3d R_HUpper =
        (Eigen::AngleAxisd(-q.flexion_rad, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(side * q.abduction_rad, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(-side * q.rotation_rad, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const Eigen::Vector3d elbow_H = shoulder_H + body.upper_arm_length_m * (R_HUpper * down);
    const Eigen::Vector3d tip_H =
        elbow_H + body.forearm_length_m * (R_HUpper * (Eigen::AngleAxisd(-q.elbow_rad, Eigen::Vector3d::UnitY()) * down));
    out.capsules[upper] = {{to_base(shoulder_H), to_base(elbow_H)}, body.upper_arm_radius_m};
    out.capsules[fore] = {{to_base(elbow_H), to_base(tip_H)}, body.forearm_radius_m};
  };
  arm(pose.left, 1.0, kLeftUpperArm, kLeftForearm);
  arm(pose.right, -1.0, kRightUpperArm, kRightForearm);
  return out;
}

void SimulatedHumanSource::observe(double t_s, perception::HumanObservation& out) {
  const HumanPose pose = human_.pose(t_s);
  out.input.capsules = SimulatedHuman::capsules(human_.params().body, pose);
  out.input.age_s = out.input.gap_s = 0.0;
  out.input.known = true;
  out.input.fault = HumanFault::kNone;
  out.sighted = out.input.capsules;
  out.has_floor_pose = true;
  out.p_Base_m = pose.p_Base_m;
  out.heading_rad = pose.heading_rad;
}

}  // namespace dynzone::sim
