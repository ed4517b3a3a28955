#pragma once
// `dynzone robot driver --sim`: the Bullet Panda behind drake-franka-driver's LCM protocol
// (bridge/panda_protocol.hpp), a peer process for every `--robot lcm` session that has no Panda.
// It keeps the real driver's rules (franka-driver/franka_driver.cc, [drake-franka-driver] in
// docs/references.md):
//
//   - a status on the status channel every tick, at 1 kHz (q, q_d, dq, dq_d, ddq_d, tau_J, tau_J_d
//     = tau_J − gravity, tau_ext = 0, the share of the last 100 ticks that had a fresh command,
//     robot_mode, robot_utime = the driver's own clock in µs from 0, control_mode left 0 as the
//     real driver leaves it);
//   - every tick it drains the command channel and uses the newest command; one whose utime is
//     more than expire_s away from the wall clock is dropped: in velocity mode the robot is
//     commanded zero velocity, in position mode it holds the last position;
//   - a command for another mode (control_mode_expected), with arrays of the wrong sizes or with
//     numbers that are not finite puts the robot in an error state: robot_mode reflex, the brakes
//     hold it where it is, until the driver is restarted (the real driver exits).
//
// The command filter is libfranka's for JointVelocities / JointPositions with limit_rate and
// --low_pass_freq: a first-order low-pass, gain dt / (dt + 1 / (2π f_c)), f_c = 30 Hz, on the
// commanded velocity (velocity mode) or position (position mode); the velocity is then clamped to
// the joint speed limits (libfranka's rate limiter also bounds acceleration and jerk; that part is
// not modelled). The filtered command is the robot's desired motion (q_d, dq_d, ddq_d), which the
// computed-torque tracking controller (robot/tracking_controller.hpp) makes the Bullet Panda
// follow, as the Panda's joint impedance controller makes the real arm follow it.
//
// Timing: ticks are scheduled on the steady clock; when the process falls more than 10 ticks
// behind (paused, overloaded), the missed ticks publish no status and are counted, but the arm
// moves on through them (their physics steps run at once, on the command of then), as a real arm
// does while its driver's process stalls.

#include "bridge/panda_protocol.hpp"
#include "robot/model.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

namespace dynzone::bridge {

struct DriverSimParams {
  std::string lcm_url;  ///< "" is LCM's default.
  std::string status_channel = kStatusChannel;
  std::string command_channel = kCommandChannel;
  PandaControlMode mode = PandaControlMode::kVelocity;
  double expire_s = 0.1;                             ///< drake-franka-driver's --expire_sec default.
  double low_pass_hz = 30.0;                         ///< libfranka's --low_pass_freq of the driver.
  double tick_s = 1e-3;                              ///< libfranka's control period.
  robot::Vector7d q0_rad = robot::Vector7d::Zero();  ///< Where the arm starts, at rest.

  /// Throws std::invalid_argument naming the field out of range (q0 outside the joint limits too).
  void validate(const robot::Model& model) const;
};

struct DriverSimStats {
  std::int64_t ticks = 0;
  std::int64_t skipped_ticks = 0;  ///< Ticks missed while more than 10 behind: no status, but their physics run.
  std::int64_t commands = 0;       ///< Commands received (valid or not).
  std::int64_t undecodable = 0;    ///< Of them, did not decode.
  std::int64_t expired_ticks = 0;  ///< Ticks whose newest command was older than expire_s (or none yet).
  std::string error;               ///< Why the robot went into its error state; empty if it did not.
  double travel_rad = 0.0;         ///< Sum over joints of the path each joint travelled.
};

/// Runs the simulated driver until `stop` becomes true. `on_ready` is called once the bus is open
/// and the first status is published. Throws std::runtime_error if the bus cannot be opened.
DriverSimStats run_driver_sim(const robot::Model& model, const DriverSimParams& params, const std::atomic<bool>& stop,
                              const std::function<void()>& on_ready = {});

}  // namespace dynzone::bridge
