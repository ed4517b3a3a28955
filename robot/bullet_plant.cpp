#include "robot/bullet_plant.hpp"

#include <cmath>
#include <stdexcept>

namespace dynzone::robot {

BulletPlant::BulletPlant(const Model& model, const TrackingControllerParams& controller, const Vector7d& q0_rad, double dt_s)
    : controller_(model, controller), panda_(model), dt_s_(dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) throw std::invalid_argument("BulletPlant: dt_s must be > 0");
  panda_.set_state(q0_rad, Vector7d::Zero());
}

void BulletPlant::measure(double, PlantReading& out) {
  out.measured.q_rad = panda_.q_rad();
  out.measured.qd_radps = panda_.qd_radps();
  out.measured.qdd_radps2.setZero();
  out.fault = PlantFault::kNone;
}

void BulletPlant::apply(const JointState& reference, PlantReading& reading) {
  const TrackingCommand cmd = controller_.torque(reference, reading.measured.q_rad, reading.measured.qd_radps);
  reading.tau_Nm = cmd.tau_Nm;
  reading.tau_clamped = cmd.clamped;
  panda_.step(cmd.tau_Nm, dt_s_);
}

}  // namespace dynzone::robot
