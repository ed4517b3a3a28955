#include "safety/static_zones.hpp"

#include "robot/kinematics.hpp"

#include <cmath>
#include <random>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace dynzone::safety {

const char* to_string(StaticZoneShape shape) { return shape == StaticZoneShape::kUniform ? "uniform" : "per-capsule"; }

std::array<StaticZoneTerms, robot::kNumCapsules> static_zones(const robot::Model& model, const SeparationParams& params, double t_stop_wc_s,
                                                              int num_configurations, std::uint64_t seed, StaticZoneShape shape) {
  params.validate();
  if (!(t_stop_wc_s > 0.0)) throw std::invalid_argument("t_stop_wc_s = " + std::to_string(t_stop_wc_s) + " must be > 0");
  if (num_configurations < 1) throw std::invalid_argument("num_configurations must be >= 1");
  std::array<double, robot::kNumCapsules> v_max{};
  std::mt19937_64 rng(seed);
  for (int n = 0; n < num_configurations; ++n) {
    robot::Vector7d q;
    for (int i = 0; i < robot::kNumJoints; ++i)
      q[i] = std::uniform_real_distribution<double>(model.limits.q_min_rad[i], model.limits.q_max_rad[i])(rng);
    const robot::LinkPoses poses = robot::forward_kinematics(model, q);
    for (int k = 0; k < robot::kNumCapsules; ++k) {
      const robot::CapsuleSpec& c = model.capsules[k];
      const Eigen::Vector3d axis = (c.b_Link_m - c.a_Link_m).normalized();
      for (const Eigen::Vector3d& p_Link :
           {Eigen::Vector3d(c.a_Link_m - c.radius_m * axis), Eigen::Vector3d(c.b_Link_m + c.radius_m * axis)}) {
        const Eigen::Vector3d p = poses.X_BaseLink[c.link] * p_Link;
        // |J qd| is convex in qd, so its maximum over the box |qd_j| <= qd_max,j is at a vertex:
        // enumerate the sign patterns (Gray code: one column flips per step).
        std::array<Eigen::Vector3d, robot::kNumJoints> column;
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        for (int j = 1; j <= c.link; ++j) {
          column[j - 1] =
              model.limits.qd_max_radps[j - 1] * poses.X_BaseLink[j].linear().col(2).cross(p - poses.X_BaseLink[j].translation());
          v += column[j - 1];
        }
        std::array<bool, robot::kNumJoints> negative{};
        double best = v.squaredNorm();
        for (unsigned gray = 1; gray < (1u << c.link); ++gray) {
          const int flip = __builtin_ctz(gray);
          v += (negative[flip] ? 2.0 : -2.0) * column[flip];
          negative[flip] = !negative[flip];
          best = std::max(best, v.squaredNorm());
        }
        v_max[k] = std::max(v_max[k], std::sqrt(best));
      }
    }
  }
  std::array<double, robot::kNumCapsules> r_v{};
  for (int k = 0; k < robot::kNumCapsules; ++k) r_v[k] = model.capsules[k].radius_m;
  if (shape == StaticZoneShape::kUniform) {
    v_max.fill(*std::max_element(v_max.begin(), v_max.end()));
    r_v.fill(*std::max_element(r_v.begin(), r_v.end()));
  }
  std::array<StaticZoneTerms, robot::kNumCapsules> out;
  for (int k = 0; k < robot::kNumCapsules; ++k) {
    StaticZoneTerms& z = out[k];
    z.v_robot_max_mps = v_max[k];
    z.t_stop_wc_s = t_stop_wc_s;
    z.r_v_m = r_v[k];
    z.S_h_m = params.v_human_mps * (params.t_reaction_s + t_stop_wc_s);
    z.S_r_m = v_max[k] * params.t_reaction_s;
    z.S_s_m = v_max[k] * t_stop_wc_s / 2.0;
    z.xi_m = params.xi_m;
    z.r_sz_m = z.r_v_m + z.S_h_m + z.S_r_m + z.S_s_m + z.xi_m;
  }
  return out;
}

}  // namespace dynzone::safety
