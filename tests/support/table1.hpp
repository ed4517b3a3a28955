#pragma once
// The paper's Table 1 task (Scalera et al. 2022): the start configuration and five way points
// [rad], t_wp = 2 s; the same numbers as data/scenarios/table1.yaml. Shared by tests and benchmarks.

#include "robot/trajectory.hpp"

#include <vector>

namespace dynzone::test {

inline std::vector<robot::Vector7d> table1_waypoints() {
  using robot::Vector7d;
  return {(Vector7d() << 0.469, -0.619, -2.637, -2.721, 1.101, 3.440, -2.208).finished(),
          (Vector7d() << 2.788, 1.602, -2.541, -2.080, 0.014, 0.817, 0.103).finished(),
          (Vector7d() << 0.903, -0.713, -2.674, -1.387, 1.050, 3.167, 2.698).finished(),
          (Vector7d() << -0.945, 1.604, -2.531, -0.573, -0.272, 0.554, 1.219).finished(),
          (Vector7d() << 1.372, 0.532, -1.414, -2.074, 0.161, 1.008, -0.846).finished(),
          (Vector7d() << -0.496, -1.288, -2.126, -1.390, -2.615, 2.759, -0.022).finished()};
}

/// The whole Table 1 task.
inline const robot::WaypointTrajectory& table1() {
  static const robot::WaypointTrajectory task(table1_waypoints(), 2.0);
  return task;
}

/// Its first `n` way points after the start (shorter tests).
inline robot::WaypointTrajectory table1_first(int n) {
  std::vector<robot::Vector7d> w = table1_waypoints();
  w.resize(static_cast<size_t>(n) + 1);
  return robot::WaypointTrajectory(w, 2.0);
}

}  // namespace dynzone::test
