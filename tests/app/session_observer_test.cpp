// The observer `replay` and `live` attach (app/session_observer.hpp) in a real-time session with
// real LCM telemetry on: the session thread allocates no more for running four times longer
// (its cycles published on ROBOT_STATE, SAFETY_ZONES and HUMAN_CAPSULES, the running metrics
// once a second). tests/app/replay_cli_test.cpp checks what the telemetry carries.
#include "app/session_observer.hpp"

#include "sim/sim_runner.hpp"

#include "tests/support/counting_allocator.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace dynzone::app {
namespace {

TEST(SessionTelemetry, ARealTimeSessionWithTelemetryAllocatesNoMoreForRunningLonger) {
  sim::SimConfig c;
  c.human.path.centre_Base_m = {100.0, 0.0};  // nobody near: no event, whose text would allocate
  c.max_time_s = 100.0;
  auto run = [&](double seconds) {
    telemetry::TelemetryParams params;
    params.lcm_url = "memq://";
    telemetry::TelemetryPublisher publisher(params);
    SessionTelemetry observer(c.supervisor.approach, &publisher, false);
    const sim::SimulatedHuman human(c.human);
    sim::SimulatedHumanSource source(human);
    std::atomic<bool> interrupt{false};
    sim::SessionOptions o;
    o.realtime = true;
    o.interrupt = &interrupt;
    o.observer = &observer;
    std::thread timer([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      interrupt = true;
    });
    test::AllocationCounter counter;
    const sim::SimResult r = sim::run_session(test::panda(), test::table1(), c, source, o);
    counter.stop();
    timer.join();
    EXPECT_TRUE(r.series.events.empty());
    EXPECT_EQ(publisher.stats().dropped, 0);
    return std::pair{counter.allocations(), r.metrics};
  };
  run(0.05);  // one-time caches
  const auto [short_run, short_metrics] = run(0.4);
  const auto [long_run, long_metrics] = run(1.6);
  EXPECT_EQ(long_run, short_run) << "the 1.6 s session published its running metrics at 1 s";
  EXPECT_GT(long_metrics.t_time_s, 1.0);
  EXPECT_LT(short_metrics.t_time_s, 1.0);
}

}  // namespace
}  // namespace dynzone::app
