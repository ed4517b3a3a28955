#pragma once
// Forward kinematics of the arm: link frames, velocities, point Jacobians and the robot capsules
// in the base frame. All results are expressed in the base frame (panda_link0).
//
// Real-time contract: fixed-size results, no allocation, no exceptions.

#include "core/capsule.hpp"
#include "robot/model.hpp"

#include <array>

namespace dynzone::robot {

/// Poses of the base (index 0) and links 1..7 (index i) in the base frame, and the flange.
struct LinkPoses {
  std::array<Eigen::Isometry3d, kNumJoints + 1> X_BaseLink;
  Eigen::Isometry3d X_BaseFlange;
};

/// Spatial velocities of the link frames, in the base frame: angular velocity w and the linear
/// velocity of the link frame's origin v. Index 0 is the base (zero).
struct LinkVelocities {
  std::array<Eigen::Vector3d, kNumJoints + 1> w_Base_radps;
  std::array<Eigen::Vector3d, kNumJoints + 1> v_BaseOrigin_Base_mps;
};

/// The robot's capsules placed in the base frame (Model::capsules at a configuration).
using RobotCapsules = std::array<Capsule, kNumCapsules>;

LinkPoses forward_kinematics(const Model& model, const Vector7d& q_rad);

/// Link poses and velocities for joint positions q and velocities qd.
void forward_kinematics(const Model& model, const Vector7d& q_rad, const Vector7d& qd_radps, LinkPoses& poses, LinkVelocities& velocities);

/// Geometric Jacobian of a point p rigidly attached to link `link` (0..7), p given in that link's
/// frame: rows 0..2 map qd to the point's linear velocity, rows 3..5 to the link's angular
/// velocity, both in the base frame. Columns of joints beyond `link` are zero.
Eigen::Matrix<double, 6, kNumJoints> point_jacobian(const Model& model, const LinkPoses& poses, int link, const Eigen::Vector3d& p_Link_m);

/// Linear velocity [m/s], in the base frame, of a point fixed to `link`, given in the link frame.
Eigen::Vector3d point_velocity(const LinkPoses& poses, const LinkVelocities& velocities, int link, const Eigen::Vector3d& p_Link_m);

/// The model's capsules placed at the given link poses.
RobotCapsules robot_capsules(const Model& model, const LinkPoses& poses);

}  // namespace dynzone::robot
