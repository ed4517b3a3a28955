#pragma once
// The random task generator of the paper's §4.3: a start configuration and way points joined by
// rest-to-rest quintics of t_wp each, such that in every segment at least one joint reaches its
// velocity limit while no joint exceeds its position, velocity, acceleration, jerk or torque limit
// (inverse dynamics on a 1 ms grid), no two non-adjacent robot capsules collide and no moving
// capsule touches the floor. Seeded and reproducible; it reports how many draws it rejected and why.
//
// It lives in safety/ rather than robot/ because the collision checks use the capsule geometry.

#include "robot/model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace dynzone::safety {

struct TaskGeneratorParams {
  int num_waypoints = 5;           ///< Way points after the start (paper: 5).
  double t_wp_s = 2.0;             ///< Time per segment (paper: 2 s).
  double grid_dt_s = 1e-3;         ///< Check grid for torques and collisions.
  double velocity_reach = 1.0;     ///< Peak speed of the fastest joint as a fraction of its limit, (0, 1].
  double floor_z_m = 0.0;          ///< Height of the floor in the base frame.
  double min_capsule_gap_m = 0.0;  ///< Clearance required between non-adjacent capsules and to the floor.
  int max_draws = 200000;          ///< Total draws before giving up.

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// Why draws were rejected, one counter per reason.
struct TaskRejections {
  int position = 0;        ///< A way point outside the joint limits.
  int acceleration = 0;    ///< A joint's peak acceleration over its limit.
  int jerk = 0;            ///< A joint's peak jerk over its limit.
  int torque = 0;          ///< |tau_i| > tau_max,i somewhere on the grid.
  int self_collision = 0;  ///< Two non-adjacent capsules closer than min_capsule_gap_m.
  int floor = 0;           ///< A moving capsule below floor_z_m + min_capsule_gap_m.
  int total() const { return position + acceleration + jerk + torque + self_collision + floor; }
  std::string summary() const;
};

struct GeneratedTask {
  std::vector<robot::Vector7d> waypoints;  ///< waypoints[0] is the start.
  double t_wp_s = 2.0;
  int draws = 0;
  TaskRejections rejected;
};

/// Throws std::runtime_error (with the rejection counts) when max_draws is exhausted.
GeneratedTask generate_random_task(const robot::Model& model, std::uint64_t seed, const TaskGeneratorParams& params = {});

/// The non-adjacent capsule pairs that the self-collision check tests.
inline constexpr int kSelfCollisionPairs[][2] = {{0, 2}, {0, 3}, {1, 3}};

/// True when no two non-adjacent capsules come closer than min_gap_m. No allocation (the
/// supervisor checks its stop and restart trajectories with it every cycle).
bool self_collision_free(const robot::Model& model, const robot::Vector7d& q_rad, double min_gap_m = 0.0);

/// Whether a configuration is free of self-collision and floor contact: an empty string when it
/// is, otherwise "self_collision" or "floor".
std::string collision_reason(const robot::Model& model, const robot::Vector7d& q_rad, const TaskGeneratorParams& params);

}  // namespace dynzone::safety
