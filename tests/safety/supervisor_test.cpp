// The supervisor on a simulated clock: the stop/restart cycle, fail-closed statuses, the
// reference's continuity, and no allocation on the `exact` path (a counting allocator).
#include "safety/supervisor.hpp"

#include "tests/support/counting_allocator.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include "safety/stop_time.hpp"
#include "safety/task_generator.hpp"

#include <cmath>
#include <functional>
#include <random>

namespace dynzone::safety {
namespace {

using robot::JointState;
using robot::Vector7d;
using test::panda;

const robot::WaypointTrajectory& table1() {
  static const robot::WaypointTrajectory task = test::table1_first(2);
  return task;
}

/// A human of one capsule: a standing person (0.25 m radius) at (x, y) on the floor.
HumanInput person_at(double x_m, double y_m) {
  HumanInput h;
  h.known = true;
  h.capsules.count = 1;
  h.capsules.capsules[0] = Capsule{Segment{Eigen::Vector3d(x_m, y_m, 0.25), Eigen::Vector3d(x_m, y_m, 1.6)}, 0.25};
  return h;
}
HumanInput nobody() {
  HumanInput h;
  h.known = true;
  return h;
}

/// Runs the supervisor with the robot following the reference exactly, for `duration_s`.
struct RunSummary {
  int stops = 0, restarts = 0;
  double t_end_s = -1.0;
  double max_step_rad = 0.0;  // largest reference jump between consecutive 1 ms samples
};
RunSummary run(Supervisor& sup, double duration_s, const std::function<HumanInput(double)>& human) {
  RunSummary r;
  const double t_r = sup.params().separation.t_reaction_s;
  JointState previous = sup.reference(0.0);
  for (int cycle = 0; cycle * t_r < duration_s; ++cycle) {
    const double t0 = cycle * t_r;
    const CycleOutput& out = sup.step(t0, sup.reference(t0), human(t0));
    r.stops += out.stop_engaged;
    r.restarts += out.restart_engaged;
    if (out.state == SupervisorState::kFinished && r.t_end_s < 0) r.t_end_s = t0;
    for (int ms = 1; ms <= 5; ++ms) {
      const JointState s = sup.reference(t0 + ms * 1e-3);
      r.max_step_rad = std::max(r.max_step_rad, (s.q_rad - previous.q_rad).cwiseAbs().maxCoeff());
      previous = s;
    }
  }
  return r;
}

TEST(Supervisor, WithNobodyAroundTheTaskRunsNominally) {
  Supervisor sup(panda(), table1(), SupervisorParams{});
  const RunSummary r = run(sup, 5.0, [](double) { return nobody(); });
  EXPECT_EQ(r.stops, 0);
  EXPECT_NEAR(r.t_end_s, 4.0, 0.0051);
  EXPECT_LT((sup.reference(3.0).q_rad - table1().at(3.0).q_rad).norm(), 1e-12);
}

TEST(Supervisor, StopsForAnIntruderAndRestartsWhenItLeaves) {
  for (Approach approach : {Approach::kOptimized, Approach::kTentative, Approach::kStaticIso}) {
    SupervisorParams p;
    p.approach = approach;
    Supervisor sup(panda(), table1(), p);
    // The person stands next to the robot from 0.5 s to 2.0 s, otherwise 5 m away.
    const RunSummary r = run(sup, 12.0, [](double t) { return t >= 0.5 && t < 2.0 ? person_at(0.3, 0.3) : person_at(5.0, 0.0); });
    EXPECT_GE(r.stops, 1) << to_string(approach);
    EXPECT_GE(r.restarts, 1) << to_string(approach);
    EXPECT_GT(r.t_end_s, 4.0) << "the stop must cost time, approach " << to_string(approach);
    EXPECT_LT(r.max_step_rad, 2.7e-3) << "the reference jumps, approach " << to_string(approach);  // 2.61 rad/s * 1 ms
    EXPECT_LT((sup.reference(12.0).q_rad - table1().waypoints().back()).norm(), 1e-9);
  }
}

TEST(Supervisor, ZoneTermsFollowTheEquations) {
  Supervisor sup(panda(), table1(), SupervisorParams{});
  const CycleOutput& out = sup.step(1.0, table1().at(1.0), person_at(3.0, 0.0));
  for (int k = 0; k < robot::kNumCapsules; ++k) {
    const ZoneTerms& z = out.zones[k];
    // The reaction horizon is two supervisor periods (supervisor.hpp).
    EXPECT_NEAR(z.S_h_m, 1.6 * (2 * 0.005 + out.t_stop_s), 1e-12);
    EXPECT_NEAR(z.r_sz_m, z.r_v_m + z.S_h_m + z.S_r_m + z.S_s_m + kTrackingErrorBound_m, 1e-12);  // ξ = 0 + tracking
    // The base capsule's end caps lie on joint 1's axis: they never move.
    if (k == 0)
      EXPECT_NEAR(z.S_r_m, 0.0, 1e-15);
    else
      EXPECT_GT(z.S_r_m, 0.0);
    EXPECT_GE(z.S_s_m, 0.0);
  }
  EXPECT_EQ(out.solver_status, StopTimeStatus::kOptimal);
  EXPECT_FALSE(out.check.intersect);
  EXPECT_GT(out.check.min_distance_m, out.check.zone_clearance_m);
}

TEST(Supervisor, StaticZonesAreLargerThanDynamicOnes) {
  SupervisorParams p1, p3;
  p3.approach = Approach::kStaticIso;
  Supervisor a(panda(), table1(), p1), c(panda(), table1(), p3);
  const CycleOutput& dynamic = a.step(1.0, table1().at(1.0), person_at(3.0, 0.0));
  const CycleOutput& fixed = c.step(1.0, table1().at(1.0), person_at(3.0, 0.0));
  for (int k = 0; k < robot::kNumCapsules; ++k) EXPECT_GT(fixed.zones[k].r_sz_m, dynamic.zones[k].r_sz_m);
}

struct FailClosedCase {
  const char* what;
  CycleStatus expected;
  std::function<void(JointState&, HumanInput&)> corrupt;
};

TEST(Supervisor, FailsClosed) {
  const std::vector<FailClosedCase> cases = {
      {"NaN joint position", CycleStatus::kRobotInvalid, [](JointState& s, HumanInput&) { s.q_rad[2] = std::nan(""); }},
      {"joint beyond its limit", CycleStatus::kRobotInvalid, [](JointState& s, HumanInput&) { s.q_rad[3] = 0.5; }},
      {"infinite joint velocity", CycleStatus::kRobotInvalid, [](JointState& s, HumanInput&) { s.qd_radps[0] = INFINITY; }},
      {"stale human", CycleStatus::kHumanStale, [](JointState&, HumanInput& h) { h.age_s = 0.5; }},
      {"quiet tracker", CycleStatus::kHumanStale, [](JointState&, HumanInput& h) { h.gap_s = h.age_s = 0.21; }},
      {"unplaceable person", CycleStatus::kHumanInvalid, [](JointState&, HumanInput& h) { h.fault = HumanFault::kUnplaceable; }},
      {"captured after publication", CycleStatus::kHumanInvalid, [](JointState&, HumanInput& h) { h.fault = HumanFault::kBadTimestamp; }},
      {"negative gap", CycleStatus::kHumanInvalid, [](JointState&, HumanInput& h) { h.gap_s = -0.01; }},
      {"no human data yet", CycleStatus::kHumanStale, [](JointState&, HumanInput& h) { h.known = false; }},
      {"NaN human capsule", CycleStatus::kHumanInvalid,
       [](JointState&, HumanInput& h) { h.capsules.capsules[0].axis.a_m.x() = std::nan(""); }},
      {"negative human radius", CycleStatus::kHumanInvalid, [](JointState&, HumanInput& h) { h.capsules.capsules[0].radius_m = -0.1; }},
      {"too many human capsules", CycleStatus::kHumanInvalid, [](JointState&, HumanInput& h) { h.capsules.count = kMaxHumanCapsules + 1; }},
      {"negative age", CycleStatus::kHumanInvalid, [](JointState&, HumanInput& h) { h.age_s = -1.0; }},
  };
  for (const FailClosedCase& c : cases) {
    Supervisor sup(panda(), table1(), SupervisorParams{});
    JointState measured = table1().at(1.0);
    HumanInput human = person_at(5.0, 0.0);
    ASSERT_FALSE(sup.step(0.995, measured, human).stop_engaged);
    c.corrupt(measured, human);
    const CycleOutput& out = sup.step(1.0, measured, human);
    EXPECT_EQ(out.status, c.expected) << c.what << ": " << to_string(out.status);
    EXPECT_TRUE(out.stop_engaged) << c.what;
    EXPECT_EQ(out.state, SupervisorState::kStopping) << c.what;
  }
}

TEST(Supervisor, StaysStoppedWhileInputIsBad) {
  Supervisor sup(panda(), table1(), SupervisorParams{});
  HumanInput stale = person_at(5.0, 0.0);
  stale.age_s = 1.0;
  const RunSummary r = run(sup, 3.0, [&](double) { return stale; });
  EXPECT_EQ(r.stops, 1);
  EXPECT_EQ(r.restarts, 0);
  EXPECT_EQ(sup.state(), SupervisorState::kStopped);
}

TEST(Supervisor, MissedDeadlineStops) {
  SupervisorParams p;
  p.deadline = DeadlineRule::kLatenessAndCompute;
  p.deadline_s = 1e-9;  // no cycle can meet it
  Supervisor sup(panda(), table1(), p);
  const CycleOutput& out = sup.step(1.0, table1().at(1.0), person_at(5.0, 0.0));
  EXPECT_EQ(out.status, CycleStatus::kDeadlineMissed);
  EXPECT_TRUE(out.stop_engaged);
}

TEST(Supervisor, LateCycleStopsLikeASlowOne) {
  // A deadline no cycle's own computation comes near (the sanitizer build is slow), so only the
  // lateness decides.
  SupervisorParams p;
  p.deadline = DeadlineRule::kLatenessAndCompute;
  p.deadline_s = 1.0;
  Supervisor on_time(panda(), table1(), p), late(panda(), table1(), p);
  EXPECT_EQ(on_time.step(1.0, table1().at(1.0), person_at(5.0, 0.0), 0.5).status, CycleStatus::kOk);
  const CycleOutput& out = late.step(1.0, table1().at(1.0), person_at(5.0, 0.0), 1.0);
  EXPECT_EQ(out.status, CycleStatus::kDeadlineMissed);
  EXPECT_TRUE(out.stop_engaged);
  EXPECT_EQ(out.late_s, 1.0);
}

TEST(Supervisor, OldHumanDataGrowsTheZones) {
  Supervisor fresh(panda(), table1(), SupervisorParams{}), old(panda(), table1(), SupervisorParams{});
  HumanInput h = person_at(3.0, 0.0);
  const double r_fresh = fresh.step(1.0, table1().at(1.0), h).zones[3].r_sz_m;
  h.age_s = 0.05;
  const double r_old = old.step(1.0, table1().at(1.0), h).zones[3].r_sz_m;
  EXPECT_NEAR(r_old - r_fresh, 1.6 * 0.05, 1e-9);
}

TEST(Supervisor, ExactPathDoesNotAllocate) {
  for (Approach approach : {Approach::kOptimized, Approach::kTentative, Approach::kStaticIso}) {
    SupervisorParams p;
    p.approach = approach;
    Supervisor sup(panda(), table1(), p);
    const HumanInput near = person_at(0.3, 0.3), far = person_at(5.0, 0.0);
    test::AllocationCounter counter;
    for (int cycle = 0; cycle < 1000; ++cycle) {
      const double t0 = cycle * 0.005;
      sup.step(t0, sup.reference(t0), (cycle / 100) % 2 ? near : far);
    }
    counter.stop();
    EXPECT_EQ(counter.allocations(), 0) << "approach " << to_string(approach);
  }
}

TEST(Supervisor, ACycleLateWithinTheAllowanceEngagesTheStopItsZonesCovered) {
  // A deadline and allowance far above any cycle's own computation (the sanitizer build is slow),
  // so only the lateness decides.
  SupervisorParams p;
  p.deadline = DeadlineRule::kLatenessAndCompute;
  p.deadline_s = 0.5;
  p.late_allowance_s = 0.3;
  Supervisor sup(panda(), table1(), p);
  ASSERT_FALSE(sup.step(0.995, table1().at(0.995), person_at(5.0, 0.0)).stop_engaged);
  const CycleOutput& late = sup.step(1.0, table1().at(1.0), person_at(5.0, 0.0), 0.6);
  EXPECT_EQ(late.status, CycleStatus::kOk);
  EXPECT_FALSE(late.stop_engaged);
  // A person appears: the stop starts t_r + allowance after the cycle, where the previous zones
  // were sized for it.
  const CycleOutput& stop = sup.step(1.005, table1().at(1.005), person_at(0.3, 0.3), 0.6);
  ASSERT_TRUE(stop.stop_engaged);
  EXPECT_NEAR(stop.stop_start_s, 1.005 + 0.005 + 0.3, 1e-12);
  EXPECT_NEAR((sup.reference(stop.stop_start_s).q_rad - table1().at(stop.stop_start_s).q_rad).norm(), 0.0, 1e-12);
  // Later than the allowance: a missed deadline.
  Supervisor other(panda(), table1(), p);
  other.step(0.995, table1().at(0.995), person_at(5.0, 0.0));
  const CycleOutput& missed = other.step(1.0, table1().at(1.0), person_at(5.0, 0.0), 0.85);
  EXPECT_EQ(missed.status, CycleStatus::kDeadlineMissed);
  EXPECT_TRUE(missed.stop_engaged);
}

TEST(Supervisor, TheAllowanceEnlargesTheZonesByItsMotion) {
  SupervisorParams p;
  Supervisor without(panda(), table1(), p);
  p.late_allowance_s = 0.01;
  Supervisor with(panda(), table1(), p);
  const CycleOutput& a = without.step(1.0, table1().at(1.0), person_at(3.0, 0.0));
  const Zones za = a.zones;
  const CycleOutput& b = with.step(1.0, table1().at(1.0), person_at(3.0, 0.0));
  for (int k = 0; k < robot::kNumCapsules; ++k) {
    EXPECT_GT(b.zones[k].r_sz_m, za[k].r_sz_m + 1.6 * 0.01 - 1e-3) << k;  // at least the human's reach over 10 ms
    EXPECT_NEAR(b.zones[k].S_h_m, 1.6 * (0.02 + b.t_stop_s), 1e-12);
  }
}

TEST(Supervisor, RestartsOnlyAfterStandstillAndTheDwell) {
  SupervisorParams p;
  p.restart_dwell_s = 0.3;
  // The first restart: never within the dwell after the person left.
  Supervisor again(panda(), table1(), p);
  double restart_s = -1.0;
  for (int c = 0; c < 800 && restart_s < 0; ++c) {
    const double t0 = c * 0.005;
    if (again.step(t0, again.reference(t0), t0 >= 0.5 && t0 < 2.0 ? person_at(0.3, 0.3) : person_at(5.0, 0.0)).restart_engaged)
      restart_s = t0;
  }
  EXPECT_GE(restart_s, 2.0 + 0.3 - 1e-9);
  EXPECT_LE(restart_s, 2.0 + 0.3 + 0.005 + 1e-9);
  // A robot still moving after its stop trajectory ended is not stopped: no restart.
  Supervisor moving(panda(), table1(), p);
  bool restarted = false;
  for (int c = 0; c < 800; ++c) {
    const double t0 = c * 0.005;
    JointState measured = moving.reference(t0);
    if (moving.state() != SupervisorState::kTracking) measured.qd_radps[0] = 0.05;
    restarted |= moving.step(t0, measured, t0 >= 0.5 && t0 < 2.0 ? person_at(0.3, 0.3) : person_at(5.0, 0.0)).restart_engaged;
  }
  EXPECT_FALSE(restarted);
  EXPECT_EQ(moving.state(), SupervisorState::kStopping);
}

TEST(Supervisor, ARestartNeverOutrunsTheNominalSchedule) {
  // Intruders in many windows: every way point is reached no earlier than nominally, so T-TIME is
  // never below the nominal duration.
  for (double from = 0.2; from < 3.6; from += 0.35 * test::kOracleScale) {
    Supervisor sup(panda(), table1(), SupervisorParams{});
    const RunSummary r = run(sup, 12.0, [&](double t) { return t >= from && t < from + 0.2 ? person_at(0.3, 0.3) : person_at(5.0, 0.0); });
    ASSERT_GT(r.t_end_s, 0.0) << from;
    EXPECT_GE(r.t_end_s, 4.0 - 1e-9) << "intruder from " << from;
  }
}

TEST(Supervisor, UniformStaticZonesAreOneRadiusCoveringEveryCapsule) {
  SupervisorParams per, uniform;
  per.approach = uniform.approach = Approach::kStaticIso;
  uniform.static_zones = StaticZoneShape::kUniform;
  Supervisor a(panda(), table1(), per), b(panda(), table1(), uniform);
  const Zones za = a.step(1.0, table1().at(1.0), person_at(3.0, 0.0)).zones;
  const Zones zb = b.step(1.0, table1().at(1.0), person_at(3.0, 0.0)).zones;
  double largest = 0.0;
  for (int k = 0; k < robot::kNumCapsules; ++k) largest = std::max(largest, za[k].r_sz_m);
  // One worst-case speed and one radius for all: the same radius, at least every per-capsule one.
  for (int k = 0; k < robot::kNumCapsules; ++k) {
    EXPECT_NEAR(zb[k].r_sz_m, zb[0].r_sz_m, 1e-12) << k;
    EXPECT_GE(zb[k].r_sz_m, largest - 1e-12) << k;
  }
}

TEST(Supervisor, TheUndirectedSpeedBoundsTheDirectedOne) {
  SupervisorParams directed, undirected;
  directed.approach = undirected.approach = Approach::kTentative;
  undirected.separation.directed_speed = DirectedSpeed::kUndirected;
  EXPECT_EQ(default_directed_speed(Approach::kTentative), DirectedSpeed::kUndirected);
  EXPECT_EQ(default_directed_speed(Approach::kOptimized), DirectedSpeed::kEndCaps);
  for (double t = 0.5; t < 4.0; t += 0.5) {
    Supervisor a(panda(), table1(), directed), b(panda(), table1(), undirected);
    const Zones za = a.step(t, table1().at(t), person_at(1.2, 0.4)).zones;
    const Zones zb = b.step(t, table1().at(t), person_at(1.2, 0.4)).zones;
    for (int k = 1; k < robot::kNumCapsules; ++k) EXPECT_GE(zb[k].S_s_m, za[k].S_s_m - 1e-12) << t << " " << k;
  }
}

TEST(Supervisor, StopsArePlannedWithRoomForTheController) {
  // The stop of the zones, checked at every one of its samples with the full torque limits, uses
  // at most (1 - margin) of them (the planner's own certificate, at another margin).
  SupervisorParams p;
  Supervisor sup(panda(), table1(), p);
  StopTimeParams full = p.stop_time;
  full.torque_margin = 0.0;
  StopTimePlanner checker(panda(), full);
  for (double t = 0.3; t < 4.0; t += 0.3) {
    const CycleOutput& out = sup.step(t, table1().at(t), person_at(5.0, 0.0));
    if (out.solver_status != StopTimeStatus::kOptimal) continue;
    EXPECT_LE(checker.max_torque_ratio(table1().at(t + 0.01), out.t_stop_s, 200), 1.0 - p.stop_time.torque_margin + 0.01) << t;
  }
}

TEST(Supervisor, AStopThatWouldLeaveAJointLimitEndsWhereItBegan) {
  // Joint 4 runs up to 0.5 mrad below its upper limit; Approach 3 stops in t_s,wc = 1 s, so the
  // free end q + qd t_s / 2 + qdd t_s^2 / 12 of a stop begun at 70 % of the segment lies beyond it.
  const robot::JointLimits& L = panda().limits;
  std::vector<Vector7d> w(2, (Vector7d() << 0.0, 0.0, 0.0, -2.0, 0.0, 1.8, 0.0).finished());
  w[1][3] = L.q_max_rad[3] - 5e-4;
  const robot::WaypointTrajectory task(w, 2.0);
  for (robot::StopEnd end : {robot::StopEnd::kMinimumJerk, robot::StopEnd::kInitial}) {
    SupervisorParams p;
    p.approach = Approach::kStaticIso;
    p.stop_time.t_stop_wc_s = 1.0;
    p.stop_time.stop_end = end;
    Supervisor sup(panda(), task, p);
    ASSERT_FALSE(sup.step(1.395, task.at(1.395), person_at(20.0, 0.0)).stop_engaged);
    const JointState start = task.at(1.4 + 0.005);
    ASSERT_GT(robot::stop_end_position(start, 1.0, robot::StopEnd::kMinimumJerk)[3], L.q_max_rad[3] + 0.01) << "the case must bite";
    const CycleOutput& out = sup.step(1.4, task.at(1.4), person_at(0.3, 0.3));
    ASSERT_TRUE(out.stop_engaged);
    for (double t = out.stop_start_s; t <= out.stop_start_s + out.stop_duration_s; t += 0.005)
      EXPECT_LE(sup.reference(t).q_rad[3], L.q_max_rad[3] + p.q_limit_tolerance_rad) << t;
    Supervisor probe(panda(), task, p);
    probe.step(1.395, task.at(1.395), person_at(20.0, 0.0));
    EXPECT_EQ(probe.step(1.4, task.at(1.4), person_at(20.0, 0.0)).stop_end_changed, end == robot::StopEnd::kMinimumJerk);
  }
}

TEST(Supervisor, IpoptKeepsTheLastStopTimeThatStillPassesBeforeTheWorstCase) {
  // With its iterations capped at 3 Ipopt sometimes ends on an iterate that fails the torque check;
  // then the previous cycle's stop time is kept if the check (all K samples, the planner's
  // certificate) still passes it, else the exact solver's certified answer, before the paper's
  // worst case.
  int kept = 0, fallbacks = 0;
#ifdef DYNZONE_SANITIZE
  GTEST_SKIP() << "Ipopt solves at every cycle: a logic test, too slow under the sanitizers";
#endif
  for (int cap : {3}) {
    SupervisorParams p;
    p.solver = StopSolver::kIpopt;
    p.ipopt.max_iterations = cap;
    Supervisor sup(panda(), table1(), p);
    StopTimePlanner checker(panda(), p.stop_time);
    double previous = p.stop_time.t_stop_wc_s;
    for (int c = 0; c < 800; ++c) {
      const double t0 = c * 0.005;
      const HumanInput h = t0 >= 0.5 && t0 < 1.0 ? person_at(0.3, 0.3) : person_at(5.0, 0.0);
      const JointState at = sup.reference(t0);
      const CycleOutput& out = sup.step(t0, at, h);
      fallbacks += out.solver_status == StopTimeStatus::kInfeasibleFallback;
      if (out.solver_status == StopTimeStatus::kOptimal && out.t_stop_s == previous && previous < p.stop_time.t_stop_wc_s) {
        ++kept;
        EXPECT_LE(checker.max_torque_ratio(sup.reference(t0 + 0.01), out.t_stop_s, p.stop_time.num_samples), 1.0 + 1e-12) << t0;
      }
      previous = out.t_stop_s;
    }
  }
  std::printf("ipopt capped at 3 iterations, 800 cycles: %d kept the previous stop time, %d fell back to t_s,wc\n", kept, fallbacks);
  EXPECT_GT(kept, 0);
  EXPECT_EQ(fallbacks, 0) << "where Ipopt fails and the previous stop time does not pass, the exact solver's certified one is used";
}

TEST(Supervisor, ARestartThatWouldCollideWithTheArmItselfIsRefused) {
  // A seeded search for two collision-free configurations whose joint-space straight line makes
  // non-adjacent capsules touch halfway. Held at the start by a person, the robot never restarts
  // along it, and says why.
  std::mt19937_64 rng(12);
  const robot::JointLimits& L = panda().limits;
  auto draw = [&] {
    Vector7d q;
    for (int i = 0; i < robot::kNumJoints; ++i) q[i] = std::uniform_real_distribution<double>(L.q_min_rad[i], L.q_max_rad[i])(rng);
    return q;
  };
  std::vector<Vector7d> w;
  for (int n = 0; n < 20000 && w.empty(); ++n) {
    const Vector7d a = draw(), b = draw();
    if (self_collision_free(panda(), a, 0.05) && self_collision_free(panda(), b, 0.05) && !self_collision_free(panda(), 0.5 * (a + b)))
      w = {a, b};
  }
  ASSERT_FALSE(w.empty()) << "no such pair found";
  const robot::WaypointTrajectory task(w, 10.0);  // slow enough for every limit
  Supervisor sup(panda(), task, SupervisorParams{});
  const robot::RobotCapsules caps = robot::robot_capsules(panda(), robot::forward_kinematics(panda(), w[0]));
  const Eigen::Vector3d hand = caps[3].axis.b_m;
  HumanInput at_hand;
  at_hand.known = true;
  at_hand.capsules.count = 1;
  at_hand.capsules.capsules[0] = Capsule{Segment{hand, hand}, 0.1};
  ASSERT_TRUE(sup.step(0.0, task.at(0.0), at_hand).stop_engaged);
  bool refused = false, restarted = false;
  for (int c = 1; c < 200; ++c) {
    const CycleOutput& out = sup.step(c * 0.005, sup.reference(c * 0.005), person_at(20.0, 0.0));
    refused |= out.restart_self_collision;
    restarted |= out.restart_engaged;
  }
  EXPECT_TRUE(refused);
  EXPECT_FALSE(restarted);
}

TEST(Supervisor, RejectsBadParameters) {
  const auto expect_invalid = [](SupervisorParams p, const std::string& field) {
    try {
      Supervisor sup(panda(), table1(), p);
      FAIL() << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SupervisorParams p;
  p.separation.t_reaction_s = 0.0;
  expect_invalid(p, "t_reaction_s");
  p = {};
  p.stop_time.num_samples = 1;
  expect_invalid(p, "num_samples");
  p = {};
  p.stop_time.w0 = -1.0;
  expect_invalid(p, "w0");
  p = {};
  p.stop_time.t_stop_wc_s = -0.4;
  expect_invalid(p, "t_stop_wc_s");
  p = {};
  p.separation.xi_m = -0.01;
  expect_invalid(p, "xi_m");
  p = {};
  p.max_human_age_s = 0.0;
  expect_invalid(p, "max_human_age_s");
  p = {};
  p.approach = static_cast<Approach>(4);
  expect_invalid(p, "approach");
  p = {};
  p.max_human_gap_s = std::nan("");
  expect_invalid(p, "max_human_gap_s");
  p = {};
  p.late_allowance_s = -0.001;
  expect_invalid(p, "late_allowance_s");
  p = {};
  p.restart_lookahead_samples = 0;
  expect_invalid(p, "restart_lookahead_samples");
  p = {};
  p.stop_time.torque_margin = 0.7;
  expect_invalid(p, "torque_margin");
}

}  // namespace
}  // namespace dynzone::safety
