#include "bridge/panda_protocol.hpp"

#include <chrono>
#include <stdexcept>

namespace dynzone::bridge {

const char* to_string(PandaControlMode mode) {
  switch (mode) {
    case PandaControlMode::kPosition:
      return "position";
    case PandaControlMode::kVelocity:
      return "velocity";
    case PandaControlMode::kTorque:
      return "torque";
  }
  return "unknown";
}

PandaControlMode parse_control_mode(const std::string& text, const std::string& option) {
  if (text == "velocity") return PandaControlMode::kVelocity;
  if (text == "position") return PandaControlMode::kPosition;
  throw std::runtime_error(option + " '" + text + "' is not a control mode: velocity or position");
}

std::string to_string(PandaRobotMode mode) {
  switch (mode) {
    case PandaRobotMode::kOther:
      return "other";
    case PandaRobotMode::kIdle:
      return "idle";
    case PandaRobotMode::kMove:
      return "move";
    case PandaRobotMode::kGuiding:
      return "guiding";
    case PandaRobotMode::kReflex:
      return "reflex";
    case PandaRobotMode::kUserStopped:
      return "user_stopped";
    case PandaRobotMode::kAutomaticErrorRecovery:
      return "automatic_error_recovery";
  }
  return "unknown (" + std::to_string(static_cast<int>(mode)) + ")";
}

std::int64_t wall_clock_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace dynzone::bridge
