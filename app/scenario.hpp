#pragma once
// Scenario files (data/scenarios/*.yaml): a named way-point task, e.g. the paper's Table 1.
//
//   name: table1
//   t_wp_s: 2.0
//   waypoints_rad:            # the start configuration, then the way points, 7 numbers each
//     - [0.469, -0.619, ...]
//   floor_z_m: -0.15          # optional: the floor's height in the base frame (default 0; below 0
//                             # when the arm stands on a pedestal), for the floor check only
//
// A scenario is also checked against what the arm can do (check_task): a task the arm cannot
// follow is refused when it is loaded, by `sim`, `replay` and `live` alike, instead of driving the
// simulated arm at several times its velocity limit.

#include "robot/model.hpp"

#include <string>
#include <vector>

namespace dynzone::app {

struct Scenario {
  std::string name;
  double t_wp_s = 2.0;
  std::vector<robot::Vector7d> waypoints_rad;  ///< [0] is the start configuration.
  double floor_z_m = 0.0;                      ///< Floor height in the base frame; in [kMinFloorZ_m, 0].
};

/// Lowest floor a scenario may declare [m]: a pedestal higher than 2 m is not a workcell.
inline constexpr double kMinFloorZ_m = -2.0;

/// How close one segment of a way-point task comes to the model's limits, from a dense scan
/// (2001 instants per segment): peak |qd| / qd_max and peak |tau| / tau_max (the total torque of
/// eq. (8)) with the joint where each peaks, and the smallest self-collision gap (the capsule
/// pairs of safety::kSelfCollisionPairs) and floor gap (the moving capsules above z = floor_z_m
/// of the base) [m].
struct SegmentCheck {
  double velocity_ratio = 0.0;
  int velocity_joint = 1;  ///< 1..7
  double torque_ratio = 0.0;
  int torque_joint = 1;  ///< 1..7
  double self_gap_m = 0.0;
  double floor_gap_m = 0.0;

  /// Empty when the segment is feasible (both ratios <= 1 + 1e-9, both gaps >= 0), else what is not.
  [[nodiscard]] std::string violation() const;
};

/// One SegmentCheck per segment of the task (waypoints[0] is the start). Throws
/// std::invalid_argument for a task WaypointTrajectory refuses.
[[nodiscard]] std::vector<SegmentCheck> check_task(const robot::Model& model, const std::vector<robot::Vector7d>& waypoints_rad,
                                                   double t_wp_s, double floor_z_m = 0.0);

/// Reads and validates a scenario strictly: unknown, missing or repeated keys, a way point without
/// 7 finite numbers or outside the model's joint limits, fewer than two way points or more than
/// WaypointTrajectory::kMaxWaypoints, or t_wp_s outside [WaypointTrajectory::kMinSegmentTime_s,
/// kMaxSegmentTime_s], or floor_z_m outside [kMinFloorZ_m, 0] throw std::runtime_error naming the file, the field, the way point and the
/// joint. Does not check feasibility (`task check` prints it).
Scenario read_scenario(const std::string& path, const robot::Model& model);
/// read_scenario() from the text of a file (`path` names it in messages), for fuzzing.
Scenario parse_scenario(const std::string& text, const std::string& path, const robot::Model& model);

/// read_scenario(), then check_task(): a segment the arm cannot follow throws std::runtime_error
/// naming the file, the segment and the ratio or gap (e.g. "segment 0 -> 1: peak |qd|/limit =
/// 3.969 at joint 1 exceeds 1 (t_wp_s = 0.5 s is too short)"). What sim, replay and live load.
Scenario load_scenario(const std::string& path, const robot::Model& model);

}  // namespace dynzone::app
