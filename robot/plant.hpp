#pragma once
// The robot a session drives, whichever it is: the Bullet Panda in this process
// (robot/bullet_plant.hpp) or a Panda behind drake-franka-driver over LCM (bridge/lcm_panda.hpp).
// The session runner (session/session.hpp) calls, every control step, measure() and then apply()
// with the supervisor's reference; it does not know which plant it drives.
//
// Faults. A plant that cannot vouch for its measured state says so: the state is NaN and the
// supervisor stops (its kRobotInvalid), and the fault is named for the session's events. Some
// faults end the session at once: nothing more is commanded, and the robot's own driver brings it
// to rest (drake-franka-driver turns a missing command into zero velocity after its expiry). A
// person then has to look at the robot and start a new session.
//
// Real-time contract: measure() and apply() do not allocate, throw or block longer than a control
// step; one plant per session thread.

#include "robot/tracking_controller.hpp"
#include "robot/trajectory.hpp"

#include <string>

namespace dynzone::robot {

enum class PlantFault {
  kNone,
  kStatusStale,       ///< The newest status is older than the plant's limit: state unknown, the robot stops.
  kDriverLost,        ///< No status for so long that the driver is taken to be gone. Ends the session.
  kRobotError,        ///< The robot reports a mode other than moving under control (reflex, user stop, ...). Ends the session.
  kDriverRestarted,   ///< The robot's clock went back: a driver that restarted. Ends the session.
  kForeignCommander,  ///< Commands this session did not send appeared on the command channel. Ends the session.
  kOffReference,      ///< The measured position is further from the reference than the plant allows. Ends the session.
};
const char* to_string(PlantFault fault);
/// True for the faults that end the session.
bool ends_session(PlantFault fault);

/// The plant's state at one control step.
struct PlantReading {
  JointState measured;                 ///< q and qd; NaN when the plant cannot vouch for them.
  Vector7d tau_Nm = Vector7d::Zero();  ///< The joint torque of the step: commanded (in process) or measured (tau_J of a real robot).
  bool tau_clamped = false;            ///< The commanded torque was clamped to its limit (in process).
  PlantFault fault = PlantFault::kNone;
};

class Plant {
 public:
  virtual ~Plant() = default;
  /// The state at session time t_s (one call per control step, t_s non-decreasing).
  virtual void measure(double t_s, PlantReading& out) = 0;
  /// Follow `reference` over the next control step; `reading` is this step's measure(). Fills
  /// reading.tau_Nm and tau_clamped where the plant knows them.
  virtual void apply(const JointState& reference, PlantReading& reading) = 0;
  /// What the last fault was, with its values, for the session's events (may allocate; called
  /// once per change of fault).
  [[nodiscard]] virtual std::string describe_fault() const = 0;
};

}  // namespace dynzone::robot
