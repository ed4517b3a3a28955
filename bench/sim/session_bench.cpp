// Sessions: what telemetry costs the session loop, against publishing on the loop itself, and how
// fast a recorded session replays.
//  - BM_TelemetryOffer: TelemetryPublisher::publish_cycle() (copy a snapshot into the ring) with
//    the worker publishing on a real UDP multicast bus; p50/p99/p99.9 per call and the share of
//    snapshots dropped when the caller never pauses.
//  - BM_DirectPublish: the peer, encoding and publishing the same three messages on the calling
//    thread, which is what the session loop would pay without the ring.
//  - BM_ReplaySession: `dynzone replay` of walk_131_02 against Table 1 without outputs: simulated
//    seconds per wall second.
#include "bench/support/latency.hpp"
#include "bench/support/panda.hpp"
#include "hrc/human_capsules_list_t.hpp"
#include "hrc/robot_state_t.hpp"
#include "hrc/zones_t.hpp"
#include "perception/event_log.hpp"
#include "perception/skeleton_session.hpp"
#include "perception/recorded_human.hpp"
#include "sim/simulation.hpp"
#include "telemetry/telemetry.hpp"
#include "tests/support/table1.hpp"

#include <benchmark/benchmark.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>

namespace dynzone::bench {
namespace {

constexpr const char* kUrl = "udpm://239.255.76.67:7695?ttl=0";

telemetry::CycleSnapshot snapshot() {
  telemetry::CycleSnapshot c;
  c.utime_us = 1;
  c.human.count = 6;
  for (auto& z : c.zones) z.zone = {{Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0.1, 0.2, 0.8)}, 0.3};
  for (int h = 0; h < 6; ++h) c.human.capsules[h] = {{Eigen::Vector3d(2, 0.1 * h, 1), Eigen::Vector3d(2, 0.1 * h, 1.5)}, 0.1};
  return c;
}

void BM_TelemetryOffer(benchmark::State& state) {
  telemetry::TelemetryParams p;
  p.lcm_url = kUrl;
  p.queue_capacity = static_cast<int>(state.range(0));
  telemetry::TelemetryPublisher publisher(p);
  const telemetry::CycleSnapshot c = snapshot();
  {
    LatencyRecorder latency(state);
    for (auto _ : state) latency.time([&] { benchmark::DoNotOptimize(publisher.publish_cycle(c)); });
  }
  publisher.close();
  const telemetry::TelemetryStats s = publisher.stats();
  state.counters["dropped_pct"] = 100.0 * static_cast<double>(s.dropped) / static_cast<double>(s.dropped + s.queued);
}
BENCHMARK(BM_TelemetryOffer)->Arg(512)->Iterations(20000)->Unit(benchmark::kNanosecond);

void BM_DirectPublish(benchmark::State& state) {
  lcm::LCM bus(kUrl);
  hrc::robot_state_t robot{};
  hrc::zones_t zones{};
  zones.num_zones = 4;
  zones.zones.resize(4);
  hrc::human_capsules_list_t human{};
  human.frame_id = "panda_link0";
  human.num_bodies = 1;
  human.bodies.resize(1);
  LatencyRecorder latency(state);
  for (auto _ : state)
    latency.time([&] {
      bus.publish(telemetry::kRobotStateChannel, &robot);
      bus.publish(telemetry::kZonesChannel, &zones);
      bus.publish(telemetry::kHumanCapsulesChannel, &human);
    });
}
BENCHMARK(BM_DirectPublish)->Iterations(20000)->Unit(benchmark::kNanosecond);

void BM_ReplaySession(benchmark::State& state) {
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(std::string(DYNZONE_DATA_DIR) + "/sessions/walk_131_02.lcmlog");
  const perception::SkeletonSession session = perception::load_skeleton_session(bytes, "HUMAN_SKELETONS", perception::SkeletonLimits{});
  double simulated_s = 0.0, wall_s = 0.0;
  for (auto _ : state) {
    perception::RecordedHuman human(session, perception::RecordedHumanParams{});
    const auto t0 = std::chrono::steady_clock::now();
    const session::SessionResult r = session::run_session(panda(), test::table1(), sim::SimConfig{}, human);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated_s += r.series.t_end_s;
  }
  state.counters["sim_s_per_wall_s"] = simulated_s / wall_s;
}
BENCHMARK(BM_ReplaySession)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dynzone::bench

BENCHMARK_MAIN();
