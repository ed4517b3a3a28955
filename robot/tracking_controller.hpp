#pragma once
// TrackingController — the joint-space tracking controller of the paper's Fig. 5: computed torque
// with PD feedback, run every 1 ms (paper §4.3) on the measured joint positions and velocities,
// following the supervisor's current reference (nominal task, stop or restart trajectory).
//
//   qdd_cmd = qdd_ref + K_d (qd_ref - qd) + K_p (q_ref - q)
//   tau     = inverse_dynamics(q, qd, qdd_cmd)      (paper eq. (8): M qdd_cmd + C qd + g + tau_f)
//
// With an exact model the error e = q_ref - q then obeys e'' + K_d e' + K_p e = 0; the gains are
// set per joint from a natural frequency and a damping ratio, K_p = w^2, K_d = 2 zeta w, so that
// every joint's error decays like a second-order system independent of the arm's configuration.
// The friction term cancels the friction the plant applies (robot::BulletPanda subtracts
// tau_f(qd) from the motor torque).
//
// The motor torque is clamped to +-tau_max per joint, as the drives would; torque() reports
// whether it had to clamp so that a simulation can count it.
//
// Real-time contract: torque() does not allocate, throw or do I/O. Immutable after construction;
// one instance may be shared by several threads.

#include "robot/model.hpp"
#include "robot/trajectory.hpp"

namespace dynzone::robot {

struct TrackingControllerParams {
  double natural_frequency_radps = 60.0;  ///< w of the error dynamics [rad/s]; > 0.
  double damping_ratio = 1.0;             ///< zeta; > 0 (1 = critically damped).
  bool clamp_to_limits = true;            ///< Clamp the motor torque to +-tau_max.

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// The result of one control step.
struct TrackingCommand {
  Vector7d tau_Nm = Vector7d::Zero();  ///< Motor torque to apply over the next step.
  bool clamped = false;                ///< Some joint's torque was clamped to its limit.
};

class TrackingController {
 public:
  /// The model must outlive the controller. Throws std::invalid_argument for bad params.
  TrackingController(const Model& model, const TrackingControllerParams& params = {});

  /// Motor torque for the reference state `ref` at the measured positions q [rad] and
  /// velocities qd [rad/s].
  TrackingCommand torque(const JointState& ref, const Vector7d& q_rad, const Vector7d& qd_radps) const;

  const TrackingControllerParams& params() const { return params_; }
  double kp_per_s2() const { return kp_per_s2_; }  ///< K_p = w^2 [1/s^2]
  double kd_per_s() const { return kd_per_s_; }    ///< K_d = 2 zeta w [1/s]

 private:
  const Model& model_;
  TrackingControllerParams params_;
  double kp_per_s2_;
  double kd_per_s_;
};

}  // namespace dynzone::robot
