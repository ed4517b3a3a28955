#pragma once
// Inverse dynamics of the arm by the recursive Newton–Euler algorithm (RNEA), with the identified
// friction: the paper's eq. (8),
//   tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f(qd),
// where tau_f is the sigmoid friction of Gaz et al. 2019 (robot::FrictionParams) in place of the
// paper's viscous + Coulomb terms.
//
// Every function is templated on the scalar so that the same code runs on doubles and on
// forward-mode automatic-differentiation numbers (robot::Dual): the stop-time solver gets the
// exact derivative d tau / d t_s by seeding q, qd, qdd with their derivatives along t_s.
// Only double and Dual are instantiated (dynamics.cpp).
//
// Real-time contract: no allocation, no exceptions, no I/O; safe to call from many threads on
// one shared Model.

#include "robot/model.hpp"

#include <unsupported/Eigen/AutoDiff>

namespace dynzone::robot {

/// Forward-mode AD number with one derivative direction.
using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;

/// Which terms of eq. (8) to include. The default is all of them: the torque a drive must deliver.
struct DynamicsTerms {
  bool gravity = true;   ///< g(q)
  bool velocity = true;  ///< C(q, qd) qd (Coriolis and centrifugal)
  bool friction = true;  ///< tau_f(qd)
};

/// Joint torques [Nm] for positions q [rad], velocities qd [rad/s], accelerations qdd [rad/s^2].
/// The inertial term M(q) qdd is always included (pass qdd = 0 to drop it).
template <typename T>
Vector7<T> inverse_dynamics(const Model& model, const Vector7<T>& q, const Vector7<T>& qd, const Vector7<T>& qdd,
                            const DynamicsTerms& terms = {});

/// Friction torque tau_f(qd) [Nm] of the sigmoid model, per joint.
template <typename T>
Vector7<T> friction_torque(const Model& model, const Vector7<T>& qd);

/// Joint-space mass matrix M(q) [kg m^2] (symmetric positive definite), from RNEA columns.
Matrix7d mass_matrix(const Model& model, const Vector7d& q);

/// Gravity torque g(q) [Nm].
Vector7d gravity_torque(const Model& model, const Vector7d& q);

/// Coriolis and centrifugal torque C(q, qd) qd [Nm].
Vector7d coriolis_torque(const Model& model, const Vector7d& q, const Vector7d& qd);

/// Kinetic energy 1/2 qd^T M(q) qd [J] and potential energy (zero at z = 0 of the base) [J].
double kinetic_energy_J(const Model& model, const Vector7d& q, const Vector7d& qd);
double potential_energy_J(const Model& model, const Vector7d& q);

}  // namespace dynzone::robot
