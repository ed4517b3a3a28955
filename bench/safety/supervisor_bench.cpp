// One supervisor cycle — Approach 1 with `exact`, Approach 1 with `ipopt`, Approaches 2 and 3 — over
// the same cycles of a simulated run: the Table 1 task with a person walking past the robot on a
// line 0.9 m from the base, so the cycles mix tracking, stopping, stopped and restarting. Reports
// per-cycle p50, p99 and p99.9; the ipopt/exact ratio is read from the same run. bench/README.md.
#include "bench/support/latency.hpp"
#include "bench/support/panda.hpp"
#include "tests/support/table1.hpp"
#include "robot/trajectory.hpp"
#include "safety/supervisor.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace dynzone::bench {
namespace {

using robot::Vector7d;

using test::table1;

/// A person (torso capsule, 0.25 m) walking at 1 m/s back and forth along y on the line x = 0.9 m.
HumanInput person(double t_s) {
  HumanInput h;
  h.known = true;
  h.capsules.count = 1;
  const double y = 3.0 * std::sin(t_s / 3.0);
  h.capsules.capsules[0] = Capsule{Segment{Eigen::Vector3d(0.9, y, 0.3), Eigen::Vector3d(0.9, y, 1.5)}, 0.25};
  return h;
}

/// The walker and a bystander: six capsules standing still 2.5 m from the base (what an encounter
/// or a lab brings: the cycle tests every capsule).
HumanInput walker_and_bystander(double t_s) {
  HumanInput h = person(t_s);
  for (int k = 0; k < 6; ++k) {
    const double z = 0.3 + 0.25 * k;
    h.capsules.capsules[h.capsules.count++] =
        Capsule{Segment{Eigen::Vector3d(-2.5, 0.1 * k, z), Eigen::Vector3d(-2.5, 0.1 * k + 0.2, z + 0.2)}, 0.06};
  }
  return h;
}

void run_cycles(benchmark::State& state, safety::SupervisorParams params, HumanInput (*people)(double) = person) {
  LatencyRecorder rec(state);
  auto sup = std::make_unique<safety::Supervisor>(panda(), table1(), params);
  int cycle = 0;
  long stops = 0, evaluations = 0, cycles = 0;
  for (auto _ : state) {
    const double t0 = cycle * 0.005;
    const robot::JointState measured = sup->reference(t0);
    const HumanInput h = people(t0);
    rec.time([&] {
      const safety::CycleOutput& out = sup->step(t0, measured, h);
      stops += out.stop_engaged;
      evaluations += out.solver_iterations;
    });
    ++cycles;
    if (++cycle == 4000) {  // 20 s of task: start over
      state.PauseTiming();
      sup = std::make_unique<safety::Supervisor>(panda(), table1(), params);
      cycle = 0;
      state.ResumeTiming();
    }
  }
  state.counters["stops"] = static_cast<double>(stops);
  // RNEA calls of the stop-time search per cycle (Ipopt: iterations): independent of machine load.
  state.counters["solver_evals"] = static_cast<double>(evaluations) / static_cast<double>(std::max(cycles, 1L));
}

void BM_Cycle_Approach1_Exact(benchmark::State& state) { run_cycles(state, safety::SupervisorParams{}); }
BENCHMARK(BM_Cycle_Approach1_Exact);

void BM_Cycle_Approach1_Exact_WithBystander(benchmark::State& state) {
  run_cycles(state, safety::SupervisorParams{}, walker_and_bystander);
}
BENCHMARK(BM_Cycle_Approach1_Exact_WithBystander);

void BM_Cycle_Approach1_Ipopt(benchmark::State& state) {
  safety::SupervisorParams p;
  p.solver = safety::StopSolver::kIpopt;
  run_cycles(state, p);
}
BENCHMARK(BM_Cycle_Approach1_Ipopt);

void BM_Cycle_Approach2(benchmark::State& state) {
  safety::SupervisorParams p;
  p.approach = safety::Approach::kTentative;
  run_cycles(state, p);
}
BENCHMARK(BM_Cycle_Approach2);

void BM_Cycle_Approach3(benchmark::State& state) {
  safety::SupervisorParams p;
  p.approach = safety::Approach::kStaticIso;
  run_cycles(state, p);
}
BENCHMARK(BM_Cycle_Approach3);

}  // namespace
}  // namespace dynzone::bench

BENCHMARK_MAIN();
