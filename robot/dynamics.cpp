#include "robot/dynamics.hpp"

#include "robot/joint_rotation.hpp"
#include "robot/kinematics.hpp"

#include <cmath>

namespace dynzone::robot {
namespace {

using detail::sin_cos;
using detail::to_child;
using detail::to_parent;
template <typename T>
using Vec3 = detail::Vec3<T>;

template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

}  // namespace

template <typename T>
Vector7<T> friction_torque(const Model& model, const Vector7<T>& qd) {
  using std::exp;
  Vector7<T> tau;
  const FrictionParams& f = model.friction;
  for (int i = 0; i < kNumJoints; ++i) {
    tau[i] = f.phi1_Nm[i] / (1.0 + exp(-f.phi2_sprad[i] * (qd[i] + f.phi3_radps[i]))) - f.offset_Nm[i];
  }
  return tau;
}

template <typename T>
Vector7<T> inverse_dynamics(const Model& model, const Vector7<T>& q, const Vector7<T>& qd, const Vector7<T>& qdd,
                            const DynamicsTerms& terms) {
  std::array<T, kNumJoints> c, s;
  std::array<Vec3<T>, kNumJoints> F, N;  // net force and moment on each link, link frame

  // Forward pass: link velocities and accelerations in link coordinates. The base accelerates
  // upwards at -g, which adds gravity to every link (Luh, Walker, Paul).
  Vec3<T> w = Vec3<T>::Zero(), dw = Vec3<T>::Zero();
  Vec3<T> a = Vec3<T>::Zero();
  if (terms.gravity) a = (-model.gravity_Base_mps2).template cast<T>();
  for (int i = 0; i < kNumJoints; ++i) {
    sin_cos(q[i], s[i], c[i]);
    const Joint& joint = model.joints[i];
    const Vec3<T> p = joint.p_ParentChild_m.template cast<T>();
    const Vec3<T> qd_i(T(0.0), T(0.0), terms.velocity ? qd[i] : T(0.0));
    const Vec3<T> w_parent = w;  // stays zero without the velocity terms
    // Origin acceleration of link i, from the parent's motion.
    a = to_child(joint, c[i], s[i], Vec3<T>(a + dw.cross(p) + w_parent.cross(w_parent.cross(p))));
    const Vec3<T> w_in_child = to_child(joint, c[i], s[i], w_parent);
    dw = to_child(joint, c[i], s[i], dw) + w_in_child.cross(qd_i);
    dw.z() += qdd[i];
    w = w_in_child + qd_i;

    const LinkInertia& link = model.links[i];
    const Vec3<T> com = link.p_LinkCom_m.template cast<T>();
    const Mat3<T> I = link.I_Com_kgm2.template cast<T>();
    const Vec3<T> a_com = a + dw.cross(com) + w.cross(w.cross(com));
    F[i] = link.mass_kg * a_com;
    N[i] = I * dw + w.cross(I * w);
  }

  // Backward pass: forces and moments transmitted to the parent, projected on the joint axes.
  Vector7<T> tau;
  Vec3<T> f = Vec3<T>::Zero(), n = Vec3<T>::Zero();  // exerted on link i by link i + 1, link i frame
  for (int i = kNumJoints - 1; i >= 0; --i) {
    const Vec3<T> com = model.links[i].p_LinkCom_m.template cast<T>();
    Vec3<T> n_i = N[i] + com.cross(F[i]) + n;
    Vec3<T> f_i = F[i] + f;
    tau[i] = n_i.z();
    if (i > 0) {
      const Joint& joint = model.joints[i];
      f = to_parent(joint, c[i], s[i], f_i);
      n = to_parent(joint, c[i], s[i], n_i) + joint.p_ParentChild_m.template cast<T>().cross(f);
    }
  }
  if (terms.friction) tau += friction_torque(model, qd);
  return tau;
}

Matrix7d mass_matrix(const Model& model, const Vector7d& q) {
  const DynamicsTerms inertia_only{false, false, false};
  const Vector7d zero = Vector7d::Zero();
  Matrix7d M;
  for (int j = 0; j < kNumJoints; ++j) M.col(j) = inverse_dynamics<double>(model, q, zero, Vector7d::Unit(j), inertia_only);
  return 0.5 * (M + M.transpose());
}

Vector7d gravity_torque(const Model& model, const Vector7d& q) {
  const Vector7d zero = Vector7d::Zero();
  return inverse_dynamics<double>(model, q, zero, zero, DynamicsTerms{true, false, false});
}

Vector7d coriolis_torque(const Model& model, const Vector7d& q, const Vector7d& qd) {
  return inverse_dynamics<double>(model, q, qd, Vector7d::Zero(), DynamicsTerms{false, true, false});
}

double kinetic_energy_J(const Model& model, const Vector7d& q, const Vector7d& qd) { return 0.5 * qd.dot(mass_matrix(model, q) * qd); }

double potential_energy_J(const Model& model, const Vector7d& q) {
  const LinkPoses poses = forward_kinematics(model, q);
  double V = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    const Eigen::Vector3d p_com = poses.X_BaseLink[i + 1] * model.links[i].p_LinkCom_m;
    V -= model.links[i].mass_kg * model.gravity_Base_mps2.dot(p_com);
  }
  return V;
}

template Vector7<double> inverse_dynamics<double>(const Model&, const Vector7<double>&, const Vector7<double>&, const Vector7<double>&,
                                                  const DynamicsTerms&);
template Vector7<Dual> inverse_dynamics<Dual>(const Model&, const Vector7<Dual>&, const Vector7<Dual>&, const Vector7<Dual>&,
                                              const DynamicsTerms&);
template Vector7<double> friction_torque<double>(const Model&, const Vector7<double>&);
template Vector7<Dual> friction_torque<Dual>(const Model&, const Vector7<Dual>&);

}  // namespace dynzone::robot
