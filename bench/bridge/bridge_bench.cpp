// The robot bridge's reaction: a status received → the command of that step published, against
// the floors it cannot beat, all in one run on one UDP multicast bus on loopback.
//  - BM_StatusToCommand: the session's plant (bridge/lcm_panda.hpp) stepped at 1 kHz against the
//    simulated driver (bridge/driver_sim.hpp, the same code as `dynzone robot driver --sim`, here
//    on a thread of this process); p50/p99/p99.9/max from the plant's own histogram. A step that
//    also runs a supervisor cycle adds that cycle's compute in a session; here none does.
//  - BM_WakeUpFloor: one thread notifies a condition variable every 1 ms, another wakes up on it:
//    the hand-off from the LCM receiver thread to the session thread, and nothing else.
//  - BM_LoopbackOneWay: a 486-byte message (a status) from one LCM instance to another's handler
//    thread: the wire, which the bridge's figure does not include.
#include "bench/support/panda.hpp"
#include "bridge/driver_sim.hpp"
#include "bridge/lcm_panda.hpp"

#include <benchmark/benchmark.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace dynzone::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kUrl = "udpm://239.255.76.67:7742?ttl=0";

void percentiles_us(benchmark::State& state, std::vector<double>& s) {
  if (s.empty()) return;
  std::sort(s.begin(), s.end());
  auto at = [&](double p) { return s[static_cast<std::size_t>(p * static_cast<double>(s.size() - 1))] * 1e6; };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["p99.9_us"] = at(0.999);
  state.counters["max_us"] = s.back() * 1e6;
}

void BM_StatusToCommand(benchmark::State& state) {
  const robot::Model& model = panda();
  bridge::DriverSimParams dp;
  dp.lcm_url = kUrl;
  dp.q0_rad = 0.5 * (model.limits.q_min_rad + model.limits.q_max_rad);
  std::atomic<bool> stop{false};
  std::thread driver([&] { bridge::run_driver_sim(model, dp, stop); });
  {
    bridge::LcmPandaParams pp;
    pp.lcm_url = kUrl;
    bridge::LcmPanda plant(model, pp);
    plant.wait_until_ready(dp.q0_rad, 5.0, 1e-3);
    robot::JointState hold;
    hold.q_rad = dp.q0_rad;
    robot::PlantReading reading;
    auto due = Clock::now();
    for (auto _ : state) {
      due += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(due);
      plant.measure(0.0, reading);
      plant.apply(hold, reading);
    }
    const bridge::LcmPandaStats st = plant.stats();
    state.counters["p50_us"] = st.latency_p50_s * 1e6;
    state.counters["p99_us"] = st.latency_p99_s * 1e6;
    state.counters["p99.9_us"] = st.latency_p999_s * 1e6;
    state.counters["max_us"] = st.latency_max_s * 1e6;
    state.counters["commands"] = static_cast<double>(st.commands_sent);
  }
  stop = true;
  driver.join();
}
BENCHMARK(BM_StatusToCommand)->Iterations(10000)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_WakeUpFloor(benchmark::State& state) {
  std::mutex mutex;
  std::condition_variable cv;
  Clock::time_point stamped;
  std::uint64_t sequence = 0;
  std::atomic<bool> stop{false};
  std::thread notifier([&] {
    auto due = Clock::now();
    while (!stop) {
      due += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(due);
      std::lock_guard lock(mutex);
      stamped = Clock::now();
      ++sequence;
      cv.notify_all();
    }
  });
  std::vector<double> s;
  s.reserve(static_cast<std::size_t>(state.max_iterations));
  std::uint64_t seen = 0;
  for (auto _ : state) {
    std::unique_lock lock(mutex);
    cv.wait(lock, [&] { return sequence != seen; });
    seen = sequence;
    s.push_back(std::chrono::duration<double>(Clock::now() - stamped).count());
  }
  stop = true;
  notifier.join();
  percentiles_us(state, s);
}
BENCHMARK(BM_WakeUpFloor)->Iterations(10000)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_LoopbackOneWay(benchmark::State& state) {
  lcm::LCM sender(kUrl), receiver(kUrl);
  struct Inbox {
    std::mutex mutex;
    std::condition_variable cv;
    Clock::time_point arrived;
    std::uint64_t n = 0;
    static void on(const lcm_recv_buf_t*, const char*, void* self) {
      auto& in = *static_cast<Inbox*>(self);
      std::lock_guard lock(in.mutex);
      in.arrived = Clock::now();
      ++in.n;
      in.cv.notify_all();
    }
  } inbox;
  lcm_subscribe(receiver.getUnderlyingLCM(), "BENCH_STATUS", &Inbox::on, &inbox);
  std::atomic<bool> stop{false};
  std::thread handler([&] {
    while (!stop) receiver.handleTimeout(20);
  });
  const std::vector<std::uint8_t> message(486, 0x5a);
  std::vector<double> s;
  s.reserve(static_cast<std::size_t>(state.max_iterations));
  for (auto _ : state) {
    std::this_thread::sleep_for(std::chrono::microseconds(500));
    std::unique_lock lock(inbox.mutex);
    const std::uint64_t before = inbox.n;
    lock.unlock();
    const auto sent = Clock::now();
    sender.publish("BENCH_STATUS", message.data(), static_cast<unsigned>(message.size()));
    lock.lock();
    if (inbox.cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return inbox.n != before; }))
      s.push_back(std::chrono::duration<double>(inbox.arrived - sent).count());
  }
  stop = true;
  handler.join();
  percentiles_us(state, s);
}
BENCHMARK(BM_LoopbackOneWay)->Iterations(10000)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dynzone::bench

BENCHMARK_MAIN();
