// Protective separation distance terms against a brute-force oracle: the same definitions
// integrated independently on a 20x denser time grid, with the human moved step by step.
#include "safety/separation.hpp"

#include "robot/kinematics.hpp"
#include "robot/trajectory.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace dynzone::safety {
namespace {

using robot::JointState;
using robot::Vector7d;
using test::panda;

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d* closest) {
  const Eigen::Vector3d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  *closest = a + t * ab;
  return (*closest - p).norm();
}

/// Brute-force closest points of two segments: a dense parameter scan (oracle, not fast).
std::pair<Eigen::Vector3d, Eigen::Vector3d> closest_brute(const Segment& s1, const Segment& s2) {
  double best = 1e300;
  std::pair<Eigen::Vector3d, Eigen::Vector3d> out;
  for (int i = 0; i <= 400; ++i) {
    const Eigen::Vector3d p = s1.a_m + (i / 400.0) * (s1.b_m - s1.a_m);
    Eigen::Vector3d q;
    const double d = point_segment_distance(p, s2.a_m, s2.b_m, &q);
    if (d < best) best = d, out = {p, q};
  }
  return out;
}

/// The end-cap tip velocities of capsule k and its axis, by finite differences of positions.
struct Tips {
  Segment axis;
  Eigen::Vector3d v_a, v_b;
};
Tips tips(const robot::Quintic& traj, double t, int k) {
  const robot::CapsuleSpec& c = panda().capsules[k];
  const Eigen::Vector3d u = (c.b_Link_m - c.a_Link_m).normalized();
  auto at = [&](double tt) {
    const robot::LinkPoses p = robot::forward_kinematics(panda(), traj.at(tt).q_rad);
    const Eigen::Isometry3d& X = p.X_BaseLink[c.link];
    return std::array<Eigen::Vector3d, 4>{X * (c.a_Link_m - c.radius_m * u), X * (c.b_Link_m + c.radius_m * u), X * c.a_Link_m,
                                          X * c.b_Link_m};
  };
  const double h = 1e-6;
  const auto plus = at(t + h), minus = at(t - h), now = at(t);
  return Tips{Segment{now[2], now[3]}, (plus[0] - minus[0]) / (2 * h), (plus[1] - minus[1]) / (2 * h)};
}

TEST(Separation, TermsMatchABruteForceIntegration) {
  std::mt19937_64 rng(61);
  SeparationParams params;
  for (int trial = 0; trial < 20; ++trial) {
    JointState a, b;
    a.q_rad = test::random_q(rng);
    b.q_rad = a.q_rad + 0.5 * (test::random_q(rng) - a.q_rad);
    a.qd_radps = 0.3 * test::random_qd(rng);
    const robot::Quintic reference(a, b, 2.0);
    const double t0 = 0.7, t_stop = 0.2;
    const robot::Quintic stop = robot::stop_trajectory(reference.at(t0 + params.t_reaction_s), t_stop);
    HumanCapsules human;
    human.count = 2;
    human.capsules[0] = Capsule{Segment{Eigen::Vector3d(1.0, 0.5, 0.3), Eigen::Vector3d(1.0, 0.5, 1.5)}, 0.2};
    human.capsules[1] = Capsule{Segment{Eigen::Vector3d(1.0, 0.5, 1.4), Eigen::Vector3d(0.6, 0.3, 1.2)}, 0.06};
    const Zones zones = compute_zones(panda(), params, TrajectoryView{&reference, nullptr, 0.0}, t0, stop, t_stop, 50, human);

    for (int k = 0; k < robot::kNumCapsules; ++k) {
      // (2) on 60 intervals.
      double S_r = 0.0;
      const int n_r = 60;
      for (int j = 0; j <= n_r; ++j) {
        const Tips m = tips(reference, t0 + params.t_reaction_s * j / n_r, k);
        const double v = std::max(m.v_a.norm(), m.v_b.norm());
        S_r += (j == 0 || j == n_r ? 0.5 : 1.0) * v * params.t_reaction_s / n_r;
      }
      // (3) with (9) on 1000 intervals, the human walking toward the capsule along δ.
      double S_s = 0.0;
      Eigen::Vector3d shift = Eigen::Vector3d::Zero();
      const int n_s = 1000;
      for (int j = 0; j <= n_s; ++j) {
        const double dt = t_stop / n_s;
        const Tips m = tips(stop, j * dt, k);
        double best_gap = 1e300;
        Eigen::Vector3d delta = Eigen::Vector3d::Zero();
        for (int h = 0; h < human.count; ++h) {
          const Segment moved{human.capsules[h].axis.a_m + shift, human.capsules[h].axis.b_m + shift};
          const auto [p, q] = closest_brute(m.axis, moved);
          const double gap = (q - p).norm() - human.capsules[h].radius_m;
          if (gap < best_gap) best_gap = gap, delta = (q - p).normalized();
        }
        const double v = std::max(std::abs(m.v_a.dot(delta)), std::abs(m.v_b.dot(delta)));
        S_s += (j == 0 || j == n_s ? 0.5 : 1.0) * v * dt;
        shift -= delta * params.v_human_mps * dt;
      }
      EXPECT_NEAR(zones[k].S_r_m, S_r, 1e-4 + 1e-3 * S_r) << "trial " << trial << " capsule " << k;
      // K = 50 samples against 1000: a few per cent on a curved speed profile.
      EXPECT_NEAR(zones[k].S_s_m, S_s, 2e-3 + 0.03 * S_s) << "trial " << trial << " capsule " << k;
      EXPECT_DOUBLE_EQ(zones[k].S_h_m, params.v_human_mps * (params.t_reaction_s + t_stop));
    }
  }
}

TEST(Separation, ConservativeIsNeverSmallerThanEndCaps) {
  // Same δ(t) for both (it depends on positions only), and pointwise |ȧ_e·δ̂| <= |ȧ·δ̂| + r_v |ω×δ̂|.
  std::mt19937_64 rng(62);
  SeparationParams endcaps, conservative;
  conservative.directed_speed = DirectedSpeed::kConservative;
  HumanCapsules human;
  human.count = 1;
  human.capsules[0] = Capsule{Segment{Eigen::Vector3d(0.8, -0.4, 0.3), Eigen::Vector3d(0.8, -0.4, 1.5)}, 0.2};
  for (int trial = 0; trial < 50; ++trial) {
    JointState s;
    s.q_rad = test::random_q(rng);
    s.qd_radps = test::random_qd(rng);
    const robot::Quintic stop = robot::stop_trajectory(s, 0.25);
    const TrajectoryView ref{&stop, nullptr, 0.0};
    const Zones a = compute_zones(panda(), endcaps, ref, 0.0, stop, 0.25, 50, human);
    const Zones b = compute_zones(panda(), conservative, ref, 0.0, stop, 0.25, 50, human);
    for (int k = 0; k < robot::kNumCapsules; ++k) {
      EXPECT_GE(b[k].S_s_m, a[k].S_s_m - 1e-12) << "trial " << trial << " capsule " << k;
      EXPECT_GE(b[k].S_r_m, a[k].S_r_m - 1e-12) << "trial " << trial << " capsule " << k;
    }
  }
}

TEST(Separation, ConservativeSpeedBoundsEveryPointOfTheCapsule) {
  // The bound max(|v_a·δ̂|, |v_b·δ̂|) + r_v |ω×δ̂| against the directed speed of random surface points.
  std::mt19937_64 rng(64);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vector7d q = test::random_q(rng), qd = test::random_qd(rng);
    robot::LinkPoses poses;
    robot::LinkVelocities vel;
    robot::forward_kinematics(panda(), q, qd, poses, vel);
    const int k = trial % robot::kNumCapsules;
    const robot::CapsuleSpec& c = panda().capsules[k];
    const Eigen::Vector3d delta = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d w = vel.w_Base_radps[c.link];
    const double bound = std::max(std::abs(robot::point_velocity(poses, vel, c.link, c.a_Link_m).dot(delta)),
                                  std::abs(robot::point_velocity(poses, vel, c.link, c.b_Link_m).dot(delta))) +
                         c.radius_m * w.cross(delta).norm();
    for (int n = 0; n < 50; ++n) {
      const Eigen::Vector3d offset = c.radius_m * unit(rng) * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d p = c.a_Link_m + unit(rng) * (c.b_Link_m - c.a_Link_m) + offset;
      EXPECT_LE(std::abs(robot::point_velocity(poses, vel, c.link, p).dot(delta)), bound + 1e-12);
    }
  }
}

TEST(Separation, CheckZonesAgainstBruteForce) {
  std::mt19937_64 rng(63);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    Zones zones{};
    for (auto& z : zones) {
      z.zone = Capsule{Segment{Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng))}, 0.0};
      z.r_v_m = 0.1;
      z.r_sz_m = 0.1 + 0.3 * (u(rng) + 1.0);
      z.zone.radius_m = z.r_sz_m;
    }
    HumanCapsules human;
    human.count = 1 + trial % kMaxHumanCapsules;
    for (int h = 0; h < human.count; ++h)
      human.capsules[h] =
          Capsule{Segment{Eigen::Vector3d(2 * u(rng), 2 * u(rng), u(rng)), Eigen::Vector3d(2 * u(rng), 2 * u(rng), u(rng))}, 0.1};
    bool touching = false;
    for (const auto& z : zones)
      for (int h = 0; h < human.count; ++h) {
        const auto [p, q] = closest_brute(z.zone.axis, human.capsules[h].axis);
        touching |= (q - p).norm() < z.r_sz_m + human.capsules[h].radius_m - 1e-3;
      }
    const ZoneCheck c = check_zones(zones, human);
    if (touching) {
      EXPECT_TRUE(c.intersect) << "trial " << trial;
    }
    if (!c.intersect) {
      EXPECT_GT(c.zone_clearance_m, 0.0);
    }
  }
  HumanCapsules bad;
  bad.count = 1;
  bad.capsules[0] = Capsule{Segment{Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d(0, 0, 1)}, 0.1};
  EXPECT_TRUE(check_zones(Zones{}, bad).intersect) << "a NaN human must count as touching";
}

TEST(Separation, CheckZonesEqualsTheFullSearchOverEveryPair) {
  // The pruned search must give exactly what testing every pair gives: the same tightest pair
  // (the first of equals), clearance and distance. Capsules near and far, some touching (seeded).
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.0, 0.3);
  for (int trial = 0; trial < 3000; ++trial) {
    const double spread = 1.0 + trial % 4;
    Zones zones{};
    for (auto& z : zones) {
      z.zone = Capsule{Segment{Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng))}, 0.0};
      z.r_v_m = r(rng);
      z.r_sz_m = z.r_v_m + r(rng);
      z.zone.radius_m = z.r_sz_m;
    }
    HumanCapsules human;
    human.count = 1 + trial % kMaxHumanCapsules;
    for (int h = 0; h < human.count; ++h) {
      const Eigen::Vector3d a = spread * Eigen::Vector3d(u(rng), u(rng), u(rng));
      human.capsules[h] =
          Capsule{Segment{a, trial % 5 == 0 ? a : Eigen::Vector3d(a + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng)))}, r(rng)};
    }
    ZoneCheck full;
    full.zone_clearance_m = full.min_distance_m = std::numeric_limits<double>::infinity();
    for (int k = 0; k < robot::kNumCapsules; ++k)
      for (int h = 0; h < human.count; ++h) {
        const double d = closest_points(zones[k].zone.axis, human.capsules[h].axis).distance_m;
        if (d - zones[k].r_sz_m - human.capsules[h].radius_m < full.zone_clearance_m) {
          full.zone_clearance_m = d - zones[k].r_sz_m - human.capsules[h].radius_m;
          full.robot_capsule = k;
          full.human_capsule = h;
        }
        full.min_distance_m = std::min(full.min_distance_m, d - zones[k].r_v_m - human.capsules[h].radius_m);
      }
    const ZoneCheck c = check_zones(zones, human);
    ASSERT_EQ(c.zone_clearance_m, full.zone_clearance_m) << "trial " << trial;
    ASSERT_EQ(c.min_distance_m, full.min_distance_m) << "trial " << trial;
    ASSERT_EQ(c.robot_capsule, full.robot_capsule) << "trial " << trial;
    ASSERT_EQ(c.human_capsule, full.human_capsule) << "trial " << trial;
    ASSERT_EQ(c.intersect, full.zone_clearance_m <= 0.0) << "trial " << trial;
  }
}

TEST(Separation, RejectsBadParameters) {
  SeparationParams p;
  p.num_reaction_samples = 1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.v_human_mps = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.t_reaction_s = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::safety
