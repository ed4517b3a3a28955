#pragma once
// The real Panda as a session's plant (robot/plant.hpp), over drake-franka-driver's LCM protocol
// (bridge/panda_protocol.hpp): `dynzone live --robot lcm`, `dynzone replay --realtime --robot lcm`.
//
// Every control step the session reads the newest PANDA_STATUS (measure(): if none has arrived
// since the step before, it waits up to 0.5 ms for one, so that the command follows the status
// closely) and publishes one PANDA_COMMAND (apply()): in velocity mode qd = qd_ref + τ qdd_ref +
// K (q_ref − q), clamped to the joint speed limits (the driver integrates it on the robot, after
// its 30 Hz low-pass, whose time constant τ the command leads by); in position mode q_ref. Commands are stamped with the wall
// clock (the driver's expiry compares wall clocks).
//
// Fail closed. A status is trusted only when it decodes with the checked decoder, has 7 joints and
// finite numbers (others are counted and ignored). Then:
//   - the newest status older than max_status_age_s: the state is unknown (NaN), the supervisor
//     stops; commands continue open loop along the stop (kStatusStale);
//   - older than lost_after_s: the driver is gone (kDriverLost);
//   - robot_mode other than move (a reflex, the user stop, guiding): kRobotError;
//   - robot_utime going back: a driver that restarted (kDriverRestarted);
//   - a command on the command channel this session did not send: another publisher (kForeignCommander);
//   - a joint further than max_tracking_error_rad from the reference: kOffReference;
// each of the last five ends the session, and nothing more is published after it.
//
// Thread contract: a receiver thread of its own runs LCM's handler loop; measure(), apply() and
// describe_fault() belong to the session thread; stats() may be called from any thread. measure()
// and apply() take a short lock and do not allocate; measure() blocks at most 0.5 ms.

#include "bridge/panda_protocol.hpp"
#include "robot/model.hpp"
#include "robot/plant.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace dynzone::bridge {

struct LcmPandaParams {
  std::string lcm_url;  ///< "" is LCM's default ($LCM_DEFAULT_URL).
  std::string status_channel = kStatusChannel;
  std::string command_channel = kCommandChannel;
  PandaControlMode mode = PandaControlMode::kVelocity;
  double max_status_age_s = 0.010;       ///< Ten status periods: older, the robot's state is unknown → stop.
  double lost_after_s = 0.250;           ///< No status for this long: the driver is gone → the session ends.
  double max_tracking_error_rad = 0.10;  ///< Per joint, |q_ref − q|: further → the session ends.
  double position_gain_per_s = 20.0;     ///< K of the velocity command [1/s].
  /// Velocity mode: the time constant of the driver's command filter, led away. drake-franka-driver
  /// passes commands through libfranka's first-order low-pass (--low_pass_freq, 30 Hz by default),
  /// whose output trails a ramp by τ = 1 / (2π f_c) = 5.3 ms; the velocity command leads by
  /// + τ q̈_ref. Measured: tracking 2.0 mrad at worst instead of 6.5, joint 1's braking torque
  /// 79 N m instead of 83–86 (in process 78). Position commands are not led: leading them by
  /// + τ q̇_ref made the stops saturate three joints here (0.085 rad of error).
  double filter_lead_s = 1.0 / (2.0 * 3.14159265358979323846 * 30.0);

  /// Throws std::invalid_argument naming the field out of range.
  void validate() const;
};

struct LcmPandaStats {
  std::int64_t statuses = 0;           ///< Valid statuses received.
  std::int64_t statuses_rejected = 0;  ///< Did not decode, not 7 joints, or not finite.
  std::int64_t commands_sent = 0;
  std::int64_t foreign_commands = 0;  ///< Commands on the channel this session did not send.
  std::int64_t publish_errors = 0;
  std::string first_problem;  ///< The first rejected status, described.
  /// Status arrival → the command of that step published [s], over every command sent (1 µs bins);
  /// NaN before the first command.
  double latency_p50_s = 0.0, latency_p99_s = 0.0, latency_p999_s = 0.0, latency_max_s = 0.0;
};

class LcmPanda final : public robot::Plant {
 public:
  /// Opens the bus and subscribes both channels. Throws std::runtime_error naming the URL or
  /// channel that cannot be used, std::invalid_argument for bad params.
  LcmPanda(const robot::Model& model, const LcmPandaParams& params);
  ~LcmPanda() override;
  LcmPanda(const LcmPanda&) = delete;
  LcmPanda& operator=(const LcmPanda&) = delete;

  /// Waits up to timeout_s for a valid status, then checks the robot is moving under control
  /// (robot_mode move) and within tolerance_rad of q_start on every joint. Throws
  /// std::runtime_error saying what is missing or wrong (no status: is a driver running?).
  void wait_until_ready(const robot::Vector7d& q_start_rad, double timeout_s, double tolerance_rad);

  void measure(double t_s, robot::PlantReading& out) override;
  void apply(const robot::JointState& reference, robot::PlantReading& reading) override;
  [[nodiscard]] std::string describe_fault() const override;

  [[nodiscard]] LcmPandaStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::bridge
