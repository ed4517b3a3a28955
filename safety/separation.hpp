#pragma once
// Protective separation distance per robot capsule and the safety zones (paper eqs. (1)–(5), (9)).
//
// For robot capsule k, at the current time t0:
//   S_r,k = ∫_{t0}^{t0+t_r} v_r,k(t) dt            (2)  the capsule's travel along its reference
//   S_s,k = ∫_{t0+t_r}^{t0+t_r+t_s} v_δ,k(t) dt     (3)  its travel along the stop trajectory,
//           directed at the human (9)
//   S_h   = v_h (t_r + t_s)                         (4)
//   S_p,k = S_h + S_r,k + S_s,k + ξ                 (1)
//   r_SZ,k = r_v,k + S_p,k                          (5)
// v_r,k is the larger speed of the capsule's two end-cap extreme points a_e = a − r_v û and
// b_e = b + r_v û (û the unit axis): the points of the capsule farthest along its axis, fixed in
// the link frame. v_δ,k(t) = max(|ȧ_e · δ̂(t)|, |ḃ_e · δ̂(t)|), where δ(t) is the minimum-distance
// segment between the capsule (posed by the stop trajectory at t) and the human, and the human is
// moved toward the robot along δ at v_h during the stop (paper Fig. 3). With the `conservative`
// directed-speed option the bound covers every point of the capsule instead of the end caps:
// max(|ȧ · δ̂|, |ḃ · δ̂|) + r_v |ω × δ̂| with a, b the segment end points and ω the link's angular
// velocity. Without a human, or when the capsule already touches the human (no direction), v_δ
// is the full end-cap speed; with the `undirected` option it always is (the paper introduces the
// directed speed as Approach 1's contribution, so Approach 2 uses the undirected one by default). Integrals use the trapezoidal rule on the
// sample times.
//
// Real-time contract: no allocation, no exceptions, no I/O.

#include "robot/kinematics.hpp"
#include "robot/trajectory.hpp"
#include "core/human_input.hpp"

#include <array>

namespace dynzone::safety {

enum class DirectedSpeed {
  kEndCaps,       ///< The paper's eq. (9): the end-cap extreme points.
  kConservative,  ///< Bounds every point of the capsule (adds the rotational term).
  kUndirected,    ///< No direction: the full end-cap speed (Approach 2 as the paper presents it).
};
const char* to_string(DirectedSpeed mode);

struct SeparationParams {
  double t_reaction_s = 0.005;   ///< Reaction time t_r = supervisor period (paper §4.3).
  double v_human_mps = 1.6;      ///< Human speed v_h (ISO/TS 15066, ISO 13855).
  double xi_m = 0.0;             ///< Uncertainty term ξ of eq. (1), including calibration error; >= 0.
  int num_reaction_samples = 3;  ///< Sample times of (2) over [t0, t0 + t_r]; >= 2.
  DirectedSpeed directed_speed = DirectedSpeed::kEndCaps;

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// One robot capsule's zone and the terms it is made of.
struct ZoneTerms {
  Capsule zone;  ///< The robot capsule's axis with radius r_SZ.
  double r_v_m = 0.0;
  double S_r_m = 0.0;
  double S_s_m = 0.0;
  double S_h_m = 0.0;
  double r_sz_m = 0.0;
};
using Zones = std::array<ZoneTerms, robot::kNumCapsules>;

/// A joint trajectory to evaluate at absolute times: a quintic started at t_start_s, or a way-point
/// trajectory (its own time axis shifted by t_start_s). Exactly one pointer is set.
struct TrajectoryView {
  const robot::Quintic* quintic = nullptr;
  const robot::WaypointTrajectory* waypoints = nullptr;
  double t_start_s = 0.0;
  robot::JointState at(double t_s) const { return quintic ? quintic->at(t_s - t_start_s) : waypoints->at(t_s - t_start_s); }
};

/// Computes the four safety zones. `reference` is the trajectory the robot tracks over
/// [t0, t0 + t_r]; `stop` the stop trajectory that would start at t0 + t_r, lasting t_stop_s and
/// sampled at num_stop_samples times.
Zones compute_zones(const robot::Model& model, const SeparationParams& params, const TrajectoryView& reference, double t0_s,
                    const robot::Quintic& stop, double t_stop_s, int num_stop_samples, const HumanCapsules& human);

/// Result of the 4 x n intersection tests between zones and human capsules.
struct ZoneCheck {
  bool intersect = false;  ///< Some zone touches some human capsule (or the input is not finite).
  int robot_capsule = -1;  ///< The pair with the smallest zone clearance.
  int human_capsule = -1;
  double zone_clearance_m = 0.0;  ///< Segment distance − r_SZ − r_h of that pair (< 0: intersecting).
  double min_distance_m = 0.0;    ///< Smallest surface distance between robot capsules (r_v) and the human.
};
ZoneCheck check_zones(const Zones& zones, const HumanCapsules& human);

}  // namespace dynzone::safety
