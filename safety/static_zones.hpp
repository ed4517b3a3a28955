#pragma once
// Approach 3 (paper §4.1): static safety zones per ISO/TS 15066 clause 5.5.4 in its constant-speed
// form ([iso-ts-15066], docs/references.md), S_p = v_h (T_r + T_s) + v_r T_r + B + C + Z_d + Z_r, with the
// worst-case robot speed and the worst-case stop time t_s,wc:
//   S_h = v_h (t_r + t_s,wc)
//   S_r = v_r,max t_r
//   S_s = B = v_r,max t_s,wc / 2     (the stop trajectory from speed v covers v t_s / 2: its
//                                     minimum-jerk end lies at q_i + qd_i t_s / 2)
//   C + Z_d + Z_r = ξ                 (intrusion and sensing tolerances, as in eq. (1))
//   r_SZ = r_v + S_h + S_r + S_s + ξ
// v_r,max,k is the largest speed of capsule k's end-cap extreme points with every joint within its
// velocity limit: max |J(q) qd| over |qd_j| <= qd_max,j, which (|J qd| being convex in qd) lies at
// a vertex of that box, so the sign patterns are enumerated exactly; maximised over a seeded sample
// of configurations within the joint limits.

#include "robot/model.hpp"
#include "safety/separation.hpp"

#include <array>
#include <cstdint>

namespace dynzone::safety {

struct StaticZoneTerms {
  double v_robot_max_mps = 0.0;
  double t_stop_wc_s = 0.0;
  double r_v_m = 0.0;
  double S_h_m = 0.0;
  double S_r_m = 0.0;
  double S_s_m = 0.0;
  double xi_m = 0.0;
  double r_sz_m = 0.0;
};

/// Approach 3 per capsule (the default: each capsule its own worst-case speed and radius) or
/// uniform (one radius for all four, from the largest worst-case speed and the largest r_v, as the
/// paper states a single value).
enum class StaticZoneShape { kPerCapsule, kUniform };
const char* to_string(StaticZoneShape shape);

/// The four static zones. Throws std::invalid_argument for invalid params or t_stop_wc_s <= 0.
std::array<StaticZoneTerms, robot::kNumCapsules> static_zones(const robot::Model& model, const SeparationParams& params, double t_stop_wc_s,
                                                              int num_configurations = 20000, std::uint64_t seed = 1,
                                                              StaticZoneShape shape = StaticZoneShape::kPerCapsule);

}  // namespace dynzone::safety
