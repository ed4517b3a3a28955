#include "robot/tracking_controller.hpp"

#include "robot/dynamics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dynzone::robot {

void TrackingControllerParams::validate() const {
  if (!(natural_frequency_radps > 0.0) || !std::isfinite(natural_frequency_radps))
    throw std::invalid_argument("natural_frequency_radps = " + std::to_string(natural_frequency_radps) + " must be > 0");
  if (!(damping_ratio > 0.0) || !std::isfinite(damping_ratio))
    throw std::invalid_argument("damping_ratio = " + std::to_string(damping_ratio) + " must be > 0");
}

TrackingController::TrackingController(const Model& model, const TrackingControllerParams& params) : model_(model), params_(params) {
  params_.validate();
  kp_per_s2_ = params_.natural_frequency_radps * params_.natural_frequency_radps;
  kd_per_s_ = 2.0 * params_.damping_ratio * params_.natural_frequency_radps;
}

TrackingCommand TrackingController::torque(const JointState& ref, const Vector7d& q_rad, const Vector7d& qd_radps) const {
  const Vector7d qdd_cmd = ref.qdd_radps2 + kd_per_s_ * (ref.qd_radps - qd_radps) + kp_per_s2_ * (ref.q_rad - q_rad);
  TrackingCommand out;
  out.tau_Nm = inverse_dynamics<double>(model_, q_rad, qd_radps, qdd_cmd);
  if (params_.clamp_to_limits) {
    const Vector7d& limit = model_.limits.tau_max_Nm;
    const Vector7d clamped = out.tau_Nm.cwiseMax(-limit).cwiseMin(limit);
    out.clamped = clamped != out.tau_Nm;
    out.tau_Nm = clamped;
  }
  return out;
}

}  // namespace dynzone::robot
