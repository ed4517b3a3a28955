// The simulated human against the paper's §4.3 specification, with the expected values computed
// here from the spec's numbers (4.00 m x 2 x 0.855 m, 10 s per lap, 1.6 m/s peak, pi/2 per corner)
// and [pheasant] (docs/references.md), not read from the implementation: the corners and their times, the
// trapezoidal speed (finite differences of the position), the heading, the capsule dimensions,
// no capsule point faster than v_h (finite differences of every capsule end point over three
// laps), and where the human enters the workspace.
#include "sim/simulated_human.hpp"

#include "session/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace dynzone::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRws = 0.855, kL = 4.0, kW = 2 * kRws, kLap = 10.0, kV = 1.6;
// t_a from the lap: 2 (L + W) = v (lap - 4 t_a).
const double kTa = (kLap - 2 * (kL + kW) / kV) / 4;
const double kTshort = kW / kV + kTa, kTlong = kL / kV + kTa;

Eigen::Vector2d position(const SimulatedHuman& h, double t) { return h.pose(t).p_Base_m; }

TEST(SimulatedHuman, WalksTheRectangleInTheLapTime) {
  const SimulatedHuman h{HumanParams{}};
  EXPECT_NEAR(h.accel_time_s(), 0.715625, 1e-12);
  EXPECT_NEAR(kTa, 0.715625, 1e-12);
  // Corners (default placement: the reach circle touches the near short side and both long sides).
  const double times[5] = {0.0, kTshort, kTshort + kTlong, 2 * kTshort + kTlong, kLap};
  const Eigen::Vector2d corners[5] = {{kL - kRws, -kRws}, {kL - kRws, kRws}, {-kRws, kRws}, {-kRws, -kRws}, {kL - kRws, -kRws}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_LT((position(h, times[i]) - corners[i]).norm(), 1e-12) << "corner " << i;
    EXPECT_NEAR(h.pose(times[i]).speed_mps, 0.0, 1e-12) << "corner " << i;
  }
  // Periodic, and lap length = perimeter (sum of the steps of a fine walk).
  double walked = 0.0;
  for (int k = 0; k < 100000; ++k) walked += (position(h, (k + 1) * 1e-4) - position(h, k * 1e-4)).norm();
  EXPECT_NEAR(walked, 2 * (kL + kW), 1e-6);
  for (double t : {0.3, 2.7, 6.1, 9.9}) EXPECT_LT((position(h, t + 3 * kLap) - position(h, t)).norm(), 1e-9);
}

TEST(SimulatedHuman, SpeedFollowsFourTrapezoids) {
  const SimulatedHuman h{HumanParams{}};
  const double a = kV / kTa;
  const double starts[4] = {0.0, kTshort, kTshort + kTlong, 2 * kTshort + kTlong};
  const double durations[4] = {kTshort, kTlong, kTshort, kTlong};
  double peak = 0.0;
  for (double t = 0.0005; t < kLap; t += 0.001) {
    int side = 3;
    while (t < starts[side]) --side;
    const double local = t - starts[side];
    const double expected = std::min({a * local, kV, a * (durations[side] - local)});
    const double h_s = 1e-6;
    const double measured = (position(h, t + h_s) - position(h, t - h_s)).norm() / (2 * h_s);
    ASSERT_NEAR(measured, expected, 1e-6) << "t = " << t;
    EXPECT_NEAR(h.pose(t).speed_mps, expected, 1e-9);
    peak = std::max(peak, measured);
  }
  EXPECT_NEAR(peak, kV, 1e-6);
}

TEST(SimulatedHuman, TurnsHalfPiAtEachCorner) {
  const SimulatedHuman h{HumanParams{}};
  const double starts[4] = {0.0, kTshort, kTshort + kTlong, 2 * kTshort + kTlong};
  const double durations[4] = {kTshort, kTlong, kTshort, kTlong};
  for (int lap = 0; lap < 2; ++lap)
    for (int side = 0; side < 4; ++side) {
      const double mid = lap * kLap + starts[side] + durations[side] / 2;
      // At cruise the human faces where it walks.
      const Eigen::Vector2d v = position(h, mid + 1e-6) - position(h, mid - 1e-6);
      const double heading = h.pose(mid).heading_rad;
      EXPECT_NEAR(std::cos(heading), v.normalized().x(), 1e-9);
      EXPECT_NEAR(std::sin(heading), v.normalized().y(), 1e-9);
      // pi/2 more than on the previous side, unwrapped; half way through the turn at the corner.
      EXPECT_NEAR(heading, kPi / 2 * (1 + side + 4 * lap), 1e-9);
      EXPECT_NEAR(h.pose(lap * kLap + starts[side]).heading_rad, kPi / 2 * (0.5 + side + 4 * lap), 1e-9);
    }
}

TEST(SimulatedHuman, CapsulesHaveTheTabulatedDimensions) {
  HumanParams p;
  p.arms.posture = {};  // arms hanging straight down
  const SimulatedHuman h(p);
  const HumanCapsules c = h.capsules(3.0);  // on a long side, cruising in -x
  ASSERT_EQ(c.count, 6);
  auto length = [&](int i) { return (c.capsules[i].axis.b_m - c.capsules[i].axis.a_m).norm(); };
  // [pheasant], 95th percentile men, mm.
  EXPECT_DOUBLE_EQ(c.capsules[kChest].radius_m, 0.510 / 2);
  EXPECT_NEAR(c.capsules[kChest].axis.a_m.z(), 0.255, 1e-12);                              // its cap stands on the floor
  EXPECT_NEAR(c.capsules[kHead].axis.b_m.z() + c.capsules[kHead].radius_m, 1.855, 1e-12);  // stature
  EXPECT_DOUBLE_EQ(c.capsules[kHead].radius_m, (0.165 + 0.035) / 2);
  for (int arm : {kLeftUpperArm, kRightUpperArm}) EXPECT_NEAR(length(arm), 0.395, 1e-12);
  for (int arm : {kLeftForearm, kRightForearm}) {
    EXPECT_NEAR(length(arm), 0.510, 1e-12);
    EXPECT_DOUBLE_EQ(c.capsules[arm].radius_m, 0.095 / 2);
  }
  EXPECT_NEAR((c.capsules[kLeftUpperArm].axis.a_m - c.capsules[kRightUpperArm].axis.a_m).norm(), 0.430, 1e-12);
  // Hanging arms: the fingertips straight below the shoulders; the left arm is on the left.
  const Eigen::Vector3d tip = c.capsules[kLeftForearm].axis.b_m, shoulder = c.capsules[kLeftUpperArm].axis.a_m;
  EXPECT_NEAR((tip - shoulder).head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(shoulder.z() - tip.z(), 0.905, 1e-12);
  const Eigen::Vector2d to_left(0, -1);  // walking -x at y = +r_ws
  EXPECT_NEAR((shoulder.head<2>() - position(h, 3.0)).dot(to_left), 0.215, 1e-12);
}

TEST(SimulatedHuman, ArmJointsMoveTheArmAsDocumented) {
  HumanPose pose;                             // at the origin, facing +x
  pose.left = {kPi / 2, 0.0, 0.0, 0.0};       // left arm raised forward, horizontal
  pose.right = {0.0, kPi / 2, 0.0, kPi / 2};  // right arm raised sideways, forearm bent forward
  const HumanBody body;
  const HumanCapsules c = SimulatedHuman::capsules(body, pose);
  const Eigen::Vector3d ls = c.capsules[kLeftUpperArm].axis.a_m, lt = c.capsules[kLeftForearm].axis.b_m;
  EXPECT_LT((lt - ls - Eigen::Vector3d(0.905, 0, 0)).norm(), 1e-12);
  const Eigen::Vector3d rs = c.capsules[kRightUpperArm].axis.a_m, re = c.capsules[kRightUpperArm].axis.b_m;
  EXPECT_LT((re - rs - Eigen::Vector3d(0, -0.395, 0)).norm(), 1e-12);
  // Elbow flexion bends the forearm forward (+x) relative to the upper arm.
  const Eigen::Vector3d rt = c.capsules[kRightForearm].axis.b_m;
  EXPECT_LT((rt - re - Eigen::Vector3d(0.510, 0, 0)).norm(), 1e-12);
  // Humeral rotation turns a flexed forearm toward the body's midline.
  pose.left = {0.0, 0.0, kPi / 2, kPi / 2};
  const HumanCapsules r = SimulatedHuman::capsules(body, pose);
  const Eigen::Vector3d d = r.capsules[kLeftForearm].axis.b_m - r.capsules[kLeftForearm].axis.a_m;
  EXPECT_LT((d - Eigen::Vector3d(0, -0.510, 0)).norm(), 1e-12);
}

double max_end_point_speed(const SimulatedHuman& h, double t_end, double step) {
  double worst = 0.0;
  const double dt = 1e-6;
  for (double t = 0.0; t < t_end; t += step) {
    const HumanCapsules a = h.capsules(t - dt), b = h.capsules(t + dt);
    for (int c = 0; c < 6; ++c) {
      worst = std::max(worst, (b.capsules[c].axis.a_m - a.capsules[c].axis.a_m).norm() / (2 * dt));
      worst = std::max(worst, (b.capsules[c].axis.b_m - a.capsules[c].axis.b_m).norm() / (2 * dt));
    }
  }
  return worst;
}

TEST(SimulatedHuman, NoPointMovesFasterThanVh) {
  const SimulatedHuman h{HumanParams{}};
  const double measured = max_end_point_speed(h, 3 * kLap, 2.5e-4);
  EXPECT_LE(measured, kV + 1e-6);
  EXPECT_GE(measured, kV - 1e-6) << "the chest reaches v_h at cruise";
  EXPECT_NEAR(h.max_point_speed_mps(), measured, 1e-4);
}

TEST(SimulatedHuman, ASwingIsMeasuredAndFadesOutAtCruise) {
  HumanParams p;
  p.arms.swing_amplitude = {0.1, 0.0, 0.0, 0.1};
  const SimulatedHuman h(p);
  EXPECT_GT(h.max_point_speed_mps(), kV + 0.05) << "the swing adds to the turn at the corners";
  EXPECT_NEAR(h.max_point_speed_mps(), max_end_point_speed(h, kLap, 2.5e-4), 1e-3);
  // At cruise the arms hold the posture.
  const HumanPose cruise = h.pose(3.0);
  EXPECT_DOUBLE_EQ(cruise.left.flexion_rad, p.arms.posture.flexion_rad);
  EXPECT_DOUBLE_EQ(cruise.right.elbow_rad, p.arms.posture.elbow_rad);
}

TEST(SimulatedHuman, EntersTheWorkspaceOnTheThreeNearSidesOnly) {
  const SimulatedHuman h{HumanParams{}};
  const double starts[4] = {0.0, kTshort, kTshort + kTlong, 2 * kTshort + kTlong};
  const double durations[4] = {kTshort, kTlong, kTshort, kTlong};
  for (int side = 0; side < 4; ++side) {
    bool entered = false;
    for (double t = starts[side]; t < starts[side] + durations[side]; t += 0.01)
      entered = entered || session::human_in_workspace(h.capsules(t), kRws);
    EXPECT_EQ(entered, side != 0) << "side " << side;
  }
  // Tangent to the reach circle: where a long side passes the base the chest is r_ws away.
  const double t_pass = starts[1] + kTa + (kL - kRws - kV * kTa / 2) / kV;  // x = 0 on side 1
  EXPECT_NEAR(position(h, t_pass).x(), 0.0, 1e-9);
  EXPECT_NEAR(position(h, t_pass).norm(), kRws, 1e-9);
}

TEST(SimulatedHuman, RejectsBadParameters) {
  HumanParams p;
  p.path.lap_time_s = 5.0;
  try {
    SimulatedHuman h(p);
    ADD_FAILURE() << "a lap too short for the perimeter was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("path.lap_time_s = 5 is too short"), std::string::npos) << e.what();
  }
  p = {};
  p.body.forearm_radius_m = -0.01;
  EXPECT_THROW(SimulatedHuman{p}, std::invalid_argument);
  p = {};
  p.path.width_m = 0.5;  // a trapezoid reaching 1.6 m/s needs 1.1 m
  EXPECT_THROW(SimulatedHuman{p}, std::invalid_argument);
  p = {};
  p.arms.swing_period_s = 0.0;
  EXPECT_THROW(SimulatedHuman{p}, std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::sim
