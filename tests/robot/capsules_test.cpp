// The paper's four robot capsules must enclose the arm. The oracle is the real robot's own
// self-collision capsules (franka_arm.xacro, [franka-description], geometric radii without the
// 0.03 m safety margin) plus the Franka Hand's: each of them must lie inside its assigned capsule
// in every configuration. A capsule B lies inside capsule A iff every point p of B's segment has
// dist(p, A's segment) + r_B <= r_A; that distance is convex along B's segment, so checking B's two
// end points suffices.
#include "robot/kinematics.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

namespace dynzone::robot {
namespace {

using test::panda;

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

struct ReferenceCapsule {
  const char* what;
  int frame;                 // 0..7 link frames, 8 = flange (link8), 9 = hand
  Eigen::Vector3d centre_m;  // in `frame`, before the optional z rotation
  char axis;                 // 'x', 'y' or 'z'
  double radius_m, length_m;
  double yaw_rad;  // rotation about the frame's z (link7_sc is rotated pi/4)
  int inside;      // index of our capsule that must contain it
};

const std::vector<ReferenceCapsule>& references() {
  static const std::vector<ReferenceCapsule> refs = {
      {"link0", 0, {-0.075, 0, 0.06}, 'x', 0.06, 0.03, 0, 0},
      {"link1", 1, {0, 0, -0.1915}, 'z', 0.06, 0.283, 0, 0},
      {"link2", 2, {0, 0, 0}, 'z', 0.06, 0.12, 0, 0},
      {"link3", 3, {0, 0, -0.145}, 'z', 0.06, 0.15, 0, 1},
      {"link4", 4, {0, 0, 0}, 'z', 0.06, 0.12, 0, 1},
      {"link5a", 5, {0, 0, -0.26}, 'z', 0.06, 0.10, 0, 2},
      {"link5b", 5, {0, 0.08, -0.13}, 'z', 0.025, 0.14, 0, 2},
      {"link6", 6, {0, 0, -0.03}, 'z', 0.05, 0.08, 0, 2},
      {"link7a", 7, {0, 0, 0.01}, 'z', 0.04, 0.14, M_PI / 4, 3},
      {"link7b", 7, {0.06, 0, 0.082}, 'x', 0.03, 0.01, M_PI / 4, 3},
      {"hand_a", 9, {0, 0, 0.04}, 'y', 0.04, 0.10, 0, 3},
      {"hand_b", 9, {0, 0, 0.10}, 'y', 0.02, 0.10, 0, 3},
  };
  return refs;
}

Eigen::Isometry3d frame_pose(const LinkPoses& poses, int frame) {
  if (frame <= kNumJoints) return poses.X_BaseLink[frame];
  // The hand is mounted on the flange, turned by -pi/4 about z (franka_hand.xacro).
  const Eigen::Isometry3d X_FlangeHand(Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ()));
  return frame == 8 ? poses.X_BaseFlange : poses.X_BaseFlange * X_FlangeHand;
}

/// Largest margin violation (r_B + dist - r_A, > 0 means B pokes out of A) over a configuration.
double worst_excess(const Model& m, const Vector7d& q, std::string* which) {
  const LinkPoses poses = forward_kinematics(m, q);
  const RobotCapsules ours = robot_capsules(m, poses);
  double worst = -1.0;
  for (const ReferenceCapsule& r : references()) {
    const Eigen::Vector3d axis = r.axis == 'x'   ? Eigen::Vector3d::UnitX()
                                 : r.axis == 'y' ? Eigen::Vector3d::UnitY()
                                                 : Eigen::Vector3d::UnitZ();
    const Eigen::Isometry3d X = frame_pose(poses, r.frame) * Eigen::AngleAxisd(r.yaw_rad, Eigen::Vector3d::UnitZ());
    const Capsule& c = ours[r.inside];
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Vector3d end = X * (r.centre_m + sign * 0.5 * r.length_m * axis);
      const double excess = point_segment_distance(end, c.axis.a_m, c.axis.b_m) + r.radius_m - c.radius_m;
      if (excess > worst) {
        worst = excess;
        if (which) *which = r.what;
      }
    }
  }
  return worst;
}

TEST(RobotCapsules, EncloseTheRealRobotsCollisionGeometry) {
  std::mt19937_64 rng(41);
  std::vector<Vector7d> qs = {Vector7d::Zero(), panda().limits.q_min_rad, panda().limits.q_max_rad};
  for (int k = 0; k < 20000; ++k) qs.push_back(test::random_q(rng));
  for (const Vector7d& q : qs) {
    std::string which;
    const double excess = worst_excess(panda(), q, &which);
    ASSERT_LE(excess, 1e-12) << which << " leaves its capsule by " << excess << " m at q = " << q.transpose();
  }
}

TEST(RobotCapsules, AreTightWithinOneCentimetre) {
  // Each capsule's radius is needed somewhere: shrinking it by 1 cm must break enclosure.
  Model m = panda();
  std::mt19937_64 rng(42);
  for (int k = 0; k < kNumCapsules; ++k) {
    Model shrunk = m;
    shrunk.capsules[k].radius_m -= 0.01;
    bool broken = false;
    for (int trial = 0; trial < 2000 && !broken; ++trial) broken = worst_excess(shrunk, test::random_q(rng), nullptr) > 0.0;
    EXPECT_TRUE(broken) << "capsule " << m.capsules[k].name << " is larger than it needs to be";
  }
}

}  // namespace
}  // namespace dynzone::robot
