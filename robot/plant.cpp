#include "robot/plant.hpp"

namespace dynzone::robot {

const char* to_string(PlantFault fault) {
  switch (fault) {
    case PlantFault::kNone:
      return "none";
    case PlantFault::kStatusStale:
      return "status_stale";
    case PlantFault::kDriverLost:
      return "driver_lost";
    case PlantFault::kRobotError:
      return "robot_error";
    case PlantFault::kDriverRestarted:
      return "driver_restarted";
    case PlantFault::kForeignCommander:
      return "foreign_commander";
    case PlantFault::kOffReference:
      return "off_reference";
  }
  return "unknown";
}

bool ends_session(PlantFault fault) { return fault != PlantFault::kNone && fault != PlantFault::kStatusStale; }

}  // namespace dynzone::robot
