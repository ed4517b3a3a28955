#pragma once
// SimulatedHuman — the deterministic human of the paper's §4.3: a kinematic tree (chest, head, two
// 4-DOF arms) enclosed in six capsules, walking a rectangle around the robot with trapezoidal
// speed profiles and cyclically entering the robot's workspace. Every approach of a campaign sees
// exactly the same human motion.
//
// Path. A rectangle of length_m x width_m (4.00 m x 2 r_ws) walked counter-clockwise (seen from
// above) in lap_time_s (10 s): one trapezoidal speed profile per side, from rest at a corner to
// rest at the next, with the same acceleration time t_a on every side and cruise speed v_peak
// (v_h = 1.6 m/s). The lap time fixes t_a = (lap_time - perimeter / v_peak) / 4 (0.716 s for the
// defaults). The path point is the chest's vertical axis on the floor.
//
// Heading. The human faces along the side it walks. At each corner it turns by pi/2, blended over
// the corner's braking and acceleration phases [t_corner - t_a, t_corner + t_a] by a quintic
// smoothstep, so the turn rate peaks (2.06 rad/s for the defaults) where the walk is at rest.
//
// Placement (default). The rectangle's width is the reach diameter 2 r_ws, so the robot's
// horizontal reach circle fits it exactly; we push that circle against one short side: the robot
// base is r_ws from both long sides and from the near short side, and 4.00 - r_ws = 3.145 m from the
// far short side. The human thus walks tangent to the reach circle on three sides (its capsules
// enter the workspace partially) and far from the robot on the fourth. The lap starts at the
// far-side corner with negative y (the robot begins its task with the human far away).
//
// Arms. Each arm has four joints: shoulder flexion (forward), shoulder abduction (sideways, away
// from the body), humeral rotation (about the upper arm) and elbow flexion; all zero is an arm
// hanging straight down. By default the arms hold a working posture (forearms forward, as if
// carrying a part) and move only with the chest, walking and turning. The reason is the
// supervisor's assumption S_h = v_h (t_r + t_s): no point of the human moves faster than v_h. At
// cruise the chest already moves at v_h, so any arm motion relative to it would break the
// assumption, and at the corners the turn alone takes the hands to about 1.1 m/s: a swing of
// +-0.1 rad (shoulder and elbow) at a 1.2 s period brings a hand to 1.69 m/s there. A swing can
// be configured (flexion, abduction, rotation and elbow, left and right in antiphase), for a larger v_h
// (e.g. ISO 13855's 2.0 m/s hand approach speed): its amplitude is scaled by (1 - v / v_peak)^2, so
// the arms are still at cruise and the swing fades in and out smoothly where the trapezoid's
// acceleration jumps. SimulatedHuman measures the fastest capsule end point over a lap
// (max_point_speed_mps); the session runner refuses a human faster than the supervisor's v_h.
//
// Frames: the robot base frame (z up, floor at z = 0); H is the human's frame on the floor under
// the chest, x forward, y to the left, z up.
//
// Thread contract: immutable after construction; pose() and capsules() are pure and
// allocation-free.

#include "safety/separation.hpp"
#include "perception/human_source.hpp"

#include <Eigen/Core>

#include <array>

namespace dynzone::sim {

/// Body dimensions [m]: the 95th percentile of British men aged 19–65 (Pheasant, Bodyspace, as
/// [pheasant] in docs/references.md; "#n" is the dimension's number there) unless noted.
struct HumanBody {
  double stature_m = 1.855;           ///< #1 stature.
  double shoulder_height_m = 1.517;   ///< 0.818 x stature (Drillis–Contini segment proportions, Winter 2009 Fig. 4.1).
  double chin_height_m = 1.614;       ///< 0.870 x stature (same source).
  double shoulder_spacing_m = 0.430;  ///< #18 biacromial breadth: distance between the shoulder joints.
  double chest_radius_m = 0.255;      ///< #17 bideltoid breadth / 2; covers #20 chest depth / 2 and #19 hip breadth / 2.
  double head_radius_m = 0.100;       ///< (#27 head breadth 165 mm + 35 mm across the ears) / 2.
  double upper_arm_length_m = 0.395;  ///< #22 shoulder–elbow length.
  double upper_arm_radius_m = 0.060;  ///< >= (#17 - #18) / 2 = 0.040 (deltoid beyond the joint), + 20 mm girth and clothing.
  double forearm_length_m = 0.510;    ///< #23 elbow–fingertip length (forearm and hand in one capsule).
  double forearm_radius_m = 0.0475;   ///< #29 hand breadth / 2.

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// The four joint angles of one arm [rad]; all zero: hanging straight down.
struct ArmAngles {
  double flexion_rad = 0.0;    ///< Shoulder flexion: > 0 raises the arm forward.
  double abduction_rad = 0.0;  ///< Shoulder abduction: > 0 raises the arm sideways, away from the body.
  double rotation_rad = 0.0;   ///< Humeral rotation about the upper arm's axis: > 0 turns the forearm inward.
  double elbow_rad = 0.0;      ///< Elbow flexion: > 0 bends the forearm forward and up.
};

struct ArmMotion {
  ArmAngles posture{0.20, 0.15, 0.0, 0.50};  ///< Forearms forward, arms slightly out from the body.
  ArmAngles swing_amplitude{};               ///< Peak deviation from the posture while at rest (default none).
  double swing_period_s = 1.2;               ///< Period of the swing; > 0.

  void validate() const;
};

struct HumanPath {
  double length_m = 4.00;                                  ///< Paper §4.3.
  double width_m = 2.0 * 0.855;                            ///< 2 r_ws, r_ws = 0.855 m the arm's horizontal reach (paper §4.3).
  double lap_time_s = 10.0;                                ///< Paper §4.3.
  double v_peak_mps = 1.6;                                 ///< Cruise speed of every trapezoid: v_h (paper §4.3).
  Eigen::Vector2d centre_Base_m{4.00 / 2.0 - 0.855, 0.0};  ///< Rectangle centre in the base frame (see the top).
  double yaw_rad = 0.0;                                    ///< Rotation of the rectangle's length axis from the base x axis.
  double start_time_s = 0.0;                               ///< Time into the lap at t = 0 (0: at the first corner).

  /// Throws std::invalid_argument naming the first field out of range, including a lap too short
  /// for the perimeter at v_peak or a side too short for its trapezoid.
  void validate() const;
};

struct HumanParams {
  HumanBody body;
  ArmMotion arms;
  HumanPath path;
  void validate() const;
};

/// Where the human is at one instant.
struct HumanPose {
  Eigen::Vector2d p_Base_m = Eigen::Vector2d::Zero();  ///< Chest axis on the floor, base frame.
  double heading_rad = 0.0;                            ///< Direction of the H frame's x axis from the base x axis (unwrapped).
  double speed_mps = 0.0;                              ///< Walking speed of the chest axis.
  ArmAngles left, right;
};

/// Capsule indices in the human's HumanCapsules.
enum HumanCapsule { kChest = 0, kHead, kLeftUpperArm, kLeftForearm, kRightUpperArm, kRightForearm, kNumHumanCapsules };
const char* human_capsule_name(int index);

class SimulatedHuman {
 public:
  /// Validates params (throws std::invalid_argument) and measures max_point_speed_mps over a lap.
  explicit SimulatedHuman(const HumanParams& params);

  HumanPose pose(double t_s) const;
  HumanCapsules capsules(double t_s) const;
  /// The six capsules of `body` in `pose`, base frame.
  static HumanCapsules capsules(const HumanBody& body, const HumanPose& pose);

  double accel_time_s() const { return t_accel_s_; }  ///< t_a of every trapezoid.
  /// Fastest capsule axis end point over a lap [m/s] (central differences on a 1 ms grid), and
  /// where: the capsule and end (0 = a, 1 = b) and the time. Axis end points bound every axis
  /// point's speed (a rigid segment's velocity is affine along it).
  double max_point_speed_mps() const { return max_speed_mps_; }
  int max_speed_capsule() const { return max_speed_capsule_; }
  double max_speed_time_s() const { return max_speed_time_s_; }
  const HumanParams& params() const { return params_; }

 private:
  HumanParams params_;
  double t_accel_s_ = 0.0;
  std::array<double, 4> side_length_m_{};
  std::array<double, 4> side_time_s_{};
  std::array<double, 4> corner_time_s_{};
  double max_speed_mps_ = 0.0;
  int max_speed_capsule_ = 0;
  double max_speed_time_s_ = 0.0;
};

/// The simulated human as a session's human source: exact capsules, age 0, always known.
class SimulatedHumanSource final : public perception::HumanSource {
 public:
  /// `human` must outlive the source.
  explicit SimulatedHumanSource(const SimulatedHuman& human) : human_(human) {}
  void observe(double t_s, perception::HumanObservation& out) override;

 private:
  const SimulatedHuman& human_;
};

}  // namespace dynzone::sim
