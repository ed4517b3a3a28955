// A real-time session with what `replay --realtime` and `live` attach: the telemetry observer
// (app/session_observer.hpp) on a real LCM bus and the series streamed to disk
// (sim/series_files.hpp). The session thread allocates no more for running four times longer (its
// cycles published on ROBOT_STATE, SAFETY_ZONES and HUMAN_CAPSULES, the running metrics once a
// second, every cycle and sample written), and keeps no series in memory.
// DYNZONE_LONG_SESSION_S=500 makes the longer session 500 s: 100,000 cycles (not in the default
// suite; bench/README.md has the figure). tests/app/replay_cli_test.cpp checks what the telemetry
// carries.
#include "app/session_observer.hpp"

#include "sim/series_files.hpp"
#include "sim/sim_runner.hpp"

#include "tests/support/cli.hpp"
#include "tests/support/counting_allocator.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <thread>

namespace dynzone::app {
namespace {

TEST(SessionTelemetry, ARealTimeSessionWithTelemetryAllocatesNoMoreForRunningLonger) {
  sim::SimConfig c;
  c.human.path.centre_Base_m = {100.0, 0.0};  // nobody near: no event, whose text would allocate
  const char* long_s = std::getenv("DYNZONE_LONG_SESSION_S");
  const double long_session_s = long_s ? std::stod(long_s) : 1.6;
  c.max_time_s = long_session_s + 100.0;
  test::TempDir dir("dynzone_session_observer");
  auto run = [&](double seconds) {
    sim::SeriesRecorder recorder(dir.path().string());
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
    o.recorder = &recorder;
    std::thread timer([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      interrupt = true;
    });
    test::AllocationCounter counter;
    const sim::SimResult r = sim::run_session(test::panda(), test::table1(), c, source, o);
    counter.stop();
    timer.join();
    EXPECT_TRUE(r.series.events.empty());
    EXPECT_EQ(r.series.control.capacity() + r.series.cycles.capacity(), 0u) << "the series went to the recorder";
    EXPECT_EQ(publisher.stats().dropped, 0);
    recorder.finish(r.series.t_end_s);
    const sim::SeriesRecorderStats st = recorder.stats();
    EXPECT_EQ(st.cycles_written, std::llround(r.series.t_end_s / 0.005) + 1);  // every cycle up to the interrupted one
    EXPECT_EQ(st.cycles_lost + st.samples_lost, 0);
    EXPECT_GT(st.samples_written, static_cast<std::int64_t>(900 * seconds));
    return std::pair{counter.allocations(), r.metrics};
  };
  run(0.05);  // one-time caches
  const auto [short_run, short_metrics] = run(0.4);
  const auto [long_run, long_metrics] = run(long_session_s);
  EXPECT_EQ(long_run, short_run) << "the " << long_session_s << " s session published its running metrics every second";
  EXPECT_GT(long_metrics.t_time_s, 1.0);
  EXPECT_LT(short_metrics.t_time_s, 1.0);
}

}  // namespace
}  // namespace dynzone::app
