// The random task generator: reproducible from its seed, and every task it returns meets the
// paper's conditions when re-checked independently on a grid four times denser.
#include "safety/task_generator.hpp"

#include "robot/dynamics.hpp"
#include "robot/kinematics.hpp"
#include "robot/trajectory.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

namespace dynzone::safety {
namespace {

using robot::Vector7d;
using test::panda;

TEST(TaskGenerator, SameSeedSameTaskOtherSeedOtherTask) {
  const GeneratedTask a = generate_random_task(panda(), 5);
  const GeneratedTask b = generate_random_task(panda(), 5);
  const GeneratedTask c = generate_random_task(panda(), 6);
  ASSERT_EQ(a.waypoints.size(), 6u);
  for (size_t k = 0; k < a.waypoints.size(); ++k) EXPECT_EQ(a.waypoints[k], b.waypoints[k]);
  EXPECT_EQ(a.draws, b.draws);
  EXPECT_NE(a.waypoints[1], c.waypoints[1]);
}

TEST(TaskGenerator, TasksMeetEveryConditionOnADenserGrid) {
  const robot::Model& m = panda();
  int rejected = 0;
  for (std::uint64_t seed = 100; seed < 110; ++seed) {
    const GeneratedTask task = generate_random_task(m, seed);
    rejected += task.rejected.total();
    EXPECT_EQ(task.draws, task.rejected.total() + static_cast<int>(task.waypoints.size()));
    const robot::WaypointTrajectory trajectory(task.waypoints, task.t_wp_s);
    for (const robot::Quintic& segment : trajectory.segments()) {
      double v_ratio = 0.0;
      for (int k = 0; k <= 8000; ++k) {
        const robot::JointState s = segment.at(segment.duration_s() * k / 8000.0);
        ASSERT_TRUE(m.within_position_limits(s.q_rad)) << "seed " << seed;
        v_ratio = std::max(v_ratio, (s.qd_radps.cwiseAbs().array() / m.limits.qd_max_radps.array()).maxCoeff());
        EXPECT_TRUE((s.qdd_radps2.cwiseAbs().array() <= m.limits.qdd_max_radps2.array()).all());
        const Vector7d tau = robot::inverse_dynamics<double>(m, s.q_rad, s.qd_radps, s.qdd_radps2);
        // Between the generator's 1 ms grid points a torque can overshoot by a hair.
        EXPECT_TRUE((tau.cwiseAbs().array() <= 1.001 * m.limits.tau_max_Nm.array()).all()) << "seed " << seed;
        const robot::RobotCapsules caps = robot::robot_capsules(m, robot::forward_kinematics(m, s.q_rad));
        for (int c = 1; c < robot::kNumCapsules; ++c)
          EXPECT_GE(std::min(caps[c].axis.a_m.z(), caps[c].axis.b_m.z()) - caps[c].radius_m, -1e-4) << "seed " << seed;
      }
      // At least one joint reaches its velocity limit, none exceeds it.
      EXPECT_NEAR(v_ratio, 1.0, 1e-6) << "seed " << seed;
    }
  }
  EXPECT_GT(rejected, 0) << "the limits never bound: the checks would be untested";
}

TEST(TaskGenerator, ReportsWhyItGivesUp) {
  TaskGeneratorParams p;
  p.max_draws = 3;
  p.min_capsule_gap_m = 5.0;  // impossible: the capsules are never 5 m apart
  try {
    generate_random_task(panda(), 1, p);
    FAIL() << "expected the generator to give up";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no valid task after 3 draws"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("self-collision 3"), std::string::npos) << e.what();
  }
}

TEST(TaskGenerator, RejectsBadParameters) {
  const auto expect_invalid = [](TaskGeneratorParams p, const std::string& field) {
    try {
      p.validate();
      FAIL() << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  TaskGeneratorParams p;
  p.num_waypoints = 0;
  expect_invalid(p, "num_waypoints");
  p = {};
  p.t_wp_s = -2.0;
  expect_invalid(p, "t_wp_s");
  p = {};
  p.velocity_reach = 1.5;
  expect_invalid(p, "velocity_reach");
  p = {};
  p.grid_dt_s = 0.0;
  expect_invalid(p, "grid_dt_s");
}

TEST(TaskGenerator, PaperTable1FirstSegmentReachesTheVelocityLimit) {
  // Table 1's first segment moves joint 1 by 2.319 rad in 2 s: 15/8 * 2.319 / 2 = 2.174 rad/s, the
  // limit (2.175) to the table's three decimals — the paper's generator did what ours does.
  const double d = 2.788 - 0.469;
  EXPECT_NEAR(robot::kQuinticPeakVelocityFactor * d / 2.0, panda().limits.qd_max_radps[0], 2e-3);
}

}  // namespace
}  // namespace dynzone::safety
