// The session loop end to end: Bullet Panda, tracking controller, supervisor, simulated human.
//  - Nobody near: the nominal task, exactly t_wp per way point, no stop, tracking < 1e-3 rad RMS.
//  - Safety over many random tasks and all three approaches: no capsule contact while the robot
//    moves, torques within the limits while braking (the property the campaign reports).
//  - Determinism, and the errors for bad input.
#include "sim/simulation.hpp"

#include "robot/bullet_plant.hpp"

#include "safety/task_generator.hpp"

#include "tests/session/batch_metrics.hpp"
#include "tests/support/counting_allocator.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

namespace dynzone::sim {
namespace {

using robot::Vector7d;
using test::panda;

using test::table1;

SimConfig config(int approach) {
  SimConfig c;
  c.supervisor.approach = static_cast<safety::Approach>(approach);
  return c;
}

TEST(Session, NobodyNearMeansTheNominalTask) {
  SimConfig c = config(1);
  c.human.path.centre_Base_m = {100.0, 0.0};
  const session::SessionResult r = run_simulation(panda(), table1(), c);
  const session::SessionMetrics& m = r.metrics;
  EXPECT_TRUE(m.finished);
  EXPECT_NEAR(m.t_time_s, 10.0, 1e-9);
  EXPECT_EQ(m.r_stops, 0);
  EXPECT_TRUE(std::isnan(m.c_act_ws_pct));
  EXPECT_LT(m.tracking_rms_rad, 1e-3);
  EXPECT_EQ(m.tau_clamped_steps, 0);
  ASSERT_EQ(m.waypoint_times_s.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(m.waypoint_times_s[k], 2.0 * (k + 1), 0.0051) << "way point " << k + 1;
  // The plant ends where the task does.
  EXPECT_LT((r.series.control.back().q_rad - table1().waypoints().back()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(r.series.control.size(), 10000u);
}

TEST(Session, NoContactWhileMovingOverManyTasksAndAllApproaches) {
  const int seeds = test::oracle_cases(10);
  int stops = 0, settling_contacts = 0;
  double contact_qd_max = 0.0;
  for (int approach = 1; approach <= 3; ++approach) {
    for (int seed = 1; seed <= seeds; ++seed) {
      safety::TaskGeneratorParams tp;
      tp.num_waypoints = 3;
      const safety::GeneratedTask task = safety::generate_random_task(panda(), static_cast<std::uint64_t>(seed), tp);
      SimConfig c = config(approach);
      c.max_time_s = 120.0;
      const session::SessionResult r = run_simulation(panda(), robot::WaypointTrajectory(task.waypoints, task.t_wp_s), c);
      const session::SessionMetrics& m = r.metrics;
      const std::string where = "approach " + std::to_string(approach) + ", seed " + std::to_string(seed);
      EXPECT_EQ(m.contacts_while_moving, 0) << where << ", min distance " << m.min_distance_m;
      EXPECT_LT(m.tracking_rms_rad, 1e-3) << where;
      if (m.r_stops > 0) {
        EXPECT_TRUE((m.tau_stop_max_Nm.array() <= panda().limits.tau_max_Nm.array()).all()) << where;
      }
      EXPECT_GE(m.t_time_s, 6.0 - 1e-9) << where;
      stops += m.r_stops;
      settling_contacts += m.contacts_above_idle_speed;
      if (!std::isnan(m.contact_qd_max_radps)) contact_qd_max = std::max(contact_qd_max, m.contact_qd_max_radps);
    }
  }
  EXPECT_GT(stops, 0) << "the human must actually make the robot stop";
  std::printf("%d stops; contacts at standstill while settling above 1e-3 rad/s: %d; largest |qd| in contact %.3g rad/s\n", stops,
              settling_contacts, contact_qd_max);
}

// Found by the 300-run campaign (run 16 of seed 1, Approach 1): with zones sized for a stop at
// t0 + t_r, the cycle at t0 = 3.580 s was clear, the one at 3.585 s engaged a 10 ms stop, and the
// human touched the arm at 3.599 s: the stop a later cycle engages starts one t_r after the last
// clear cycle's horizon. The zones now cover a reaction horizon of 2 t_r (safety/supervisor.hpp).
TEST(Session, NoContactWhileMovingOnCampaignRun16) {
  const safety::GeneratedTask task = safety::generate_random_task(panda(), 17);
  const session::SessionResult r = run_simulation(panda(), robot::WaypointTrajectory(task.waypoints, task.t_wp_s), config(1));
  EXPECT_EQ(r.metrics.contacts_while_moving, 0);
}

TEST(Session, InjectedLateCyclesRunLateCatchUpAndStopBeyondTheAllowance) {
  SimConfig c = config(1);
  c.human.path.centre_Base_m = {100.0, 0.0};  // nobody near: only the lateness can stop the robot
  c.max_time_s = 1.0;
  c.supervisor.late_allowance_s = 0.010;
  c.supervisor.deadline = safety::DeadlineRule::kLateness;
  c.supervisor.deadline_s = 0.005;
  const SimulatedHuman human(c.human);
  auto run = [&](double late_100_s) {
    SimulatedHumanSource source(human);
    session::SessionOptions o;
    o.cycle_lateness_s = [late_100_s](long cycle) { return cycle == 100 ? late_100_s : 0.0; };
    return session::run_session(panda(), table1(), c, source, o);
  };
  // 12 ms late (within t_r + allowance): cycle 100 runs at 0.512 s, the two that fell due
  // meanwhile right after it, each as late as it then is; the robot keeps going.
  const session::SessionResult within = run(0.012);
  ASSERT_GT(within.series.cycles.size(), 104u);
  const auto& cy = within.series.cycles;
  EXPECT_NEAR(cy[100].t_s, 0.500, 1e-12);
  EXPECT_NEAR(cy[100].late_s, 0.012, 1e-12);
  EXPECT_NEAR(cy[101].late_s, 0.007, 1e-12);
  EXPECT_NEAR(cy[102].late_s, 0.002, 1e-12);
  EXPECT_EQ(cy[103].late_s, 0.0);
  EXPECT_EQ(within.metrics.r_stops, 0);
  EXPECT_NEAR(within.metrics.late_max_ms, 12.0, 1e-9);
  // 16 ms late: a missed deadline, a stop.
  const session::SessionResult beyond = run(0.016);
  EXPECT_EQ(beyond.series.cycles[100].status, safety::CycleStatus::kDeadlineMissed);
  EXPECT_TRUE(beyond.series.cycles[100].stop_engaged);
  EXPECT_EQ(beyond.metrics.stops_for_deadline, 1);
  // Only on the simulated clock, and never negative.
  SimulatedHumanSource source(human);
  session::SessionOptions o;
  o.cycle_lateness_s = [](long) { return 0.0; };
  o.realtime = true;
  EXPECT_THROW(session::run_session(panda(), table1(), c, source, o), std::invalid_argument);
  o.realtime = false;
  o.cycle_lateness_s = [](long cycle) { return cycle == 3 ? -0.001 : 0.0; };
  EXPECT_THROW(session::run_session(panda(), table1(), c, source, o), std::invalid_argument);
}

TEST(Session, ItsRunningMetricsEqualTheBatchComputationOverItsSeries) {
  // Sessions with stops for the person (all three approaches), late cycles injected (a missed
  // deadline and its stop; the final cycle late, so samples after T-TIME exist), a time limit.
  const SimulatedHuman near(SimConfig{}.human);
  int stops = 0;
  for (int approach = 1; approach <= 3; ++approach) {
    SimConfig c = config(approach);
    for (const double limit_s : {300.0, 4.0}) {
      c.max_time_s = limit_s;
      SimulatedHumanSource source(near);
      session::SessionOptions o;
      o.cycle_lateness_s = [](long cycle) { return cycle % 97 == 0 ? 0.003 * static_cast<double>(cycle % 7) : 0.0; };
      const session::SessionResult r = session::run_session(panda(), table1(), c, source, approach == 2 ? o : session::SessionOptions{});
      EXPECT_EQ(session::metrics_to_json(session::RunInfo{}, r.metrics),
                session::metrics_to_json(session::RunInfo{}, session::oracle::batch_metrics(r.series, c.metrics)))
          << "approach " << approach << ", limit " << limit_s << " s";
      stops += r.metrics.r_stops;
    }
  }
  EXPECT_GT(stops, 3);
}

TEST(Session, ARealTimeSessionAllocatesNoMoreForRunningLonger) {
  // The loop itself must not allocate: a real-time session of a 100 s time limit interrupted at
  // 0.9 s makes as many allocations on the session thread as one interrupted at 0.3 s (no event:
  // nobody near), and its series has room for the whole 100 s from the start (it used to have
  // room for 60 s and copy everything at t = 60 s, an 82 ms stall in `live`).
  SimConfig c = config(1);
  c.human.path.centre_Base_m = {100.0, 0.0};
  c.max_time_s = 100.0;
  auto allocations = [&](double seconds, std::size_t& capacity, std::size_t& samples) {
    const SimulatedHuman human(c.human);
    SimulatedHumanSource source(human);
    std::atomic<bool> interrupt{false};
    session::SessionOptions o;
    o.realtime = true;
    o.interrupt = &interrupt;
    std::thread timer([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      interrupt = true;
    });
    test::AllocationCounter counter;
    session::SessionResult r = session::run_session(panda(), table1(), c, source, o);
    counter.stop();
    timer.join();
    EXPECT_TRUE(r.series.events.empty());
    EXPECT_EQ(r.series.end_reason, session::EndReason::kInterrupted);
    capacity = r.series.control.capacity();
    samples = r.series.control.size();
    return counter.allocations();
  };
  std::size_t short_capacity = 0, long_capacity = 0, short_samples = 0, long_samples = 0;
  allocations(0.05, short_capacity, short_samples);  // the first session also fills one-time caches
  const long short_run = allocations(0.3, short_capacity, short_samples);
  const long long_run = allocations(0.9, long_capacity, long_samples);
  EXPECT_EQ(long_run, short_run);
  EXPECT_GT(long_samples, short_samples + 400);
  EXPECT_EQ(long_capacity, 100001u);
  EXPECT_EQ(short_capacity, 100001u);
}

// A plant of the test's own: the in-process Bullet plant until `fault_at_s`, then a fault.
class FaultingPlant final : public robot::Plant {
 public:
  FaultingPlant(const robot::WaypointTrajectory& task, double fault_at_s, robot::PlantFault fault)
      : inner_(panda(), {}, task.waypoints().front(), 1e-3), fault_at_s_(fault_at_s), fault_(fault) {}
  void measure(double t_s, robot::PlantReading& out) override {
    inner_.measure(t_s, out);
    if (t_s >= fault_at_s_) out.fault = fault_;
  }
  void apply(const robot::JointState& reference, robot::PlantReading& reading) override {
    ++applied;
    inner_.apply(reference, reading);
  }
  std::string describe_fault() const override { return std::string("the test's ") + robot::to_string(fault_); }
  int applied = 0;

 private:
  robot::BulletPlant inner_;
  double fault_at_s_;
  robot::PlantFault fault_;
};

TEST(Session, APlantFaultThatEndsTheSessionEndsItAtOnceAndNothingMoreIsApplied) {
  SimConfig c = config(1);
  c.human.path.centre_Base_m = {100.0, 0.0};
  const SimulatedHuman human(c.human);
  session::SessionOptions o;
  o.realtime = true;
  {
    SimulatedHumanSource source(human);
    FaultingPlant plant(table1(), 0.2, robot::PlantFault::kDriverLost);
    o.plant = &plant;
    const session::SessionResult r = session::run_session(panda(), table1(), c, source, o);
    EXPECT_EQ(r.series.end_reason, session::EndReason::kRobotFault);
    EXPECT_FALSE(r.metrics.finished);
    EXPECT_NEAR(r.series.t_end_s, 0.2, 1e-9);
    EXPECT_EQ(plant.applied, 200);  // steps 0 … 199; the step of the fault commands nothing
    ASSERT_FALSE(r.series.events.empty());
    EXPECT_EQ(r.series.events.back().text, "robot: the test's driver_lost");
  }
  {
    // At the first step: an error naming the fault (there is no session to write).
    SimulatedHumanSource source(human);
    FaultingPlant plant(table1(), 0.0, robot::PlantFault::kRobotError);
    o.plant = &plant;
    try {
      session::run_session(panda(), table1(), c, source, o);
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "robot: the test's robot_error (before the session's first step)");
    }
    EXPECT_EQ(plant.applied, 0);
  }
  {
    // A stale status only: the state is unknown, the supervisor stops, the session goes on.
    SimulatedHumanSource source(human);
    FaultingPlant plant(table1(), 0.1, robot::PlantFault::kStatusStale);
    o.plant = &plant;
    c.max_time_s = 0.3;
    const session::SessionResult r = session::run_session(panda(), table1(), c, source, o);
    EXPECT_EQ(r.series.end_reason, session::EndReason::kTimeLimit);
    EXPECT_EQ(r.series.events.front().text, "robot: the test's status_stale");
    EXPECT_EQ(plant.applied, 300);
  }
  // A plant of its own only in real time.
  SimulatedHumanSource source(human);
  FaultingPlant plant(table1(), 1.0, robot::PlantFault::kDriverLost);
  o.plant = &plant;
  o.realtime = false;
  EXPECT_THROW(session::run_session(panda(), table1(), c, source, o), std::invalid_argument);
}

TEST(Session, IsDeterministic) {
  safety::TaskGeneratorParams tp;
  tp.num_waypoints = 2;
  const safety::GeneratedTask task = safety::generate_random_task(panda(), 7, tp);
  const robot::WaypointTrajectory trajectory(task.waypoints, task.t_wp_s);
  const session::SessionResult a = run_simulation(panda(), trajectory, config(2));
  const session::SessionResult b = run_simulation(panda(), trajectory, config(2));
  EXPECT_EQ(session::metrics_to_json(session::RunInfo{}, a.metrics), session::metrics_to_json(session::RunInfo{}, b.metrics));
  ASSERT_EQ(a.series.control.size(), b.series.control.size());
  for (size_t k = 0; k < a.series.control.size(); ++k) {
    ASSERT_EQ(a.series.control[k].q_rad, b.series.control[k].q_rad) << "step " << k;
    ASSERT_EQ(a.series.control[k].tau_Nm, b.series.control[k].tau_Nm) << "step " << k;
  }
}

TEST(Session, RejectsBadInput) {
  std::vector<Vector7d> wps = table1().waypoints();
  wps[2][3] = 0.5;  // joint 4 must stay below -0.0698 rad
  try {
    run_simulation(panda(), robot::WaypointTrajectory(wps, 2.0), config(1));
    ADD_FAILURE() << "a way point outside the joint limits was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("way point 2 joint 4 = 0.5 rad is outside"), std::string::npos) << e.what();
  }
  SimConfig fast = config(1);
  fast.human.arms.swing_amplitude = {0.3, 0.0, 0.0, 0.3};
  try {
    run_simulation(panda(), table1(), fast);
    ADD_FAILURE() << "a human faster than v_h was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("faster than the supervisor's v_h = 1.6 m/s"), std::string::npos) << e.what();
  }
  SimConfig step = config(1);
  step.dt_s = 0.002;  // t_r = 5 ms is not a multiple
  EXPECT_THROW(run_simulation(panda(), table1(), step), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::sim
