#pragma once
// A pretend session to look at the renderer before the session runner exists: the Panda follows
// a way-point task (the `render demo` command uses the paper's Table 1), a fake human of 6
// capsules walks toward the robot and back, and the zones are the robot capsules grown by a
// fixed 0.3 m (not the paper's r_SZ). The state mimics a supervisor only in appearance: a zone
// touching the human makes the task time slow to a halt over 0.3 s (STOPPING, then STOPPED); when
// nothing touches, the task resumes (CLEAR). Used by `dynzone render demo` and the rendering
// benchmark. Not real-time; allocates.

#include "render/camera_model.hpp"
#include "render/osmesa_renderer.hpp"
#include "render/render_scene.hpp"
#include "robot/model.hpp"
#include "robot/trajectory.hpp"

#include <vector>

namespace dynzone::render {

/// The fake human at session time time_s [s]: chest, head, two upper arms and two forearms
/// (the paper §4.3's six capsules, sized roughly for a tall adult), in the base frame. The person
/// faces the robot base and walks between 1.9 m and 0.75 m from it along a line at -35° from
/// the base's x axis, period 8 s, raising the arms as they come closer.
std::vector<Capsule> demo_human_capsules(double time_s);

/// A virtual camera of the given size looking at the robot and the human's path from the front
/// left, 1.6 m up; no distortion, horizontal field of view about 67°.
CameraModel demo_camera(int width_px, int height_px);

/// The demo's style: the default with a floor grid of 5 m x 5 m, so the walking human stays over it.
RenderStyle demo_style();

class DemoScene {
 public:
  static constexpr double kZoneMargin_m = 0.3;  ///< Pretend zone radius r_v + 0.3 m.
  static constexpr double kStopRamp_s = 0.3;    ///< Time the task rate takes to go 1 -> 0 or back.

  /// The model must outlive the scene. Throws std::invalid_argument for a bad task (see
  /// robot::WaypointTrajectory).
  DemoScene(const robot::Model& model, std::vector<robot::Vector7d> waypoints_rad, double t_wp_s);

  /// Advances session time by dt_s (>= 0; throws std::invalid_argument otherwise) and returns
  /// the new snapshot. The scene starts at time 0 with the task's start configuration.
  const RenderScene& advance(double dt_s);
  [[nodiscard]] const RenderScene& scene() const { return scene_; }

 private:
  void update();

  const robot::Model& model_;
  robot::WaypointTrajectory task_;
  double task_time_s_ = 0.0;
  double task_rate_ = 1.0;  // d(task time)/d(session time), in [0, 1]
  RenderScene scene_;
};

}  // namespace dynzone::render
