// The metrics on hand-made time series whose answers are known by construction; the running
// accumulator against the batch computation (tests/session/batch_metrics.hpp) on seeded random
// series with stops, restarts, contacts, late cycles and every way to end; the workspace and
// distance helpers on hand-placed capsules; and metrics.json's round trip.
#include "session/metrics.hpp"

#include "tests/session/batch_metrics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace dynzone::session {
namespace {

using robot::Vector7d;
constexpr double kDt = 1e-3, kTr = 5e-3;

bool in(double t, double a, double b) { return t >= a - 1e-9 && t < b - 1e-9; }

/// 10 s at 1 ms: the robot idle (|qd| < 1e-3) on [0, 1), [4, 5) and [5.5, 6), moving otherwise;
/// the human in the workspace on [3, 7); a stop engaged at t0 = 3.995 (braking [4.0, 4.1),
/// standstill [4.1, 6.0)) and a restart at 6.0; contacts (distance < 0) on [2.0, 2.1) moving,
/// [5.0, 5.5) at standstill but settling at |qd| = 0.01 sqrt(7), [8.0, 8.05) and [8.1, 8.2)
/// moving; a tracking error of 1e-4 rad on joint 1 throughout; the stop time 0.1 s in the first
/// half of the cycles and 0.3 s in the second; zone k's radius 0.1 k; way point 2 targeted from
/// 2.0 s on.
TimeSeries handmade() {
  TimeSeries s;
  s.dt_s = kDt;
  s.t_reaction_s = kTr;
  s.t_end_s = 10.0;
  s.finished = true;
  for (int k = 0; k < 10000; ++k) {
    ControlSample c;
    c.t_s = k * kDt;
    const bool idle = in(c.t_s, 0, 1) || in(c.t_s, 4, 6);
    c.qd_radps = idle ? Vector7d::Constant(1e-4) : Vector7d::Constant(0.3);
    if (in(c.t_s, 5.0, 5.5)) c.qd_radps = Vector7d::Constant(0.01);
    c.q_ref_rad = Vector7d::Constant(0.5);
    c.q_rad = c.q_ref_rad;
    c.q_rad[0] += 1e-4;
    c.human_in_workspace = in(c.t_s, 3, 7);
    const bool contact = in(c.t_s, 2.0, 2.1) || in(c.t_s, 5.0, 5.5) || in(c.t_s, 8.0, 8.05) || in(c.t_s, 8.1, 8.2);
    c.min_distance_m = contact ? -0.01 : 1.0;
    if (in(c.t_s, 8.12, 8.121)) c.min_distance_m = -0.02;
    c.tau_Nm = Vector7d::Constant(5.0);
    if (in(c.t_s, 4.05, 4.051)) c.tau_Nm << 10, 20, 30, 40, 5, 6, 7;
    if (in(c.t_s, 4.15, 4.151)) c.tau_Nm = Vector7d::Constant(500.0);  // stopped, no longer braking
    c.tau_clamped = in(c.t_s, 7.0, 7.003);
    c.human_too_fast = in(c.t_s, 7.9, 8.05);  // a person measured at 2 m/s just before the contact at 8.0
    c.human_speed_mps = in(c.t_s, 7.9, 7.95) ? 2.0 : 1.0;
    s.control.push_back(c);
  }
  for (int k = 0; k <= 2000; ++k) {
    CycleSample c;
    c.t_s = k * kTr;
    c.t_stop_s = k < 1000 ? 0.1 : 0.3;
    for (int z = 0; z < 4; ++z) c.r_sz_m[z] = 0.1 * (z + 1);
    c.target_waypoint = c.t_s < 2.0 - 1e-9 ? 1 : 2;
    c.stop_engaged = k == 799;  // t0 = 3.995
    c.stop_start_s = 4.0;       // the stop the previous cycle sized: 0.1 s from t0 + t_r
    c.stop_duration_s = 0.1;
    if (k == 799) c.t_stop_s = 0.1;
    c.late_s = k % 50 == 0 ? 0.004 : 0.0;
    c.restart_engaged = k == 1200;  // t0 = 6.0
    c.state = k == 2000 ? safety::SupervisorState::kFinished : safety::SupervisorState::kTracking;
    s.cycles.push_back(c);
  }
  return s;
}

TEST(Metrics, HandMadeSeriesGivesTheKnownAnswers) {
  const SessionMetrics m = compute_metrics(handmade(), MetricsParams{});
  EXPECT_TRUE(m.finished);
  EXPECT_DOUBLE_EQ(m.t_time_s, 10.0);
  EXPECT_NEAR(m.r_idle_pct, 25.0, 1e-9);    // 2.5 s of 10
  EXPECT_NEAR(m.c_act_ws_pct, 62.5, 1e-9);  // active on [3, 4), [5, 5.5) and [6, 7) of [3, 7)
  EXPECT_NEAR(m.human_in_workspace_s, 4.0, 1e-9);
  EXPECT_EQ(m.r_stops, 1);
  EXPECT_NEAR(m.t_stop_rms_s, std::sqrt((0.1 * 0.1 + 0.3 * 0.3) / 2.0), 1e-12);
  for (int z = 0; z < 4; ++z) EXPECT_NEAR(m.r_sz_rms_m[z], 0.1 * (z + 1), 1e-12);
  const Vector7d tau = (Vector7d() << 10, 20, 30, 40, 5, 6, 7).finished();
  EXPECT_EQ(m.tau_stop_max_Nm, tau);
  EXPECT_DOUBLE_EQ(m.min_distance_m, -0.02);
  EXPECT_EQ(m.contacts_while_moving, 2);  // [2.0, 2.1), [8.1, 8.2); not at standstill
  EXPECT_EQ(m.contacts_fast_human, 1);    // [8.0, 8.05): within a second of a person faster than v_h
  EXPECT_EQ(m.human_too_fast_events, 1);
  EXPECT_DOUBLE_EQ(m.human_fastest_mps, 2.0);
  EXPECT_EQ(m.stops_for_person, 1);
  EXPECT_EQ(m.stops_for_input + m.stops_for_deadline, 0);
  EXPECT_NEAR(m.stops_per_min, 6.0, 1e-12);  // 1 stop in 10 s
  EXPECT_DOUBLE_EQ(m.late_p50_ms, 0.0);      // 40 of the 2000 cycles before T-TIME started 4 ms late
  EXPECT_DOUBLE_EQ(m.late_p99_ms, 4.0);
  EXPECT_DOUBLE_EQ(m.late_max_ms, 4.0);
  EXPECT_EQ(m.contacts_above_idle_speed, 4);  // and the settling one
  EXPECT_NEAR(m.contact_qd_max_radps, 0.3 * std::sqrt(7.0), 1e-12);
  EXPECT_NEAR(m.tracking_rms_rad, std::sqrt(1e-8 / 7.0), 1e-15);
  EXPECT_NEAR(m.tracking_max_rad, 1e-4, 1e-15);
  EXPECT_EQ(m.tau_clamped_steps, 3);
  ASSERT_EQ(m.waypoint_times_s.size(), 2u);
  EXPECT_NEAR(m.waypoint_times_s[0], 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.waypoint_times_s[1], 10.0);
}

TEST(Metrics, StopPeriodsAndBrakingIntervals) {
  const TimeSeries s = handmade();
  const std::vector<Interval> brake = braking_intervals(s), stops = stop_periods(s), still = standstill_intervals(s);
  ASSERT_EQ(brake.size(), 1u);
  EXPECT_NEAR(brake[0].begin_s, 4.0, 1e-12);
  EXPECT_NEAR(brake[0].end_s, 4.1, 1e-12);  // the engaged stop's duration, 0.1 s
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_NEAR(stops[0].begin_s, 4.0, 1e-12);
  EXPECT_NEAR(stops[0].end_s, 6.0, 1e-12);
  ASSERT_EQ(still.size(), 1u);
  EXPECT_NEAR(still[0].begin_s, 4.1, 1e-12);
  EXPECT_NEAR(still[0].end_s, 6.0, 1e-12);
  // The engaging cycle's own zones may be sized for another stop time: it does not matter.
  TimeSeries other = s;
  other.cycles[799].t_stop_s = 0.4;
  EXPECT_NEAR(braking_intervals(other)[0].end_s, 4.1, 1e-12);
}

TEST(Metrics, LatenessPercentilesAreTheSortedOnesTo10MicrosecondsAndTheMaximumIsExact) {
  // Lateness of any value (a real-time thread's), against the k-th smallest by sorting; then with
  // more than 1 % of the cycles beyond the histogram's 1 s, where p99 is the maximum.
  std::mt19937 rng(7);
  std::exponential_distribution<double> late(1.0 / 0.002);  // mean 2 ms
  for (const double beyond_share : {0.0, 0.02}) {
    TimeSeries s = handmade();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (CycleSample& c : s.cycles) c.late_s = u(rng) < beyond_share ? 1.5 + u(rng) : late(rng);
    const SessionMetrics m = compute_metrics(s, MetricsParams{});
    std::vector<double> sorted;
    for (const CycleSample& c : s.cycles)
      if (c.t_s < s.t_end_s) sorted.push_back(1e3 * c.late_s);  // a finished task: not the final cycle's
    std::sort(sorted.begin(), sorted.end());
    const auto kth = [&](double p) { return sorted[static_cast<size_t>(std::floor(p * static_cast<double>(sorted.size() - 1)))]; };
    EXPECT_EQ(m.late_max_ms, sorted.back());
    EXPECT_NEAR(m.late_p50_ms, kth(0.5), 0.005 + 1e-12) << "beyond " << beyond_share;
    if (beyond_share == 0.0)
      EXPECT_NEAR(m.late_p99_ms, kth(0.99), 0.005 + 1e-12);
    else
      EXPECT_EQ(m.late_p99_ms, sorted.back()) << "a percentile beyond 1 s is reported as the maximum";
  }
}

TEST(Metrics, UndefinedValuesAreNaN) {
  TimeSeries s = handmade();
  for (ControlSample& c : s.control) c.human_in_workspace = false;
  for (CycleSample& c : s.cycles) c.stop_engaged = c.restart_engaged = false;
  s.finished = false;
  s.end_reason = EndReason::kTimeLimit;
  const SessionMetrics m = compute_metrics(s, MetricsParams{});
  EXPECT_TRUE(std::isnan(m.c_act_ws_pct));
  EXPECT_TRUE(m.tau_stop_max_Nm.array().isNaN().all());
  EXPECT_EQ(m.r_stops, 0);
  EXPECT_EQ(m.contacts_while_moving + m.contacts_fast_human, 4) << "without a stop there is no standstill";
  EXPECT_FALSE(m.finished);
  EXPECT_EQ(m.waypoint_times_s.size(), 1u) << "an unfinished run has no final arrival";
  EXPECT_THROW(compute_metrics(TimeSeries{}, MetricsParams{}), std::invalid_argument);
}

/// A random session as a session produces it: cycles every t_r (some late, running after the
/// samples of their lateness), a stop engaged now and then (braking from the next cycle for a
/// random duration, then standstill until a restart some cycles later), contacts, people too
/// fast, the human in and out of the workspace, and an end by finishing, the time limit or a
/// robot fault between cycles. Returns the series and feeds `a` in the session's order.
TimeSeries random_session(std::uint32_t seed, MetricsAccumulator& a) {
  std::mt19937 rng(seed);
  auto chance = [&](double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng) < p; };
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  TimeSeries s;
  s.dt_s = kDt;
  s.t_reaction_s = kTr;
  const int steps = 2000 + static_cast<int>(rng() % 3000);
  const int end_kind = static_cast<int>(rng() % 3);  // 0 finished, 1 time limit, 2 robot fault
  const int fault_step = steps - 1 - static_cast<int>(rng() % 4);
  int late_steps = 0, still_until = -1, next_restart = -1;
  bool stopped = false, contact = false, in_ws = false, fast = false;
  double speed = 0.3;
  int target = 1;
  int k = 0;
  for (long n = 0;; ++n) {
    const int due = static_cast<int>(n * 5);
    if (end_kind == 2 && due > fault_step) break;
    if (late_steps == 0 && chance(0.01)) late_steps = 1 + static_cast<int>(rng() % 15);  // this cycle runs late
    const int runs_at = std::max(due + late_steps, k);
    late_steps = std::max(0, late_steps - 5);
    const bool last = end_kind != 2 && due >= steps;
    for (; k < runs_at && !(end_kind == 2 && k >= fault_step); ++k) {  // the samples until the cycle runs
      ControlSample c;
      c.t_s = k * kDt;
      if (chance(0.01)) speed = chance(0.3) ? 1e-4 : uniform(0.0, 0.5);
      c.qd_radps = Vector7d::Constant(speed / std::sqrt(7.0));
      c.q_ref_rad = Vector7d::Constant(0.5);
      c.q_rad = c.q_ref_rad + Vector7d::Constant(uniform(-1e-3, 1e-3));
      if (chance(0.005)) in_ws = !in_ws;
      c.human_in_workspace = in_ws;
      if (chance(0.01)) contact = !contact;
      c.min_distance_m = contact ? -uniform(0.0, 0.05) : uniform(0.0, 1.0);
      if (chance(0.002)) fast = !fast;
      c.human_too_fast = fast;
      c.human_speed_mps = fast ? uniform(1.6, 2.5) : uniform(0.0, 1.6);
      c.tau_Nm = Vector7d::NullaryExpr([&] { return uniform(-80.0, 80.0); });
      c.tracking_error_m = uniform(0.0, 1e-3);
      c.tau_clamped = chance(0.001);
      s.control.push_back(c);
      a.add_sample(c);
    }
    if (end_kind == 2 && k >= fault_step) break;
    CycleSample c;
    c.t_s = due * kDt;
    c.late_s = (runs_at - due) * kDt;
    c.t_stop_s = uniform(0.05, 0.4);
    for (int z = 0; z < 4; ++z) c.r_sz_m[z] = uniform(0.05, 0.6);
    if (chance(0.01)) ++target;
    c.target_waypoint = target;
    c.status = chance(0.02) ? safety::CycleStatus::kHumanStale : safety::CycleStatus::kOk;
    if (chance(0.01)) c.status = safety::CycleStatus::kDeadlineMissed;
    if (!stopped && chance(0.02)) {
      stopped = true;
      c.stop_engaged = true;
      c.stop_start_s = c.t_s + kTr;
      c.stop_duration_s = chance(0.1) ? 0.0 : uniform(0.05, 0.3);
      still_until = static_cast<int>(std::ceil((c.stop_start_s + c.stop_duration_s) / kDt));
      next_restart = still_until + static_cast<int>(rng() % 800);
    } else if (stopped && due >= next_restart) {
      stopped = false;
      c.restart_engaged = true;
    }
    c.state = last && end_kind == 0 ? safety::SupervisorState::kFinished : safety::SupervisorState::kTracking;
    s.cycles.push_back(c);
    a.add_cycle(c);
    if (last) {
      s.t_end_s = c.t_s;
      s.end_reason = end_kind == 0 ? EndReason::kFinished : EndReason::kTimeLimit;
      s.finished = end_kind == 0;
      return s;
    }
  }
  s.t_end_s = k * kDt;
  s.end_reason = EndReason::kRobotFault;
  s.finished = false;
  return s;
}

TEST(Metrics, TheRunningAccumulatorEqualsTheBatchComputationOnRandomSessions) {
  int with_stops = 0, with_contacts = 0, with_late = 0, ends[3] = {0, 0, 0};
  for (std::uint32_t seed = 1; seed <= 300; ++seed) {
    MetricsAccumulator a(MetricsParams{}, kDt);
    a.reserve(5, 8);
    const TimeSeries s = random_session(seed, a);
    const SessionMetrics batch = oracle::batch_metrics(s, MetricsParams{});
    const SessionMetrics running = a.finish(s.t_end_s, s.end_reason);
    ASSERT_EQ(metrics_to_json(RunInfo{}, running), metrics_to_json(RunInfo{}, batch)) << "seed " << seed;
    // The whole series through compute_metrics (its own interleaving) gives the same.
    ASSERT_EQ(metrics_to_json(RunInfo{}, compute_metrics(s, MetricsParams{})), metrics_to_json(RunInfo{}, batch)) << "seed " << seed;
    // finish() leaves the running figures as they were: a second call gives the same.
    ASSERT_EQ(metrics_to_json(RunInfo{}, a.finish(s.t_end_s, s.end_reason)), metrics_to_json(RunInfo{}, batch)) << "seed " << seed;
    with_stops += batch.r_stops > 0;
    with_contacts += batch.contacts_while_moving > 0 && batch.r_stops > 0;
    with_late += batch.late_max_ms > 0.0;
    ++ends[s.end_reason == EndReason::kFinished ? 0 : s.end_reason == EndReason::kTimeLimit ? 1 : 2];
  }
  // The sessions cover what the comparison is for.
  EXPECT_GT(with_stops, 200);
  EXPECT_GT(with_contacts, 100);
  EXPECT_GT(with_late, 200);
  for (const int n : ends) EXPECT_GT(n, 50);
}

TEST(Metrics, TheRunningFiguresAreThoseOfTheSessionSoFar) {
  const TimeSeries s = handmade();
  MetricsAccumulator a(MetricsParams{}, kDt);
  std::size_t next = 0;
  for (const CycleSample& c : s.cycles) {
    for (; next < s.control.size() && s.control[next].t_s < c.t_s; ++next) a.add_sample(s.control[next]);
    a.add_cycle(c);
    if (c.t_s == 5.0) break;  // 1001 cycles, the samples before 5.0 s
  }
  EXPECT_EQ(a.cycles(), 1001);
  EXPECT_EQ(a.stops(), 1);
  EXPECT_NEAR(a.r_idle_pct(), 100.0 * 2000 / 5000, 1e-9);  // idle on [0, 1) and [4, 5)
  EXPECT_NEAR(a.c_act_ws_pct(), 50.0, 1e-9);               // in the workspace from 3 s, idle from 4 s
  EXPECT_NEAR(a.t_stop_rms_s(), 0.1, 1e-12);               // the cycles before the newest, 0.3 s from cycle 1000 on
  EXPECT_NEAR(a.late_max_s(), 0.004, 1e-15);
  EXPECT_TRUE(std::isnan(MetricsAccumulator(MetricsParams{}, kDt).c_act_ws_pct()));
  EXPECT_THROW(MetricsAccumulator(MetricsParams{}, kDt).finish(1.0, EndReason::kFinished), std::invalid_argument);
  EXPECT_THROW(MetricsAccumulator(MetricsParams{}, 0.0), std::invalid_argument);
}

HumanCapsules one_capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  HumanCapsules h;
  h.count = 1;
  h.capsules[0] = Capsule{Segment{a, b}, r};
  return h;
}

TEST(Metrics, WorkspaceIsTheReachCylinder) {
  const double r_ws = 0.855, r = 0.25;
  // A standing person due -y of the base: in when its surface crosses the cylinder.
  const double edge = r_ws + r;
  EXPECT_TRUE(human_in_workspace(one_capsule({0, -(edge - 1e-9), 0.25}, {0, -(edge - 1e-9), 1.5}, r), r_ws));
  EXPECT_FALSE(human_in_workspace(one_capsule({0, -(edge + 1e-9), 0.25}, {0, -(edge + 1e-9), 1.5}, r), r_ws));
  // Diagonal placement: the horizontal distance counts, not the height.
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 1, 0).normalized();
  EXPECT_TRUE(human_in_workspace(one_capsule(dir * (edge - 1e-6) + Eigen::Vector3d(0, 0, 3.0), dir * 3.0, r), r_ws));
  // An arm reaching horizontally over the robot at 2 m height is in (the cylinder has no top).
  EXPECT_TRUE(human_in_workspace(one_capsule({-2, 0.0, 2.0}, {2, 0.0, 2.0}, 0.05), r_ws));
  // A segment passing beside the cylinder: its closest point is inside the segment, not an end.
  EXPECT_FALSE(human_in_workspace(one_capsule({-2, 1.0, 1.0}, {2, 1.0, 1.0}, 0.1), r_ws));
  EXPECT_TRUE(human_in_workspace(one_capsule({-2, 0.95, 1.0}, {2, 0.95, 1.0}, 0.1), r_ws));
}

TEST(Metrics, SurfaceDistanceIsTheSmallestPair) {
  robot::RobotCapsules robot{};
  for (int k = 0; k < 4; ++k) robot[k] = {Eigen::Vector3d(0, 0, 0.4 * k), Eigen::Vector3d(0, 0, 0.4 * k + 0.3), 0.1};
  robot[2].axis.a_m.x() = robot[2].axis.b_m.x() = 0.5;  // the nearest one to a human at x = 1.2
  const HumanCapsules h = one_capsule({1.2, 0, 0.2}, {1.2, 0, 1.6}, 0.25);
  EXPECT_NEAR(min_surface_distance_m(robot, h), 1.2 - 0.5 - 0.1 - 0.25, 1e-12);
}

TEST(Metrics, SurfaceDistanceEqualsTheBruteForceMinimumOverEveryPair) {
  // The pruned search against every pair, on random capsules near and far (seeded).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5), radius(0.0, 0.3);
  for (int trial = 0; trial < 2000; ++trial) {
    robot::RobotCapsules robot{};
    for (auto& c : robot) c = {Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng)), radius(rng)};
    HumanCapsules h;
    h.count = 1 + trial % kMaxHumanCapsules;
    for (int k = 0; k < h.count; ++k)
      h.capsules[k] = {{Eigen::Vector3d(u(rng), u(rng), u(rng)) * (1 + trial % 3), Eigen::Vector3d(u(rng), u(rng), u(rng))}, radius(rng)};
    double brute = std::numeric_limits<double>::infinity();
    for (const auto& r : robot)
      for (int k = 0; k < h.count; ++k) brute = std::min(brute, capsule_distance_m(r, h.capsules[k]));
    ASSERT_EQ(min_surface_distance_m(robot, h), brute) << "trial " << trial;
  }
}

TEST(Metrics, JsonRoundTripIsBitExact) {
  SessionMetrics m = compute_metrics(handmade(), MetricsParams{});
  m.c_act_ws_pct = std::nan("");
  m.t_stop_rms_s = 0.1 + 0.2;  // not representable in a short decimal
  RunInfo info;
  info.approach = 2;
  info.solver = "ipopt";
  info.task = "random";
  info.seed = 41;
  info.run = 40;
  const std::string text = metrics_to_json(info, m);
  RunInfo info2;
  SessionMetrics m2;
  metrics_from_json(text, "test", info2, m2);
  EXPECT_EQ(metrics_to_json(info2, m2), text);
  EXPECT_EQ(m2.t_stop_rms_s, m.t_stop_rms_s);
  EXPECT_TRUE(std::isnan(m2.c_act_ws_pct));
  EXPECT_EQ(info2.seed, 41);
  EXPECT_EQ(info2.solver, "ipopt");

  try {
    metrics_from_json("{\"approach\": 1}", "runs/a1/run_00000.json", info2, m2);
    ADD_FAILURE() << "an incomplete file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("runs/a1/run_00000.json: missing field 'solver'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(metrics_from_json("{", "x", info2, m2), std::runtime_error);
}

}  // namespace
}  // namespace dynzone::session
