#pragma once
// What dynzone and drake-franka-driver agree on (RobotLocomotion/drake-franka-driver,
// franka-driver/franka_driver.cc; Drake's lcmtypes/lcmt_panda_status.lcm and
// lcmt_panda_command.lcm, [drake-franka-driver] and [drake-lcmtypes] in docs/references.md):
//
//   PANDA_STATUS   drake.lcmt_panda_status, published by the driver at 1 kHz (every libfranka tick)
//   PANDA_COMMAND  drake.lcmt_panda_command, read by the driver at every tick (the newest wins)
//
// A command names exactly one mode: control_mode_expected is one CONTROL_MODE_* bit, its array
// has 7 entries and the other two 0. Its utime is the host's wall clock in µs; the driver drops
// a command older than --expire_sec (velocity mode: zero velocity; position mode: hold the last
// position). Velocity is the driver's default mode and ours.

#include <cstdint>
#include <string>

namespace dynzone::bridge {

inline constexpr const char* kStatusChannel = "PANDA_STATUS";
inline constexpr const char* kCommandChannel = "PANDA_COMMAND";

/// lcmt_panda_status.CONTROL_MODE_* (one bit each).
enum class PandaControlMode : std::int8_t { kPosition = 1, kVelocity = 2, kTorque = 4 };
/// "position", "velocity", "torque".
const char* to_string(PandaControlMode mode);
/// "velocity" or "position" (the modes dynzone commands); throws std::runtime_error naming `option`.
PandaControlMode parse_control_mode(const std::string& text, const std::string& option);

/// lcmt_panda_status.robot_mode (libfranka's RobotMode).
enum class PandaRobotMode : std::int8_t {
  kOther = 0,
  kIdle = 1,
  kMove = 2,
  kGuiding = 3,
  kReflex = 4,
  kUserStopped = 5,
  kAutomaticErrorRecovery = 6
};
/// "move", "reflex", ...; "unknown (N)" for a value outside the enum.
std::string to_string(PandaRobotMode mode);

/// The host's wall clock in µs since the epoch (the protocol's utime).
std::int64_t wall_clock_us();

}  // namespace dynzone::bridge
