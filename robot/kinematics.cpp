#include "robot/kinematics.hpp"

#include "robot/joint_rotation.hpp"

#include <cmath>

namespace dynzone::robot {

LinkPoses forward_kinematics(const Model& model, const Vector7d& q_rad) {
  LinkPoses poses;
  poses.X_BaseLink[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kNumJoints; ++i) {
    const Joint& joint = model.joints[i];
    double s, c;
    detail::sin_cos(q_rad[i], s, c);
    // Columns of R_ParentChild * Rz(q): the rotated x and y axes and the joint axis.
    Eigen::Matrix3d R_local;
    R_local.col(0) = detail::fixed_to_parent(joint, Eigen::Vector3d(c, s, 0.0));
    R_local.col(1) = detail::fixed_to_parent(joint, Eigen::Vector3d(-s, c, 0.0));
    R_local.col(2) = detail::fixed_to_parent(joint, Eigen::Vector3d(0.0, 0.0, 1.0));
    const Eigen::Isometry3d& parent = poses.X_BaseLink[i];
    Eigen::Isometry3d& child = poses.X_BaseLink[i + 1];
    child.linear().noalias() = parent.linear() * R_local;
    child.translation() = parent.translation() + parent.linear() * joint.p_ParentChild_m;
    child.makeAffine();
  }
  poses.X_BaseFlange = poses.X_BaseLink[kNumJoints] * model.X_Link7Flange;
  return poses;
}

void forward_kinematics(const Model& model, const Vector7d& q_rad, const Vector7d& qd_radps, LinkPoses& poses, LinkVelocities& velocities) {
  poses = forward_kinematics(model, q_rad);
  velocities.w_Base_radps[0].setZero();
  velocities.v_BaseOrigin_Base_mps[0].setZero();
  for (int i = 1; i <= kNumJoints; ++i) {
    const Eigen::Vector3d& w_parent = velocities.w_Base_radps[i - 1];
    const Eigen::Vector3d r = poses.X_BaseLink[i].translation() - poses.X_BaseLink[i - 1].translation();
    velocities.v_BaseOrigin_Base_mps[i] = velocities.v_BaseOrigin_Base_mps[i - 1] + w_parent.cross(r);
    velocities.w_Base_radps[i] = w_parent + qd_radps[i - 1] * poses.X_BaseLink[i].linear().col(2);
  }
}

Eigen::Matrix<double, 6, kNumJoints> point_jacobian(const Model&, const LinkPoses& poses, int link, const Eigen::Vector3d& p_Link_m) {
  Eigen::Matrix<double, 6, kNumJoints> J = Eigen::Matrix<double, 6, kNumJoints>::Zero();
  const Eigen::Vector3d p_Base = poses.X_BaseLink[link] * p_Link_m;
  for (int j = 1; j <= link; ++j) {
    const Eigen::Vector3d z = poses.X_BaseLink[j].linear().col(2);
    J.block<3, 1>(0, j - 1) = z.cross(p_Base - poses.X_BaseLink[j].translation());
    J.block<3, 1>(3, j - 1) = z;
  }
  return J;
}

Eigen::Vector3d point_velocity(const LinkPoses& poses, const LinkVelocities& velocities, int link, const Eigen::Vector3d& p_Link_m) {
  const Eigen::Vector3d r = poses.X_BaseLink[link].linear() * p_Link_m;
  return velocities.v_BaseOrigin_Base_mps[link] + velocities.w_Base_radps[link].cross(r);
}

RobotCapsules robot_capsules(const Model& model, const LinkPoses& poses) {
  RobotCapsules out;
  for (int k = 0; k < kNumCapsules; ++k) {
    const CapsuleSpec& c = model.capsules[k];
    out[k] = Capsule{{poses.X_BaseLink[c.link] * c.a_Link_m, poses.X_BaseLink[c.link] * c.b_Link_m}, c.radius_m};
  }
  return out;
}

}  // namespace dynzone::robot
