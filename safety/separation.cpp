#include "safety/separation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dynzone::safety {
namespace {

using robot::kNumCapsules;

/// Velocities of the points that bound capsule k's motion, at one instant.
struct CapsuleMotion {
  Segment axis;              // segment end points in the base frame
  Eigen::Vector3d v_a, v_b;  // velocities of the bounding points (end-cap tips or segment ends)
  Eigen::Vector3d w;         // angular velocity of the link
};

struct Kinematics {
  std::array<CapsuleMotion, kNumCapsules> capsules;
};

Kinematics capsule_motion(const robot::Model& model, const robot::JointState& s, DirectedSpeed mode) {
  robot::LinkPoses poses;
  robot::LinkVelocities vel;
  robot::forward_kinematics(model, s.q_rad, s.qd_radps, poses, vel);
  Kinematics out;
  for (int k = 0; k < kNumCapsules; ++k) {
    const robot::CapsuleSpec& c = model.capsules[k];
    Eigen::Vector3d a = c.a_Link_m, b = c.b_Link_m;
    if (mode != DirectedSpeed::kConservative) {  // end caps (directed or undirected)
      const Eigen::Vector3d ab = b - a;
      const double length = ab.norm();
      // A zero-length capsule is a sphere: its bound is the centre's speed plus the rotation.
      if (length > 0.0) {
        a -= c.radius_m * ab / length;
        b += c.radius_m * ab / length;
      }
    }
    const Eigen::Isometry3d& X = poses.X_BaseLink[c.link];
    out.capsules[k].axis = Segment{X * c.a_Link_m, X * c.b_Link_m};
    out.capsules[k].v_a = robot::point_velocity(poses, vel, c.link, a);
    out.capsules[k].v_b = robot::point_velocity(poses, vel, c.link, b);
    out.capsules[k].w = vel.w_Base_radps[c.link];
  }
  return out;
}

double full_speed(const CapsuleMotion& m, double r_v, DirectedSpeed mode) {
  const double v = std::max(m.v_a.norm(), m.v_b.norm());
  return mode == DirectedSpeed::kConservative ? v + r_v * m.w.norm() : v;
}

double directed_speed(const CapsuleMotion& m, const Eigen::Vector3d& delta_unit, double r_v, DirectedSpeed mode) {
  const double v = std::max(std::abs(m.v_a.dot(delta_unit)), std::abs(m.v_b.dot(delta_unit)));
  return mode == DirectedSpeed::kConservative ? v + r_v * m.w.cross(delta_unit).norm() : v;
}

}  // namespace

const char* to_string(DirectedSpeed mode) {
  switch (mode) {
    case DirectedSpeed::kEndCaps:
      return "end-caps";
    case DirectedSpeed::kConservative:
      return "conservative";
    case DirectedSpeed::kUndirected:
      return "undirected";
  }
  return "unknown";
}

void SeparationParams::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!(t_reaction_s > 0.0) || !std::isfinite(t_reaction_s)) fail("t_reaction_s = " + std::to_string(t_reaction_s) + " must be > 0");
  if (!(v_human_mps >= 0.0) || !std::isfinite(v_human_mps)) fail("v_human_mps = " + std::to_string(v_human_mps) + " must be >= 0");
  if (!(xi_m >= 0.0) || !std::isfinite(xi_m)) fail("xi_m = " + std::to_string(xi_m) + " must be >= 0");
  if (directed_speed != DirectedSpeed::kEndCaps && directed_speed != DirectedSpeed::kConservative &&
      directed_speed != DirectedSpeed::kUndirected)
    fail("directed_speed must be end-caps, conservative or undirected");
  if (num_reaction_samples < 2) fail("num_reaction_samples = " + std::to_string(num_reaction_samples) + " must be >= 2");
}

Zones compute_zones(const robot::Model& model, const SeparationParams& params, const TrajectoryView& reference, double t0_s,
                    const robot::Quintic& stop, double t_stop_s, int num_stop_samples, const HumanCapsules& human) {
  Zones zones;
  const DirectedSpeed mode = params.directed_speed;
  // A bad count is the caller's to report (the supervisor stops); never read past the array.
  const int n_human = std::clamp(human.count, 0, kMaxHumanCapsules);

  // (2): travel along the reference during the reaction time.
  std::array<double, kNumCapsules> S_r{}, S_s{};
  std::array<double, kNumCapsules> previous{};
  std::array<Segment, kNumCapsules> axis_now;
  const int n_r = params.num_reaction_samples;
  const double dt_r = params.t_reaction_s / (n_r - 1);
  for (int j = 0; j < n_r; ++j) {
    const Kinematics kin = capsule_motion(model, reference.at(t0_s + j * dt_r), mode);
    if (j == 0)
      for (int k = 0; k < kNumCapsules; ++k) axis_now[k] = kin.capsules[k].axis;
    for (int k = 0; k < kNumCapsules; ++k) {
      const double v = full_speed(kin.capsules[k], model.capsules[k].radius_m, mode);
      if (j > 0) S_r[k] += 0.5 * (v + previous[k]) * dt_r;
      previous[k] = v;
    }
  }

  // (3) with (9): travel along the stop trajectory toward a human who walks at v_h along δ.
  std::array<Eigen::Vector3d, kNumCapsules> human_shift;
  for (auto& d : human_shift) d.setZero();
  // The nearest human capsule to each robot capsule: a segment lies in the ball about its middle of
  // radius half its length, so a capsule whose bound cannot beat the nearest so far is skipped
  // (exactly the same choice; a non-finite bound is never skipped).
  std::array<Eigen::Vector3d, kMaxHumanCapsules> human_middle;
  std::array<double, kMaxHumanCapsules> human_half_length{};
  for (int h = 0; h < n_human; ++h) {
    human_middle[h] = 0.5 * (human.capsules[h].axis.a_m + human.capsules[h].axis.b_m);
    human_half_length[h] = 0.5 * (human.capsules[h].axis.b_m - human.capsules[h].axis.a_m).norm();
  }
  const double dt_s = t_stop_s / (num_stop_samples - 1);
  for (int j = 0; j < num_stop_samples; ++j) {
    const Kinematics kin = capsule_motion(model, stop.at(j * dt_s), mode);
    for (int k = 0; k < kNumCapsules; ++k) {
      const CapsuleMotion& m = kin.capsules[k];
      const double r_v = model.capsules[k].radius_m;
      double v = full_speed(m, r_v, mode);
      if (n_human > 0 && mode != DirectedSpeed::kUndirected) {
        ClosestPoints best{0.0, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0};
        double best_gap = std::numeric_limits<double>::infinity();
        const Eigen::Vector3d robot_middle = 0.5 * (m.axis.a_m + m.axis.b_m);
        const double robot_half_length = 0.5 * (m.axis.b_m - m.axis.a_m).norm();
        for (int h = 0; h < n_human; ++h) {
          const double bound = (robot_middle - human_middle[h] - human_shift[k]).norm() - robot_half_length - human_half_length[h] -
                               human.capsules[h].radius_m;
          if (bound >= best_gap) continue;
          const Segment moved{human.capsules[h].axis.a_m + human_shift[k], human.capsules[h].axis.b_m + human_shift[k]};
          const ClosestPoints cp = closest_points(m.axis, moved);
          const double gap = cp.distance_m - human.capsules[h].radius_m;
          if (gap < best_gap) best_gap = gap, best = cp;
        }
        const Eigen::Vector3d delta = best.q_m - best.p_m;  // robot -> human
        const double length = delta.norm();
        if (length > 1e-9 && std::isfinite(length)) {
          const Eigen::Vector3d unit = delta / length;
          v = directed_speed(m, unit, r_v, mode);
          if (j + 1 < num_stop_samples) human_shift[k] -= unit * (params.v_human_mps * dt_s);
        }
      }
      if (j > 0) S_s[k] += 0.5 * (v + previous[k]) * dt_s;
      previous[k] = v;
    }
  }

  const double S_h = params.v_human_mps * (params.t_reaction_s + t_stop_s);
  for (int k = 0; k < kNumCapsules; ++k) {
    ZoneTerms& z = zones[k];
    z.r_v_m = model.capsules[k].radius_m;
    z.S_r_m = S_r[k];
    z.S_s_m = S_s[k];
    z.S_h_m = S_h;
    z.r_sz_m = z.r_v_m + S_h + S_r[k] + S_s[k] + params.xi_m;
    z.zone = Capsule{axis_now[k], z.r_sz_m};
  }
  return zones;
}

ZoneCheck check_zones(const Zones& zones, const HumanCapsules& human) {
  ZoneCheck out;
  const int n_human = std::clamp(human.count, 0, kMaxHumanCapsules);
  out.zone_clearance_m = std::numeric_limits<double>::infinity();
  out.min_distance_m = std::numeric_limits<double>::infinity();
  // A segment lies in the ball about its middle of radius half its length, so the distance of two
  // axes is at least the distance of their middles minus both half-lengths. A pair whose bound
  // cannot beat the best clearance and the best distance found so far cannot change the result
  // (ties keep the first pair, as the full search does), so its exact distance is skipped. A
  // non-finite input makes the bound NaN: never skipped, it fails closed below.
  std::array<Eigen::Vector3d, kMaxHumanCapsules> middle;
  std::array<double, kMaxHumanCapsules> half_length{};
  for (int h = 0; h < n_human; ++h) {
    middle[h] = 0.5 * (human.capsules[h].axis.a_m + human.capsules[h].axis.b_m);
    half_length[h] = 0.5 * (human.capsules[h].axis.b_m - human.capsules[h].axis.a_m).norm();
  }
  for (int k = 0; k < kNumCapsules; ++k) {
    const Segment& zone_axis = zones[k].zone.axis;
    const Eigen::Vector3d zone_middle = 0.5 * (zone_axis.a_m + zone_axis.b_m);
    const double zone_half_length = 0.5 * (zone_axis.b_m - zone_axis.a_m).norm();
    for (int h = 0; h < n_human; ++h) {
      const double bound = (zone_middle - middle[h]).norm() - zone_half_length - half_length[h];
      if (bound - zones[k].r_sz_m - human.capsules[h].radius_m >= out.zone_clearance_m &&
          bound - zones[k].r_v_m - human.capsules[h].radius_m >= out.min_distance_m)
        continue;
      const double axis_distance = closest_points(zones[k].zone.axis, human.capsules[h].axis).distance_m;
      const double clearance = axis_distance - zones[k].r_sz_m - human.capsules[h].radius_m;
      const double distance = axis_distance - zones[k].r_v_m - human.capsules[h].radius_m;
      // A non-finite input fails closed: it counts as touching.
      if (std::isnan(clearance)) {
        out.intersect = true;
        out.robot_capsule = k;
        out.human_capsule = h;
        out.zone_clearance_m = std::numeric_limits<double>::quiet_NaN();
        return out;
      }
      if (clearance < out.zone_clearance_m) {
        out.zone_clearance_m = clearance;
        out.robot_capsule = k;
        out.human_capsule = h;
      }
      out.min_distance_m = std::min(out.min_distance_m, distance);
    }
  }
  out.intersect = out.zone_clearance_m <= 0.0;
  return out;
}

}  // namespace dynzone::safety
