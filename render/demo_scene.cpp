#include "render/demo_scene.hpp"

#include "robot/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dynzone::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

std::vector<Capsule> demo_human_capsules(double time_s) {
  const double heading_rad = -35.0 * kPi / 180.0;
  const double distance_m = 1.325 + 0.575 * std::cos(2 * kPi * time_s / 8.0);
  const double closeness = (1.9 - distance_m) / 1.15;  // 0 far, 1 nearest
  // Person frame P: origin at the feet, x toward the robot base, z up.
  const Eigen::Vector3d p_BaseP = distance_m * Eigen::Vector3d(std::cos(heading_rad), std::sin(heading_rad), 0);
  const Eigen::Matrix3d R_BaseP = Eigen::AngleAxisd(heading_rad + kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto to_base = [&](const Eigen::Vector3d& p_P) -> Eigen::Vector3d { return p_BaseP + R_BaseP * p_P; };

  std::vector<Capsule> capsules;
  capsules.push_back({{to_base({0, 0, 1.00}), to_base({0, 0, 1.36})}, 0.17});  // chest
  capsules.push_back({{to_base({0, 0, 1.58}), to_base({0, 0, 1.66})}, 0.11});  // head
  for (const double side : {1.0, -1.0}) {
    const double swing_rad = 0.25 * std::sin(2 * kPi * time_s / 1.2 + (side > 0 ? 0 : kPi));
    const double upper_rad = 0.15 + 1.1 * closeness + swing_rad;  // forward pitch from hanging down
    const double fore_rad = upper_rad + 0.3 + 0.5 * closeness;
    const Eigen::Vector3d shoulder(0, 0.21 * side, 1.40);
    const Eigen::Vector3d elbow = shoulder + 0.30 * Eigen::Vector3d(std::sin(upper_rad), 0, -std::cos(upper_rad));
    const Eigen::Vector3d hand = elbow + 0.30 * Eigen::Vector3d(std::sin(fore_rad), 0, -std::cos(fore_rad));
    capsules.push_back({{to_base(shoulder), to_base(elbow)}, 0.055});  // upper arm
    capsules.push_back({{to_base(elbow), to_base(hand)}, 0.05});       // forearm and hand
  }
  return capsules;
}

CameraModel demo_camera(int width_px, int height_px) {
  CameraModel camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.fx_px = camera.fy_px = 0.75 * width_px;
  camera.cx_px = (width_px - 1) / 2.0;
  camera.cy_px = (height_px - 1) / 2.0;
  camera.X_BaseCamera = X_BaseCamera_looking_at({2.6, 2.0, 1.8}, {0.75, -0.55, 0.8});
  return camera;
}

RenderStyle demo_style() {
  RenderStyle style;
  style.floor_half_extent_m = 2.5;
  return style;
}

DemoScene::DemoScene(const robot::Model& model, std::vector<robot::Vector7d> waypoints_rad, double t_wp_s)
    : model_(model), task_(std::move(waypoints_rad), t_wp_s) {
  scene_.approach = "demo: r_v + 0.3 m";
  scene_.t_stop_s = std::numeric_limits<double>::quiet_NaN();  // no stop is planned in the demo
  update();
}

const RenderScene& DemoScene::advance(double dt_s) {
  if (!(dt_s >= 0)) throw std::invalid_argument("DemoScene::advance: dt_s must be >= 0");
  scene_.time_s += dt_s;
  const double rate_target = scene_.state == SafetyState::kClear ? 1.0 : 0.0;
  const double max_change = dt_s / kStopRamp_s;
  task_rate_ += std::clamp(rate_target - task_rate_, -max_change, max_change);
  task_time_s_ = std::fmod(task_time_s_ + task_rate_ * dt_s, task_.duration_s());
  update();
  return scene_;
}

void DemoScene::update() {
  const robot::Vector7d q_rad = task_.at(task_time_s_).q_rad;
  scene_.robot_capsules = robot::robot_capsules(model_, robot::forward_kinematics(model_, q_rad));
  scene_.zone_capsules = scene_.robot_capsules;
  for (auto& zone : scene_.zone_capsules) zone.radius_m += kZoneMargin_m;
  scene_.human_capsules = demo_human_capsules(scene_.time_s);

  bool contact = false;
  double min_distance_m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < robot::kNumCapsules; ++i) {
    const auto& r = scene_.robot_capsules[i];
    const auto& z = scene_.zone_capsules[i];
    for (const Capsule& h : scene_.human_capsules) {
      min_distance_m = std::min(min_distance_m, capsule_distance_m(r, h));
      contact = contact || capsules_intersect(z, h);
    }
  }
  scene_.min_distance_m = min_distance_m;
  scene_.state = !contact ? SafetyState::kClear : task_rate_ > 0 ? SafetyState::kStopping : SafetyState::kStopped;
}

}  // namespace dynzone::render
