#pragma once
// Test support: the shipped Panda model, loaded once, and seeded random robot states.

#include "robot/model.hpp"
#include "robot/trajectory.hpp"

#include <random>
#include <string>

namespace dynzone::test {

/// Number of random cases of the heavy oracle tests: the full count normally, a tenth under the
/// sanitizers, which look for memory errors rather than numbers.
#ifdef DYNZONE_SANITIZE
inline constexpr int kOracleScale = 10;
#else
inline constexpr int kOracleScale = 1;
#endif
inline constexpr int oracle_cases(int full) { return full / kOracleScale; }

inline std::string data_path(const std::string& relative) { return std::string(DYNZONE_DATA_DIR) + "/" + relative; }
inline std::string third_party_path(const std::string& relative) { return std::string(DYNZONE_THIRD_PARTY_DIR) + "/" + relative; }

inline const robot::Model& panda() {
  static const robot::Model model = robot::load_model(data_path("robots/panda.urdf"), data_path("robots/panda_params.yaml"));
  return model;
}

/// Uniform within [lo, hi] per joint.
inline robot::Vector7d uniform(std::mt19937_64& rng, const robot::Vector7d& lo, const robot::Vector7d& hi) {
  robot::Vector7d v;
  for (int i = 0; i < robot::kNumJoints; ++i) v[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
  return v;
}
inline robot::Vector7d random_q(std::mt19937_64& rng) { return uniform(rng, panda().limits.q_min_rad, panda().limits.q_max_rad); }
inline robot::Vector7d random_qd(std::mt19937_64& rng) { return uniform(rng, -panda().limits.qd_max_radps, panda().limits.qd_max_radps); }
inline robot::Vector7d random_qdd(std::mt19937_64& rng) {
  return uniform(rng, -panda().limits.qdd_max_radps2, panda().limits.qdd_max_radps2);
}

/// A start state for a stop: positions and velocities within the limits, accelerations up to a
/// fifth of them (at the full limits most stops are infeasible).
inline robot::JointState random_stop_start(std::mt19937_64& rng) {
  robot::JointState s;
  s.q_rad = random_q(rng);
  s.qd_radps = random_qd(rng);
  s.qdd_radps2 = 0.2 * random_qdd(rng);
  return s;
}

}  // namespace dynzone::test
