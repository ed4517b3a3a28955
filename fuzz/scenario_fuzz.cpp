// Fuzzes the scenario reader (app/scenario.hpp, parse_scenario) against the shipped Panda.
// Oracle: any input either reads or throws std::runtime_error; a scenario read keeps its limits
// (segment time, way-point count, joint range, floor height) and its trajectory evaluates to
// finite states at any time, however large. (The feasibility scan of load_scenario is arithmetic
// on an input already validated here, ~1 ms a segment: tests/app/scenario_test.cpp covers it.)
#include "app/scenario.hpp"
#include "robot/trajectory.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace {

const dynzone::robot::Model& panda() {
  static const dynzone::robot::Model m = dynzone::robot::load_model(std::string(DYNZONE_DATA_DIR) + "/robots/panda.urdf",
                                                                    std::string(DYNZONE_DATA_DIR) + "/robots/panda_params.yaml");
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using dynzone::robot::WaypointTrajectory;
  const std::string text(reinterpret_cast<const char*>(data), size);
  dynzone::app::Scenario s;
  try {
    s = dynzone::app::parse_scenario(text, "fuzz.yaml", panda());
  } catch (const std::runtime_error&) {
    return 0;
  }
  if (!(s.t_wp_s >= WaypointTrajectory::kMinSegmentTime_s && s.t_wp_s <= WaypointTrajectory::kMaxSegmentTime_s)) std::abort();
  if (s.waypoints_rad.size() < 2 || s.waypoints_rad.size() > WaypointTrajectory::kMaxWaypoints + 1u) std::abort();
  for (const auto& q : s.waypoints_rad)
    if (!panda().within_position_limits(q)) std::abort();
  if (!(s.floor_z_m >= dynzone::app::kMinFloorZ_m && s.floor_z_m <= 0.0)) std::abort();
  const WaypointTrajectory task(s.waypoints_rad, s.t_wp_s);
  for (const double t_s : {-1.0, 0.0, 0.5 * task.duration_s(), task.duration_s(), 1e300})
    if (!task.at(t_s).q_rad.allFinite()) std::abort();
  return 0;
}
