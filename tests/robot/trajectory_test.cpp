// Quintics, the way-point task, restart and stop trajectories: boundary conditions, analytic
// derivatives against finite differences, and the closed-form peak factors against a dense scan.
#include "robot/trajectory.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace dynzone::robot {
namespace {

using test::panda;

JointState random_state(std::mt19937_64& rng) {
  JointState s;
  s.q_rad = test::random_q(rng);
  s.qd_radps = test::random_qd(rng);
  s.qdd_radps2 = test::random_qdd(rng);
  return s;
}

TEST(Quintic, MeetsItsBoundaryConditions) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 100; ++trial) {
    const JointState a = random_state(rng), b = random_state(rng);
    const double T = 0.05 + 2.0 * std::uniform_real_distribution<double>()(rng);
    const Quintic p(a, b, T);
    const JointState s0 = p.at(0.0), s1 = p.at(T);
    EXPECT_LT((s0.q_rad - a.q_rad).norm(), 1e-12);
    EXPECT_LT((s0.qd_radps - a.qd_radps).norm(), 1e-12);
    EXPECT_LT((s0.qdd_radps2 - a.qdd_radps2).norm(), 1e-12);
    EXPECT_LT((s1.q_rad - b.q_rad).norm(), 1e-9);
    EXPECT_LT((s1.qd_radps - b.qd_radps).norm(), 1e-8);
    EXPECT_LT((s1.qdd_radps2 - b.qdd_radps2).norm(), 1e-7);
  }
}

TEST(Quintic, DerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(32);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const Quintic p(random_state(rng), random_state(rng), 1.3);
    for (double t = 0.01; t < 1.29; t += 0.07) {
      const JointState s = p.at(t), sp = p.at(t + h), sm = p.at(t - h);
      EXPECT_LT((s.qd_radps - (sp.q_rad - sm.q_rad) / (2 * h)).norm(), 1e-6);
      EXPECT_LT((s.qdd_radps2 - (sp.qd_radps - sm.qd_radps) / (2 * h)).norm(), 1e-5);
      EXPECT_LT((p.jerk(t) - (sp.qdd_radps2 - sm.qdd_radps2) / (2 * h)).norm(), 1e-4);
    }
  }
}

TEST(Quintic, RejectsBadInput) {
  JointState a, b;
  EXPECT_THROW(Quintic(a, b, 0.0), std::invalid_argument);
  EXPECT_THROW(Quintic(a, b, -1.0), std::invalid_argument);
  b.q_rad[2] = std::nan("");
  EXPECT_THROW(Quintic(a, b, 1.0), std::invalid_argument);
}

TEST(Quintic, PeakFactorsMatchADenseScan) {
  JointState a, b;
  b.q_rad.setOnes();
  const double T = 2.0;
  const Quintic p(a, b, T);
  double v = 0, acc = 0, jerk = 0;
  for (int k = 0; k <= 200000; ++k) {
    const double t = T * k / 200000.0;
    const JointState s = p.at(t);
    v = std::max(v, std::abs(s.qd_radps[0]));
    acc = std::max(acc, std::abs(s.qdd_radps2[0]));
    jerk = std::max(jerk, std::abs(p.jerk(t)[0]));
  }
  EXPECT_NEAR(v, kQuinticPeakVelocityFactor / T, 1e-9);
  EXPECT_NEAR(acc, kQuinticPeakAccelerationFactor / (T * T), 1e-8);
  EXPECT_NEAR(jerk, kQuinticPeakJerkFactor / (T * T * T), 1e-9);
}

TEST(WaypointTrajectory, PassesThroughItsWayPointsAtRest) {
  std::mt19937_64 rng(33);
  std::vector<Vector7d> wp;
  for (int k = 0; k < 6; ++k) wp.push_back(test::random_q(rng));
  const WaypointTrajectory task(wp, 2.0);
  EXPECT_DOUBLE_EQ(task.duration_s(), 10.0);
  for (int k = 0; k < 6; ++k) {
    const JointState s = task.at(2.0 * k);
    EXPECT_LT((s.q_rad - wp[k]).norm(), 1e-9) << "way point " << k;
    EXPECT_LT(s.qd_radps.norm(), 1e-9);
    EXPECT_LT(s.qdd_radps2.norm(), 1e-8);
  }
  EXPECT_EQ(task.target_waypoint(0.0), 1);
  EXPECT_EQ(task.target_waypoint(3.9), 2);
  EXPECT_EQ(task.target_waypoint(99.0), 5);
  EXPECT_THROW(WaypointTrajectory({wp[0]}, 2.0), std::invalid_argument);
  EXPECT_THROW(WaypointTrajectory(wp, 0.0), std::invalid_argument);
}

// Issue #15: t_wp_s = 1e-300 made t / t_wp overflow the index cast (SIGSEGV in sim, replay, live).
TEST(WaypointTrajectory, RefusesImplausibleSegmentTimesAndClampsItsIndex) {
  std::vector<Vector7d> wp(3, Vector7d::Zero());
  wp[1][0] = 0.5;
  for (const double t_wp_s : {1e-300, 1e-4, 1e5, std::numeric_limits<double>::infinity(), std::nan("")}) {
    try {
      const WaypointTrajectory task(wp, t_wp_s);
      ADD_FAILURE() << "t_wp_s = " << t_wp_s << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("t_wp_s = "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("must lie in [0.001, 86400] s"), std::string::npos) << e.what();
    }
  }
  const WaypointTrajectory task(wp, WaypointTrajectory::kMinSegmentTime_s);
  for (const double t_s : {-1e300, 0.0, 1e300, std::numeric_limits<double>::infinity(), std::nan("")}) {
    const int k = task.target_waypoint(t_s);
    EXPECT_TRUE(k == 1 || k == 2) << t_s;
    if (!std::isnan(t_s)) {
      EXPECT_TRUE(task.at(t_s).q_rad.allFinite()) << t_s;
    }
  }
  EXPECT_EQ(task.target_waypoint(1e300), 2);
  std::vector<Vector7d> many(static_cast<size_t>(WaypointTrajectory::kMaxWaypoints) + 2, Vector7d::Zero());
  EXPECT_THROW(WaypointTrajectory(many, 2.0), std::invalid_argument);
}

TEST(RestartTrajectory, BringsOneJointExactlyToItsBindingLimit) {
  std::mt19937_64 rng(34);
  const Model& m = panda();
  for (int trial = 0; trial < 200; ++trial) {
    const Vector7d from = test::random_q(rng);
    // Small moves are acceleration-bound, large ones velocity-bound: draw both.
    const Vector7d to = from + (trial % 2 ? 0.02 : 1.0) * (test::random_q(rng) - from);
    const Quintic r = restart_trajectory(m, from, to);
    double v_ratio = 0, a_ratio = 0;
    for (int k = 0; k <= 4000; ++k) {
      const JointState s = r.at(r.duration_s() * k / 4000.0);
      v_ratio = std::max(v_ratio, (s.qd_radps.cwiseAbs().array() / m.limits.qd_max_radps.array()).maxCoeff());
      a_ratio = std::max(a_ratio, (s.qdd_radps2.cwiseAbs().array() / m.limits.qdd_max_radps2.array()).maxCoeff());
    }
    EXPECT_LE(v_ratio, 1.0 + 1e-9);
    EXPECT_LE(a_ratio, 1.0 + 1e-6);
    EXPECT_NEAR(std::max(v_ratio, a_ratio), 1.0, 1e-5) << "trial " << trial;  // the binding limit is reached
    EXPECT_LT((r.at(r.duration_s()).q_rad - to).norm(), 1e-9);
  }
}

TEST(StopTrajectory, ComesToRestWithTheChosenEndPosition) {
  std::mt19937_64 rng(35);
  for (int trial = 0; trial < 100; ++trial) {
    const JointState s = random_state(rng);
    const double ts = 0.1 + 0.3 * std::uniform_real_distribution<double>()(rng);
    for (StopEnd rule : {StopEnd::kMinimumJerk, StopEnd::kInitial}) {
      const Quintic stop = stop_trajectory(s, ts, rule);
      const JointState end = stop.at(ts);
      EXPECT_LT(end.qd_radps.norm(), 1e-9);
      EXPECT_LT(end.qdd_radps2.norm(), 1e-8);
      const Vector7d expected = rule == StopEnd::kInitial ? s.q_rad : Vector7d(s.q_rad + s.qd_radps * ts / 2 + s.qdd_radps2 * ts * ts / 12);
      EXPECT_LT((end.q_rad - expected).norm(), 1e-9);
    }
  }
}

TEST(StopTrajectory, MinimumJerkEndHasNoFifthOrderTermAndDeceleratesMonotonically) {
  // From zero initial acceleration the velocity of each joint decays monotonically to zero, with
  // the peak deceleration 1.5 qd_i / t_s at mid-stop (design brief).
  std::mt19937_64 rng(36);
  for (int trial = 0; trial < 100; ++trial) {
    JointState s;
    s.q_rad = test::random_q(rng);
    s.qd_radps = test::random_qd(rng);
    const double ts = 0.2;
    const Quintic stop = stop_trajectory(s, ts);
    Vector7d previous = s.qd_radps.cwiseAbs();
    for (int k = 1; k <= 1000; ++k) {
      const JointState x = stop.at(ts * k / 1000.0);
      EXPECT_TRUE((x.qd_radps.cwiseAbs().array() <= previous.array() + 1e-12).all());
      previous = x.qd_radps.cwiseAbs();
    }
    EXPECT_LT((stop.at(ts / 2).qdd_radps2 + 1.5 * s.qd_radps / ts).norm(), 1e-9);
    // No t^5 term: the jerk is linear in t.
    EXPECT_LT((stop.jerk(0.0) + stop.jerk(ts) - 2.0 * stop.jerk(ts / 2)).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace dynzone::robot
