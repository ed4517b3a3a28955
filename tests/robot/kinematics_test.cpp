// Forward kinematics against reference poses computed from the URDF joint chain ([franka-description], docs/references.md); Jacobians and
// point velocities against central finite differences of forward kinematics.
#include "robot/kinematics.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace dynzone::robot {
namespace {

using test::panda;

TEST(Kinematics, ReferencePoseAllZero) {
  const LinkPoses p = forward_kinematics(panda(), Vector7d::Zero());
  EXPECT_TRUE(p.X_BaseFlange.translation().isApprox(Eigen::Vector3d(0.088, 0.0, 0.926), 1e-12));
  EXPECT_TRUE(p.X_BaseFlange.linear().isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), 1e-12));
}

TEST(Kinematics, ReferencePoseReady) {
  Vector7d q;
  q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  const LinkPoses p = forward_kinematics(panda(), q);
  EXPECT_NEAR((p.X_BaseFlange.translation() - Eigen::Vector3d(0.3069, 0.0, 0.5903)).norm(), 0.0, 1e-4);
  Eigen::Matrix3d R;
  R << 0.7071, -0.7071, 0, -0.7071, -0.7071, 0, 0, 0, -1;
  EXPECT_LT((p.X_BaseFlange.linear() - R).cwiseAbs().maxCoeff(), 1e-4);
  // The hand TCP sits 0.1034 m further along the flange z axis ([franka-description]: panda_hand_tcp_joint).
  const Eigen::Vector3d tcp = p.X_BaseFlange * Eigen::Vector3d(0, 0, 0.1034);
  EXPECT_NEAR((tcp - Eigen::Vector3d(0.3069, 0.0, 0.4869)).norm(), 0.0, 1e-4);
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(11);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector7d q = test::random_q(rng);
    const int link = 1 + trial % kNumJoints;
    const Eigen::Vector3d p_Link = test::uniform(rng, -0.2 * Vector7d::Ones(), 0.2 * Vector7d::Ones()).head<3>();
    const LinkPoses poses = forward_kinematics(panda(), q);
    const auto J = point_jacobian(panda(), poses, link, p_Link);
    for (int j = 0; j < kNumJoints; ++j) {
      const LinkPoses plus = forward_kinematics(panda(), q + h * Vector7d::Unit(j));
      const LinkPoses minus = forward_kinematics(panda(), q - h * Vector7d::Unit(j));
      const Eigen::Vector3d dp = (plus.X_BaseLink[link] * p_Link - minus.X_BaseLink[link] * p_Link) / (2 * h);
      // Angular column: the rotation vector of R_minus^T R_plus, over 2h, in the base frame.
      const Eigen::Matrix3d dR = plus.X_BaseLink[link].linear() * minus.X_BaseLink[link].linear().transpose();
      const Eigen::AngleAxisd aa(dR);
      const Eigen::Vector3d dw = aa.axis() * aa.angle() / (2 * h);
      EXPECT_LT((J.block<3, 1>(0, j) - dp).norm(), 1e-8) << "trial " << trial << " joint " << j;
      EXPECT_LT((J.block<3, 1>(3, j) - dw).norm(), 1e-8) << "trial " << trial << " joint " << j;
    }
  }
}

TEST(Kinematics, PointVelocityMatchesFiniteDifferences) {
  std::mt19937_64 rng(12);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector7d q = test::random_q(rng);
    const Vector7d qd = test::random_qd(rng);
    const int link = 1 + trial % kNumJoints;
    const Eigen::Vector3d p_Link(0.05, -0.1, 0.15);
    LinkPoses poses;
    LinkVelocities vel;
    forward_kinematics(panda(), q, qd, poses, vel);
    const Eigen::Vector3d v = point_velocity(poses, vel, link, p_Link);
    const Eigen::Vector3d fd = (forward_kinematics(panda(), q + h * qd).X_BaseLink[link] * p_Link -
                                forward_kinematics(panda(), q - h * qd).X_BaseLink[link] * p_Link) /
                               (2 * h);
    EXPECT_LT((v - fd).norm(), 1e-7) << "trial " << trial;
    // And it equals J qd.
    EXPECT_LT((v - point_jacobian(panda(), poses, link, p_Link).topRows<3>() * qd).norm(), 1e-12);
  }
}

TEST(Kinematics, CapsulesFollowTheirLinks) {
  const LinkPoses p = forward_kinematics(panda(), Vector7d::Zero());
  const RobotCapsules caps = robot_capsules(panda(), p);
  // At q = 0 the base-shoulder capsule is the vertical column from the floor to the shoulder.
  EXPECT_TRUE(caps[0].axis.a_m.isApprox(Eigen::Vector3d(0, 0, 0), 1e-12));
  EXPECT_TRUE(caps[0].axis.b_m.isApprox(Eigen::Vector3d(0, 0, 0.333), 1e-12));
  // The wrist-hand capsule ends 0.1 m past the flange, pointing down.
  EXPECT_NEAR(caps[3].axis.b_m.z(), 0.926 - 0.1, 1e-12);
}

}  // namespace
}  // namespace dynzone::robot
