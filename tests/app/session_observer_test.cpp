// A real-time session with every observer `replay --realtime` and `live` attach: the telemetry
// observer (app/session_observer.hpp) on a real LCM bus, and the outputs (app/session_outputs.hpp)
// with the series streamed to disk (session/series_files.hpp) and the overlay video rendered live.
// From its first cycle to its last the session thread allocates nothing (its cycles published on
// ROBOT_STATE, SAFETY_ZONES and HUMAN_CAPSULES, the running metrics once a second, every cycle and
// sample written, every cycle offered to the video, a way point reached every 2 s), and it keeps
// no series in memory. DYNZONE_LONG_SESSION_S=500 makes the longer session 500 s: 100,000 cycles (not in the
// default suite; bench/README.md has the figure). tests/app/replay_cli_test.cpp checks what the
// telemetry carries.
#include "app/session_observer.hpp"
#include "app/session_outputs.hpp"

#include "session/series_files.hpp"
#include "sim/simulation.hpp"

#include "tests/support/cli.hpp"
#include "tests/support/counting_allocator.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace dynzone::app {
namespace {

/// The last observer: counts the session thread's allocations from its first cycle to its last
/// sample — the loop and every observer in it, without the set-up before it and the outputs after.
class CountingObserver final : public session::SessionObserver {
 public:
  void on_cycle(const Cycle& /*cycle*/) override {
    if (!counter_) counter_.emplace();
    in_loop = counter_->allocations();
  }
  void on_sample(const session::ControlSample& /*sample*/) override {
    if (counter_) in_loop = counter_->allocations();
  }
  long in_loop = -1;

 private:
  std::optional<test::AllocationCounter> counter_;
};

long count_lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  long n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

/// Table 1's way points there and back again until the task lasts `duration_s`.
robot::WaypointTrajectory long_task(double duration_s) {
  const std::vector<robot::Vector7d> one = test::table1_waypoints();
  std::vector<robot::Vector7d> w{one.front()};
  for (int k = 1; static_cast<double>(w.size() - 1) * 2.0 < duration_s; ++k) {
    const int period = 2 * static_cast<int>(one.size() - 1);
    const int phase = k % period;
    w.push_back(one[static_cast<std::size_t>(phase <= period / 2 ? phase : period - phase)]);
  }
  return robot::WaypointTrajectory(w, 2.0);
}

TEST(SessionObservers, ARealTimeSessionWithEveryObserverAllocatesNothingInItsLoop) {
  sim::SimConfig c;
  c.human.path.centre_Base_m = {100.0, 0.0};  // nobody near: no event, whose text would allocate
  const char* long_s = std::getenv("DYNZONE_LONG_SESSION_S");
  const double long_session_s = long_s ? std::stod(long_s) : 2.5;
  c.max_time_s = long_session_s + 100.0;
  const robot::WaypointTrajectory task = long_task(long_session_s + 10.0);
  test::TempDir dir("dynzone_session_observer");
  auto run = [&](double seconds) {
    SessionOutputPlan plan;
    plan.dir = dir.path().string();
    plan.realtime = true;
    plan.plots = false;
    plan.video.video = true;  // small and slow: the renderer shares the two cores with the loop
    plan.video.width_px = 160;
    plan.video.height_px = 120;
    plan.video.fps = 10.0;
    plan.approach_label = "1 (exact)";
    SessionOutputs outputs(test::panda(), plan);
    outputs.start();
    telemetry::TelemetryParams params;
    params.lcm_url = "memq://";
    telemetry::TelemetryPublisher publisher(params);
    SessionTelemetry telemetry(c.supervisor.approach, &publisher, false);
    CountingObserver observer;
    const sim::SimulatedHuman human(c.human);
    sim::SimulatedHumanSource source(human);
    std::atomic<bool> interrupt{false};
    session::SessionOptions o;
    o.realtime = true;
    o.interrupt = &interrupt;
    o.observers = {&telemetry, &outputs, &observer};
    o.keep_series = !outputs.streams_series();
    std::thread timer([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      interrupt = true;
    });
    session::SessionResult r = session::run_session(test::panda(), task, c, source, o);
    timer.join();
    EXPECT_EQ(r.series.end_reason, session::EndReason::kInterrupted);
    EXPECT_TRUE(r.series.events.empty());
    EXPECT_EQ(r.series.control.capacity() + r.series.cycles.capacity(), 0u) << "the series went to the recorder";
    EXPECT_EQ(publisher.stats().dropped, 0);
    const SessionOutputReport report = outputs.finish(r, session::RunInfo{});
    EXPECT_EQ(report.error, "");
    EXPECT_NE(report.video_lines.find("session.mp4"), std::string::npos) << report.video_lines;
    const long cycles = std::lround(r.series.t_end_s / 0.005) + 1;  // every cycle up to the interrupted one
    EXPECT_EQ(count_lines(dir.path() / "cycles.csv"), cycles + 1) << "a header and every cycle";
    EXPECT_EQ(count_lines(dir.path() / "control.csv"), 5 * (cycles - 1) + 1) << "a header and every control step";
    EXPECT_GE(static_cast<double>(r.metrics.waypoint_times_s.size()), seconds / 2.0 - 1.0) << "the robot kept moving";
    return std::pair{observer.in_loop, cycles};
  };
  run(0.05);  // the first session fills one-time caches
  const auto [short_run, short_cycles] = run(0.4);
  const auto [long_run, long_cycles] = run(long_session_s);
  EXPECT_EQ(short_run, 0);
  EXPECT_EQ(long_run, 0) << "over " << long_cycles << " cycles, with the running metrics published every second and a way point every 2 s";
  EXPECT_GT(long_cycles, static_cast<long>(150 * long_session_s));
  EXPECT_GT(short_cycles, 40);
}

}  // namespace
}  // namespace dynzone::app
