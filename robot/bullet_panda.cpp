#include "robot/bullet_panda.hpp"

#include "robot/dynamics.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <Eigen/Eigenvalues>

namespace dynzone::robot {
namespace {

btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

btQuaternion bt(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

/// Principal axes of a barycentric inertia: I = R diag(moments) R^T with R a proper rotation.
void principal_axes(const Eigen::Matrix3d& I, Eigen::Matrix3d& R_LinkPrincipal, Eigen::Vector3d& moments) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  R_LinkPrincipal = eig.eigenvectors();
  if (R_LinkPrincipal.determinant() < 0) R_LinkPrincipal.col(2) *= -1.0;
  moments = eig.eigenvalues();
}

}  // namespace

struct BulletPanda::Impl {
  const Model& model;
  btMultiBody body;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;

  explicit Impl(const Model& m) : model(m), body(kNumJoints, 1.0, btVector3(1, 1, 1), true, false) {
    body.setBaseWorldTransform(btTransform::getIdentity());
    // Bullet's link frame is the link's principal-axes frame at its centre of mass.
    Eigen::Matrix3d R_parent = Eigen::Matrix3d::Identity();  // base: its own frame, "CoM" at the origin
    Eigen::Vector3d com_parent = Eigen::Vector3d::Zero();
    for (int i = 0; i < kNumJoints; ++i) {
      const Joint& joint = m.joints[i];
      const LinkInertia& link = m.links[i];
      Eigen::Matrix3d R_principal;
      Eigen::Vector3d moments;
      principal_axes(link.I_Com_kgm2, R_principal, moments);
      const Eigen::Matrix3d R_ParentThis = R_parent.transpose() * joint.R_ParentChild * R_principal;
      body.setupRevolute(i, link.mass_kg, bt(moments), i - 1, bt(Eigen::Matrix3d(R_ParentThis.transpose())),
                         bt(Eigen::Vector3d(R_principal.transpose() * Eigen::Vector3d::UnitZ())),
                         bt(Eigen::Vector3d(R_parent.transpose() * (joint.p_ParentChild_m - com_parent))),
                         bt(Eigen::Vector3d(R_principal.transpose() * link.p_LinkCom_m)), true);
      R_parent = R_principal;
      com_parent = link.p_LinkCom_m;
    }
    body.finalizeMultiDof();
    body.setLinearDamping(0.0);
    body.setAngularDamping(0.0);
    body.setUseGyroTerm(true);
    body.setMaxCoordinateVelocity(1e9);
    body.setCanSleep(false);
  }

  void apply(const Vector7d& tau_motor_Nm) {
    body.clearForcesAndTorques();
    const Vector7d tau_f = friction_torque<double>(model, qd());
    for (int i = 0; i < kNumJoints; ++i) {
      body.addJointTorque(i, tau_motor_Nm[i] - tau_f[i]);
      body.addLinkForce(i, bt(Eigen::Vector3d(model.links[i].mass_kg * model.gravity_Base_mps2)));
    }
  }

  Vector7d qd() const {
    Vector7d v;
    for (int i = 0; i < kNumJoints; ++i) v[i] = body.getJointVel(i);
    return v;
  }
};

BulletPanda::BulletPanda(const Model& model) : impl_(std::make_unique<Impl>(model)) {}
BulletPanda::~BulletPanda() = default;

void BulletPanda::set_state(const Vector7d& q_rad, const Vector7d& qd_radps) {
  for (int i = 0; i < kNumJoints; ++i) {
    impl_->body.setJointPos(i, q_rad[i]);
    impl_->body.setJointVel(i, qd_radps[i]);
  }
}

Vector7d BulletPanda::q_rad() const {
  Vector7d q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = impl_->body.getJointPos(i);
  return q;
}

Vector7d BulletPanda::qd_radps() const { return impl_->qd(); }

Vector7d BulletPanda::forward_dynamics(const Vector7d& tau_motor_Nm) {
  // Bullet's ABA adds qdd * dt to the joint velocities; with dt = 1 the change is qdd itself.
  const Vector7d qd0 = impl_->qd();
  impl_->apply(tau_motor_Nm);
  impl_->body.computeAccelerationsArticulatedBodyAlgorithmMultiDof(1.0, impl_->scratch_r, impl_->scratch_v, impl_->scratch_m, false, false,
                                                                   false);
  const Vector7d qdd = impl_->qd() - qd0;
  for (int i = 0; i < kNumJoints; ++i) impl_->body.setJointVel(i, qd0[i]);
  return qdd;
}

void BulletPanda::step(const Vector7d& tau_motor_Nm, double dt_s) {
  impl_->apply(tau_motor_Nm);
  impl_->body.computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt_s, impl_->scratch_r, impl_->scratch_v, impl_->scratch_m, false, false,
                                                                   false);
  impl_->body.stepPositionsMultiDof(dt_s);
}

}  // namespace dynzone::robot
