// Capsule geometry benchmarks: our segment–segment and capsule–capsule distances against FCL's
// capsule–capsule distance (its public fcl::distance and its bare kernel) on the same random
// pairs, and the supervisor's per-cycle check of 4 robot against 6 human capsules.
//
// Each benchmark iteration times one sample with steady_clock and reports, besides Google
// Benchmark's mean, the percentiles of the per-call time over all samples as counters p50_ns,
// p99_ns and p99.9_ns. A sample is one full 4 x 6 check, or 16 single distance calls: one call
// (12-25 ns) is shorter than a clock read (BM_Clock, about 27 ns), which is why this file does
// not use bench/support/latency.hpp's per-call timing. Results and command: bench/README.md.
#include "core/capsule.hpp"

#include <benchmark/benchmark.h>
#include <fcl/fcl.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace dynzone {
namespace {

using Eigen::Vector3d;
using Clock = std::chrono::steady_clock;

constexpr int kPairs = 4096;         // enough to defeat branch-predictor memorisation, fits in L2
constexpr int kCallsPerSample = 16;  // amortises the clock reads over several calls
constexpr int kScenes = 256;

double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53; }
Vector3d uniform_in_cube(std::mt19937_64& rng, double half_width_m) {
  return {uniform(rng, -half_width_m, half_width_m), uniform(rng, -half_width_m, half_width_m), uniform(rng, -half_width_m, half_width_m)};
}
Vector3d unit_vector(std::mt19937_64& rng) {
  for (;;) {
    const Vector3d v = uniform_in_cube(rng, 1.0);
    if (v.squaredNorm() > 1e-2 && v.squaredNorm() <= 1.0) return v.normalized();
  }
}

// Random capsules the size of robot links and human limbs, within 1.5 m of the base.
std::vector<Capsule> random_capsules(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Capsule> capsules;
  for (int i = 0; i < count; ++i) {
    const Vector3d a_m = uniform_in_cube(rng, 1.5);
    const double length_m = uniform(rng, 0.05, 0.6);
    const Vector3d b_m = a_m + length_m * unit_vector(rng);
    capsules.push_back({{a_m, b_m}, uniform(rng, 0.03, 0.2)});
  }
  return capsules;
}

// FCL's capsule: centred on its frame's origin, axis along the frame's z, total axis length lz.
struct FclCapsule {
  fcl::Capsuled shape;
  fcl::Transform3d X_BaseCapsule;
};
FclCapsule to_fcl(const Capsule& c) {
  const Vector3d axis = c.axis.b_m - c.axis.a_m;
  fcl::Transform3d X_BaseCapsule = fcl::Transform3d::Identity();
  X_BaseCapsule.translation() = 0.5 * (c.axis.a_m + c.axis.b_m);
  if (axis.squaredNorm() > 0.0) {
    X_BaseCapsule.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
  }
  return {fcl::Capsuled(c.radius_m, axis.norm()), X_BaseCapsule};
}

double fcl_kernel_distance_m(const FclCapsule& first, const FclCapsule& second) {
  double distance_m = 0.0;
  Vector3d p_m;
  Vector3d q_m;
  fcl::detail::capsuleCapsuleDistance(first.shape, first.X_BaseCapsule, second.shape, second.X_BaseCapsule, &distance_m, &p_m, &q_m);
  return distance_m;
}

double percentile(std::vector<double>& values, double fraction) {
  const auto k = static_cast<std::ptrdiff_t>(fraction * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

// Runs `call(i)` for i = 0, 1, 2, ... in samples of calls_per_sample and reports per-call
// percentiles over the samples.
template <typename Call>
void run_sampled(benchmark::State& state, int calls_per_sample, Call&& call) {
  std::vector<double> sample_ns;
  sample_ns.reserve(static_cast<std::size_t>(state.max_iterations));
  int i = 0;
  for (auto _ : state) {
    const Clock::time_point start = Clock::now();
    for (int k = 0; k < calls_per_sample; ++k) call(i++);
    const Clock::time_point stop = Clock::now();
    sample_ns.push_back(std::chrono::duration<double, std::nano>(stop - start).count() / calls_per_sample);
  }
  state.SetItemsProcessed(state.iterations() * calls_per_sample);
  state.counters["p50_ns"] = percentile(sample_ns, 0.50);
  state.counters["p99_ns"] = percentile(sample_ns, 0.99);
  state.counters["p99.9_ns"] = percentile(sample_ns, 0.999);
}

void BM_Clock(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(Clock::now());
}

void BM_SegmentDistance_Ours(benchmark::State& state) {
  const std::vector<Capsule> capsules = random_capsules(2 * kPairs, 1);
  run_sampled(state, kCallsPerSample, [&](int i) {
    const int k = 2 * (i % kPairs);
    benchmark::DoNotOptimize(closest_points(capsules[k].axis, capsules[k + 1].axis).distance_m);
  });
}

void BM_CapsuleDistance_Ours(benchmark::State& state) {
  const std::vector<Capsule> capsules = random_capsules(2 * kPairs, 1);
  run_sampled(state, kCallsPerSample, [&](int i) {
    const int k = 2 * (i % kPairs);
    benchmark::DoNotOptimize(capsule_distance_m(capsules[k], capsules[k + 1]));
  });
}

void BM_CapsuleDistance_FclKernel(benchmark::State& state) {
  std::vector<FclCapsule> capsules;
  for (const Capsule& c : random_capsules(2 * kPairs, 1)) capsules.push_back(to_fcl(c));
  run_sampled(state, kCallsPerSample, [&](int i) {
    const int k = 2 * (i % kPairs);
    benchmark::DoNotOptimize(fcl_kernel_distance_m(capsules[k], capsules[k + 1]));
  });
}

void BM_CapsuleDistance_FclDistance(benchmark::State& state) {
  std::vector<FclCapsule> capsules;
  for (const Capsule& c : random_capsules(2 * kPairs, 1)) capsules.push_back(to_fcl(c));
  const fcl::DistanceRequestd request;  // the default dispatches to the analytic capsule kernel
  run_sampled(state, kCallsPerSample, [&](int i) {
    const int k = 2 * (i % kPairs);
    fcl::DistanceResultd result;
    fcl::distance(&capsules[k].shape, capsules[k].X_BaseCapsule, &capsules[k + 1].shape, capsules[k + 1].X_BaseCapsule, request, result);
    benchmark::DoNotOptimize(result.min_distance);
  });
}

// A scene: a Panda-like chain of 4 link capsules from the base and a standing human of 6
// capsules (torso, head, two upper arms, two forearms) 0.3 to 1.2 m away, arms in random poses.
constexpr std::size_t kRobotCapsules = 4;
constexpr std::size_t kHumanCapsules = 6;
struct Scene {
  std::array<Capsule, kRobotCapsules> robot;
  std::array<Capsule, kHumanCapsules> human;
};

std::vector<Scene> random_scenes(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Scene> scenes;
  for (int n = 0; n < count; ++n) {
    Scene scene;
    const double link_lengths_m[kRobotCapsules] = {0.333, 0.316, 0.384, 0.2};
    const double link_radii_m[kRobotCapsules] = {0.11, 0.09, 0.08, 0.07};
    Vector3d joint_m = Vector3d::Zero();
    for (std::size_t i = 0; i < kRobotCapsules; ++i) {
      Vector3d direction = i == 0 ? Vector3d::UnitZ() : unit_vector(rng);
      direction.z() = std::abs(direction.z());
      const Vector3d next_m = joint_m + link_lengths_m[i] * direction;
      scene.robot[i] = {{joint_m, next_m}, link_radii_m[i]};
      joint_m = next_m;
    }
    const double bearing_rad = uniform(rng, -M_PI, M_PI);
    const double range_m = uniform(rng, 0.3, 1.2);
    const Vector3d feet_m(range_m * std::cos(bearing_rad), range_m * std::sin(bearing_rad), 0.0);
    const Vector3d side = Vector3d(-std::sin(bearing_rad), std::cos(bearing_rad), 0.0);
    const Vector3d neck_m = feet_m + Vector3d(0, 0, 1.45);
    scene.human[0] = {{feet_m + Vector3d(0, 0, 0.9), neck_m}, 0.17};
    scene.human[1] = {{neck_m + Vector3d(0, 0, 0.1), neck_m + Vector3d(0, 0, 0.3)}, 0.12};
    for (std::size_t arm = 0; arm < 2; ++arm) {
      const Vector3d shoulder_m = neck_m + (arm == 0 ? 0.2 : -0.2) * side;
      const Vector3d elbow_m = shoulder_m + 0.3 * unit_vector(rng);
      const Vector3d hand_m = elbow_m + 0.3 * unit_vector(rng);
      scene.human[2 + arm] = {{shoulder_m, elbow_m}, 0.06};
      scene.human[4 + arm] = {{elbow_m, hand_m}, 0.05};
    }
    scenes.push_back(scene);
  }
  return scenes;
}

// The supervisor's question each cycle: the smallest robot–human capsule distance, and whether
// any pair touches (failing closed on NaN, as capsules_intersect does).
template <typename Distance>
std::pair<double, bool> check_all_pairs(Distance&& distance_m) {
  double min_distance_m = std::numeric_limits<double>::infinity();
  bool any_intersect = false;
  for (std::size_t r = 0; r < kRobotCapsules; ++r) {
    for (std::size_t h = 0; h < kHumanCapsules; ++h) {
      const double d_m = distance_m(r, h);
      min_distance_m = std::min(min_distance_m, d_m);
      any_intersect = any_intersect || !(d_m > 0.0);
    }
  }
  return {min_distance_m, any_intersect};
}

void BM_RobotHumanCheck_Ours(benchmark::State& state) {
  const std::vector<Scene> scenes = random_scenes(kScenes, 2);
  run_sampled(state, 1, [&](int i) {
    const Scene& scene = scenes[static_cast<std::size_t>(i % kScenes)];
    benchmark::DoNotOptimize(
        check_all_pairs([&](std::size_t r, std::size_t h) { return capsule_distance_m(scene.robot[r], scene.human[h]); }));
  });
}

void BM_RobotHumanCheck_FclKernel(benchmark::State& state) {
  // Per scene: the robot's capsules, then the human's.
  std::vector<std::vector<FclCapsule>> fcl_scenes;
  for (const Scene& scene : random_scenes(kScenes, 2)) {
    std::vector<FclCapsule>& converted = fcl_scenes.emplace_back();
    for (const Capsule& c : scene.robot) converted.push_back(to_fcl(c));
    for (const Capsule& c : scene.human) converted.push_back(to_fcl(c));
  }
  run_sampled(state, 1, [&](int i) {
    const std::vector<FclCapsule>& scene = fcl_scenes[static_cast<std::size_t>(i % kScenes)];
    benchmark::DoNotOptimize(
        check_all_pairs([&](std::size_t r, std::size_t h) { return fcl_kernel_distance_m(scene[r], scene[kRobotCapsules + h]); }));
  });
}

BENCHMARK(BM_Clock);
BENCHMARK(BM_SegmentDistance_Ours);
BENCHMARK(BM_CapsuleDistance_Ours);
BENCHMARK(BM_CapsuleDistance_FclKernel);
BENCHMARK(BM_CapsuleDistance_FclDistance);
BENCHMARK(BM_RobotHumanCheck_Ours);
BENCHMARK(BM_RobotHumanCheck_FclKernel);

}  // namespace
}  // namespace dynzone

BENCHMARK_MAIN();
