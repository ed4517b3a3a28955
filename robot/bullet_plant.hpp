#pragma once
// The in-process plant of `sim` and `replay`: the Bullet Panda (robot/bullet_panda.hpp) driven by
// the computed-torque tracking controller (robot/tracking_controller.hpp), stepped by dt_s at each
// apply(). It runs on the session's clock, simulated or real, and never has a fault.

#include "robot/bullet_panda.hpp"
#include "robot/plant.hpp"

namespace dynzone::robot {

class BulletPlant final : public Plant {
 public:
  /// Starts at rest at q0. `model` must outlive the plant. Throws std::invalid_argument for bad
  /// controller params or dt_s <= 0.
  BulletPlant(const Model& model, const TrackingControllerParams& controller, const Vector7d& q0_rad, double dt_s);

  void measure(double t_s, PlantReading& out) override;
  void apply(const JointState& reference, PlantReading& reading) override;
  [[nodiscard]] std::string describe_fault() const override { return ""; }

 private:
  TrackingController controller_;
  BulletPanda panda_;
  double dt_s_;
};

}  // namespace dynzone::robot
