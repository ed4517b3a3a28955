// Tests for core/capsule: explicit degenerate cases with analytic answers, then 100,000
// seeded random segment pairs checked against two oracles that share no code with the
// implementation: a brute-force nested golden-section search, and FCL's capsule–capsule distance.
#include "core/capsule.hpp"

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace dynzone {
namespace {

using Eigen::Vector3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The hot-path contract: none of these may throw (Eigen's constructors are not noexcept, hence
// declval rather than temporaries).
static_assert(noexcept(closest_points(std::declval<const Segment&>(), std::declval<const Segment&>())));
static_assert(noexcept(closest_point_on_segment(std::declval<const Vector3d&>(), std::declval<const Segment&>())));
static_assert(noexcept(capsule_distance_m(std::declval<const Capsule&>(), std::declval<const Capsule&>())));
static_assert(noexcept(capsules_intersect(std::declval<const Capsule&>(), std::declval<const Capsule&>())));

// Checks the invariants every result must satisfy, whatever the input.
void expect_consistent(const Segment& first, const Segment& second, const ClosestPoints& c) {
  EXPECT_GE(c.s, 0.0);
  EXPECT_LE(c.s, 1.0);
  EXPECT_GE(c.t, 0.0);
  EXPECT_LE(c.t, 1.0);
  const double scale = 1.0 + first.a_m.norm() + first.b_m.norm() + second.a_m.norm() + second.b_m.norm();
  EXPECT_LE((c.p_m - (first.a_m + c.s * (first.b_m - first.a_m))).norm(), 1e-15 * scale);
  EXPECT_LE((c.q_m - (second.a_m + c.t * (second.b_m - second.a_m))).norm(), 1e-15 * scale);
  EXPECT_DOUBLE_EQ(c.distance_m, (c.p_m - c.q_m).norm());
}

// ---------------------------------------------------------------------------------------------
// Point–segment

TEST(GeometryPointSegment, ProjectsInsideAndClampsOutside) {
  const Segment segment{{0, 0, 0}, {2, 0, 0}};
  const PointSegmentClosest inside = closest_point_on_segment({0.5, 1, 0}, segment);
  EXPECT_DOUBLE_EQ(inside.t, 0.25);
  EXPECT_DOUBLE_EQ(inside.distance_m, 1.0);
  EXPECT_EQ(inside.q_m, Vector3d(0.5, 0, 0));

  const PointSegmentClosest before = closest_point_on_segment({-3, 4, 0}, segment);
  EXPECT_EQ(before.t, 0.0);
  EXPECT_DOUBLE_EQ(before.distance_m, 5.0);

  const PointSegmentClosest after = closest_point_on_segment({5, 0, 4}, segment);
  EXPECT_EQ(after.t, 1.0);
  EXPECT_DOUBLE_EQ(after.distance_m, 5.0);
}

TEST(GeometryPointSegment, ZeroLengthSegmentIsItsEndpoint) {
  const PointSegmentClosest c = closest_point_on_segment({1, 2, 2}, Segment{{0, 0, 0}, {0, 0, 0}});
  EXPECT_EQ(c.t, 0.0);
  EXPECT_EQ(c.q_m, Vector3d::Zero());
  EXPECT_DOUBLE_EQ(c.distance_m, 3.0);
}

TEST(GeometryPointSegment, NonFiniteInputGivesNaN) {
  for (const double bad : {kNaN, kInf, -kInf}) {
    for (int endpoint = 0; endpoint < 3; ++endpoint) {
      Vector3d p_m(0.5, 1, 0);
      Segment segment{{0, 0, 0}, {1, 0, 0}};
      Vector3d* points[] = {&p_m, &segment.a_m, &segment.b_m};
      points[endpoint]->x() = bad;
      SCOPED_TRACE(::testing::Message() << "point " << endpoint << " x = " << bad);
      EXPECT_TRUE(std::isnan(closest_point_on_segment(p_m, segment).distance_m));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Segment–segment, explicit cases with analytic distances

struct Case {
  const char* name;
  Segment first;
  Segment second;
  double distance_m;
};

TEST(GeometrySegments, DegenerateAndSpecialCases) {
  const double angle = 1e-9;  // nearly parallel: second segment rotated by 1 nrad about z
  const Case cases[] = {
      {"parallel overlapping", {{0, 0, 0}, {2, 0, 0}}, {{1, 1, 0}, {3, 1, 0}}, 1.0},
      {"parallel disjoint", {{0, 0, 0}, {1, 0, 0}}, {{4, 4, 0}, {6, 4, 0}}, 5.0},
      {"parallel, one inside the other", {{0, 0, 0}, {4, 0, 0}}, {{1, 0, 2}, {2, 0, 2}}, 2.0},
      {"anti-parallel overlapping", {{0, 0, 0}, {2, 0, 0}}, {{3, 0, 1}, {1, 0, 1}}, 1.0},
      {"anti-parallel disjoint", {{0, 0, 0}, {1, 0, 0}}, {{7, 0, 4}, {4, 0, 4}}, 5.0},
      {"collinear overlapping", {{0, 0, 0}, {2, 0, 0}}, {{1, 0, 0}, {3, 0, 0}}, 0.0},
      {"collinear disjoint", {{0, 0, 0}, {1, 0, 0}}, {{3.5, 0, 0}, {2.5, 0, 0}}, 1.5},
      {"collinear end to end", {{0, 0, 0}, {1, 0, 0}}, {{1, 0, 0}, {2, 0, 0}}, 0.0},
      {"first zero length", {{1, 1, 0}, {1, 1, 0}}, {{0, 0, 0}, {2, 0, 0}}, 1.0},
      {"second zero length", {{0, 0, 0}, {2, 0, 0}}, {{-3, 4, 0}, {-3, 4, 0}}, 5.0},
      {"both zero length", {{1, 2, 3}, {1, 2, 3}}, {{1, 2, 5}, {1, 2, 5}}, 2.0},
      {"both zero length, same point", {{1, 2, 3}, {1, 2, 3}}, {{1, 2, 3}, {1, 2, 3}}, 0.0},
      {"crossing", {{-1, 0, 0}, {1, 0, 0}}, {{0, -1, 0}, {0, 1, 0}}, 0.0},
      {"crossing at an angle", {{0, 0, 0}, {2, 2, 2}}, {{2, 0, 0}, {0, 2, 2}}, 0.0},
      {"skew, interior closest points", {{-1, 0, 0}, {1, 0, 0}}, {{0, -1, 3}, {0, 1, 3}}, 3.0},
      {"skew, endpoint to interior", {{0, 0, 0}, {1, 0, 0}}, {{3, -1, 4}, {3, 1, 4}}, std::hypot(2.0, 4.0)},
      {"skew, endpoint to endpoint", {{0, 0, 0}, {1, 0, 0}}, {{2, 2, 0}, {2, 2, 5}}, std::sqrt(5.0)},
      {"T junction, touching", {{-1, 0, 0}, {1, 0, 0}}, {{0.3, 0, 0}, {0.3, 0, 1}}, 0.0},
      {"nearly parallel, 1e-9 rad, closest at the far end",
       {{0, 0, 0}, {1, 0, 0}},
       {{0, 1, 0}, {std::cos(angle), 1 + std::sin(angle), 0}},
       1.0},
      {"nearly parallel, 1e-9 rad, offset out of plane",
       {{0, 0, 0}, {1, 0, 0}},
       {{0, -std::sin(angle), 0.5}, {std::cos(angle), 0, 0.5}},
       0.5},
      {"nearly parallel, 1e-9 rad, crossing in projection",
       {{0, 0, 0}, {1, 0, 0}},
       {{0, -0.5 * std::sin(angle), 0.25}, {std::cos(angle), 0.5 * std::sin(angle), 0.25}},
       0.25},
      {"nearly anti-parallel, 1e-9 rad", {{0, 0, 0}, {1, 0, 0}}, {{std::cos(angle), 1 + std::sin(angle), 0}, {0, 1, 0}}, 1.0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    for (const bool swap : {false, true}) {
      const Segment& first = swap ? c.second : c.first;
      const Segment& second = swap ? c.first : c.second;
      const ClosestPoints result = closest_points(first, second);
      EXPECT_NEAR(result.distance_m, c.distance_m, 1e-15) << (swap ? "swapped" : "as given");
      expect_consistent(first, second, result);
    }
  }
}

TEST(GeometrySegments, ParallelOverlapReturnsAPairInTheOverlap) {
  const ClosestPoints c = closest_points(Segment{{0, 0, 0}, {2, 0, 0}}, Segment{{1, 1, 0}, {3, 1, 0}});
  EXPECT_GE(c.p_m.x(), 1.0);
  EXPECT_LE(c.p_m.x(), 2.0);
  EXPECT_DOUBLE_EQ(c.p_m.x(), c.q_m.x());
}

TEST(GeometrySegments, NonFiniteEndpointGivesNaN) {
  const Segment good{{0, 0, 0}, {1, 0, 0}};
  for (const double bad : {kNaN, kInf, -kInf}) {
    for (int endpoint = 0; endpoint < 4; ++endpoint) {
      for (const int axis : {0, 1}) {
        Segment first = good;
        Segment second{{0, 1, 0}, {1, 1, 1}};
        Vector3d* points[] = {&first.a_m, &first.b_m, &second.a_m, &second.b_m};
        (*points[endpoint])[axis] = bad;
        SCOPED_TRACE(::testing::Message() << "endpoint " << endpoint << " axis " << axis << " = " << bad);
        EXPECT_TRUE(std::isnan(closest_points(first, second).distance_m));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Capsules

TEST(GeometryCapsules, SignedDistanceAndIntersection) {
  const Capsule lying{{{0, 0, 0}, {1, 0, 0}}, 0.1};
  const Capsule apart{{{0, 1, 0}, {1, 1, 0}}, 0.2};
  EXPECT_DOUBLE_EQ(capsule_distance_m(lying, apart), 0.7);
  EXPECT_FALSE(capsules_intersect(lying, apart));

  const Capsule touching{{{0.5, 0.3, -1}, {0.5, 0.3, 1}}, 0.2};  // axes 0.3 apart, radii sum 0.3
  EXPECT_NEAR(capsule_distance_m(lying, touching), 0.0, 1e-16);
  const Capsule exactly_touching{{{2, 0, 0}, {3, 0, 0}}, 0.9};  // 1.0 between axes, radii sum 1.0
  EXPECT_EQ(capsule_distance_m(lying, exactly_touching), 0.0);
  EXPECT_TRUE(capsules_intersect(lying, exactly_touching));

  const Capsule overlapping{{{0.5, 0.05, -1}, {0.5, 0.05, 1}}, 0.2};
  EXPECT_DOUBLE_EQ(capsule_distance_m(lying, overlapping), -0.25);
  EXPECT_TRUE(capsules_intersect(lying, overlapping));

  const Capsule sphere{{{0, 0, 3}, {0, 0, 3}}, 0.5};
  EXPECT_DOUBLE_EQ(capsule_distance_m(sphere, lying), 2.4);
}

TEST(GeometryCapsules, InvalidInputIsDetectedAndFailsClosed) {
  const Capsule good{{{0, 0, 0}, {1, 0, 0}}, 0.1};
  const Capsule far{{{0, 5, 0}, {1, 5, 0}}, 0.1};
  EXPECT_TRUE(good.valid());
  EXPECT_TRUE((Capsule{{{0, 0, 0}, {0, 0, 0}}, 0.0}).valid());

  Capsule nan_endpoint = far;
  nan_endpoint.axis.b_m.z() = kNaN;
  Capsule inf_endpoint = far;
  inf_endpoint.axis.a_m.x() = kInf;
  Capsule negative_radius = far;
  negative_radius.radius_m = -0.01;
  Capsule nan_radius = far;
  nan_radius.radius_m = kNaN;
  Capsule inf_radius = far;
  inf_radius.radius_m = kInf;

  for (const Capsule& bad : {nan_endpoint, inf_endpoint, negative_radius, nan_radius, inf_radius}) {
    SCOPED_TRACE(::testing::Message() << bad.axis.a_m.transpose() << " | " << bad.axis.b_m.transpose() << " | r " << bad.radius_m);
    EXPECT_FALSE(bad.valid());
    EXPECT_TRUE(std::isnan(capsule_distance_m(good, bad)));
    EXPECT_TRUE(std::isnan(capsule_distance_m(bad, good)));
    EXPECT_TRUE(capsules_intersect(good, bad));
    EXPECT_TRUE(capsules_intersect(bad, good));
  }
}

// ---------------------------------------------------------------------------------------------
// Random pairs against oracles

// Uniform double in [0, 1) from the top 53 bits: unlike std::uniform_real_distribution, the
// sequence is the same with every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }
double log_uniform(std::mt19937_64& rng, double lo, double hi) { return std::exp(uniform(rng, std::log(lo), std::log(hi))); }
Vector3d uniform_in_cube(std::mt19937_64& rng, double half_width) {
  return {uniform(rng, -half_width, half_width), uniform(rng, -half_width, half_width), uniform(rng, -half_width, half_width)};
}
Vector3d unit_vector(std::mt19937_64& rng) {
  for (;;) {
    const Vector3d v = uniform_in_cube(rng, 1.0);
    if (v.squaredNorm() > 1e-2 && v.squaredNorm() <= 1.0) return v.normalized();
  }
}
Vector3d perpendicular_unit(std::mt19937_64& rng, const Vector3d& u) {
  for (;;) {
    const Vector3d v = unit_vector(rng).cross(u);
    if (v.squaredNorm() > 1e-2) return v.normalized();
  }
}

// Pair families: the generic one, then one per hard case of the algorithm, so that each of them
// gets thousands of random instances instead of a handful of hand-picked ones.
enum class Family { kGeneric, kNearlyParallel, kParallel, kCrossing, kShort, kWorkspace, kCount };
constexpr const char* kFamilyNames[] = {"generic",           "nearly parallel", "parallel/collinear", "crossing/nearly crossing",
                                        "zero-length/short", "workspace-sized"};

struct RandomPair {
  Family family;
  Segment first;
  Segment second;
};

RandomPair random_pair(std::mt19937_64& rng, Family family) {
  const Vector3d p1 = uniform_in_cube(rng, 1.0);
  switch (family) {
    case Family::kGeneric:
      return {family, {p1, uniform_in_cube(rng, 1.0)}, {uniform_in_cube(rng, 1.0), uniform_in_cube(rng, 1.0)}};
    case Family::kNearlyParallel: {
      // Second direction at an angle from 1e-15 to 1e-1 rad to the first, either sense. Half the
      // pairs are offset from 1e-6 to 1 m, partly along the common direction; the other half
      // cross in projection inside both segments, 1e-12 to 1 m apart, so that the closest points
      // are interior, where the line–line solution is worst conditioned.
      // (Every random draw is its own statement: the evaluation order of operands is unspecified.)
      const Vector3d u1 = unit_vector(rng);
      const double angle = log_uniform(rng, 1e-15, 1e-1);
      const Vector3d u2 = Eigen::AngleAxisd(angle, perpendicular_unit(rng, u1)) * u1;
      const double sense = uniform01(rng) < 0.5 ? -1.0 : 1.0;
      const double length1_m = uniform(rng, 0.05, 2.0);
      const double length2_m = uniform(rng, 0.05, 2.0);
      if (uniform01(rng) < 0.5) {
        const double along_m = uniform(rng, -1.0, 1.0);
        const double across_m = log_uniform(rng, 1e-6, 1.0);
        const Vector3d p2 = p1 + along_m * u1 + across_m * perpendicular_unit(rng, u1);
        return {family, {p1, p1 + length1_m * u1}, {p2, p2 + sense * length2_m * u2}};
      }
      const double s = uniform01(rng);
      const double t = uniform01(rng);
      const double gap_m = log_uniform(rng, 1e-12, 1.0);
      const Vector3d crossing2_m = p1 + gap_m * u1.cross(u2).normalized();
      const Vector3d d2 = sense * length2_m * u2;
      return {family, {p1 - s * length1_m * u1, p1 + (1 - s) * length1_m * u1}, {crossing2_m - t * d2, crossing2_m + (1 - t) * d2}};
    }
    case Family::kParallel: {
      const Vector3d d1 = uniform_in_cube(rng, 1.0);
      const double offset_m = uniform01(rng) < 0.3 ? 0.0 : uniform(rng, 0.0, 1.0);  // 0: collinear
      const double along = uniform(rng, -2.0, 2.0);
      const Vector3d p2 = p1 + along * d1 + offset_m * perpendicular_unit(rng, d1.normalized());
      return {family, {p1, p1 + d1}, {p2, p2 + uniform(rng, -2.0, 2.0) * d1}};
    }
    case Family::kCrossing: {
      // Both segments pass through (or, half the time, within 1e-9 to 1e-3 m of) a common point.
      const Vector3d d1 = uniform_in_cube(rng, 1.0);
      const Vector3d d2 = uniform_in_cube(rng, 1.0);
      const double s = uniform01(rng);
      const double t = uniform01(rng);
      Vector3d gap = Vector3d::Zero();
      if (uniform01(rng) < 0.5) {
        const double gap_m = log_uniform(rng, 1e-9, 1e-3);
        gap = gap_m * unit_vector(rng);
      }
      return {family, {p1 - s * d1, p1 + (1 - s) * d1}, {p1 + gap - t * d2, p1 + gap + (1 - t) * d2}};
    }
    case Family::kShort: {
      // One or both segments of zero length or from 1e-12 to 1e-3 m long.
      const auto short_segment = [&rng](const Vector3d& a) -> Segment {
        if (uniform01(rng) < 0.5) return {a, a};
        const double length_m = log_uniform(rng, 1e-12, 1e-3);
        return {a, a + length_m * unit_vector(rng)};
      };
      const Vector3d p2 = uniform_in_cube(rng, 1.0);
      const int which = static_cast<int>(rng() % 3);
      const Segment first = which == 1 ? Segment{p1, uniform_in_cube(rng, 1.0)} : short_segment(p1);
      const Segment second = which == 2 ? Segment{p2, uniform_in_cube(rng, 1.0)} : short_segment(p2);
      return {family, first, second};
    }
    case Family::kWorkspace: {
      // Robot-link-sized and human-limb-sized capsule axes within 1.5 m of the base.
      const Vector3d a1 = uniform_in_cube(rng, 0.8);
      const Vector3d a2 = uniform_in_cube(rng, 1.5);
      const double length1_m = uniform(rng, 0.05, 0.4);
      const Vector3d u1 = unit_vector(rng);
      const double length2_m = uniform(rng, 0.1, 0.6);
      const Vector3d u2 = unit_vector(rng);
      return {family, {a1, a1 + length1_m * u1}, {a2, a2 + length2_m * u2}};
    }
    case Family::kCount:
      break;
  }
  return {family, {p1, p1}, {p1, p1}};
}

std::vector<RandomPair> random_pairs(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<RandomPair> pairs;
  pairs.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    pairs.push_back(random_pair(rng, static_cast<Family>(i % static_cast<int>(Family::kCount))));
  }
  return pairs;
}

constexpr int kRandomPairs = 100'000;
constexpr std::uint64_t kSeed = 20240613;

// Minimises a convex function over [0, 1] by golden-section search; returns the argument.
// 90 steps shrink the bracket by 0.618^90 < 1e-18, below double resolution on [0, 1].
template <typename F>
double golden_section_argmin(F&& f) {
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double lo = 0.0;
  double hi = 1.0;
  double x1 = hi - inv_phi * (hi - lo);
  double x2 = lo + inv_phi * (hi - lo);
  double f1 = f(x1);
  double f2 = f(x2);
  for (int i = 0; i < 90; ++i) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - inv_phi * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + inv_phi * (hi - lo);
      f2 = f(x2);
    }
  }
  // The bracket ends are candidates too: the minimum is often exactly at s or t = 0 or 1.
  double best_x = x1;
  double best_f = f1;
  for (const double x : {x2, lo, hi, 0.0, 1.0}) {
    const double fx = f(x);
    if (fx < best_f) {
      best_f = fx;
      best_x = x;
    }
  }
  return best_x;
}

// Brute-force oracle, independent of the implementation's algebra: |P(s) - Q(t)| is convex in
// (s, t) (a norm of an affine map), so m(s) = min_t |P(s) - Q(t)| is convex too, and nested
// golden-section searches (outer on s, inner on t) find the global minimum on [0, 1]^2.
double brute_force_distance_m(const Segment& first, const Segment& second) {
  const auto point = [](const Segment& segment, double u) -> Vector3d { return segment.a_m + u * (segment.b_m - segment.a_m); };
  const auto inner = [&](double s) {
    const Vector3d p = point(first, s);
    const double t = golden_section_argmin([&](double u) { return (p - point(second, u)).squaredNorm(); });
    return (p - point(second, t)).squaredNorm();
  };
  return std::sqrt(inner(golden_section_argmin(inner)));
}

// FCL's capsule: centred on its frame's origin, axis along the frame's z, total axis length lz.
double fcl_capsule_distance_m(const Capsule& first, const Capsule& second) {
  const auto shape = [](const Capsule& c) {
    const Vector3d axis = c.axis.b_m - c.axis.a_m;
    fcl::Transform3d X_BaseCapsule = fcl::Transform3d::Identity();
    X_BaseCapsule.translation() = 0.5 * (c.axis.a_m + c.axis.b_m);
    if (axis.squaredNorm() > 0.0) {
      X_BaseCapsule.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
    }
    return std::make_pair(fcl::Capsuled(c.radius_m, axis.norm()), X_BaseCapsule);
  };
  const auto [shape1, X_BaseCapsule1] = shape(first);
  const auto [shape2, X_BaseCapsule2] = shape(second);
  // The default request dispatches to FCL's analytic capsule–capsule kernel, which is already
  // signed. enable_signed_distance = true would switch to GJK/EPA (libccd), good to only ~1e-7 m.
  const fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&shape1, X_BaseCapsule1, &shape2, X_BaseCapsule2, request, result);
  return result.min_distance;
}

struct ErrorStats {
  double max_error_m = 0.0;
  int worst_index = -1;
  void add(double error_m, int index) {
    if (!(error_m <= max_error_m)) {
      max_error_m = error_m;
      worst_index = index;
    }
  }
};

TEST(GeometryOracle, RandomPairsMatchBruteForce) {
  // The oracle's value is the distance of a real pair of points, so it can only err upwards;
  // the implementation must match it within kTolerance_m and may not be more than rounding
  // below it.
  constexpr double kTolerance_m = 1e-12;
  const std::vector<RandomPair> pairs = random_pairs(kRandomPairs, kSeed);
  ErrorStats stats[static_cast<int>(Family::kCount)];
  for (int i = 0; i < kRandomPairs; ++i) {
    const RandomPair& pair = pairs[static_cast<std::size_t>(i)];
    const ClosestPoints ours = closest_points(pair.first, pair.second);
    const double oracle_m = brute_force_distance_m(pair.first, pair.second);
    const double swapped_m = closest_points(pair.second, pair.first).distance_m;
    stats[static_cast<int>(pair.family)].add(std::abs(ours.distance_m - oracle_m), i);
    const auto reproduce = [&] {
      return ::testing::Message() << "pair " << i << " (" << kFamilyNames[static_cast<int>(pair.family)] << "): first "
                                  << pair.first.a_m.transpose().format(Eigen::FullPrecision) << " -> "
                                  << pair.first.b_m.transpose().format(Eigen::FullPrecision) << ", second "
                                  << pair.second.a_m.transpose().format(Eigen::FullPrecision) << " -> "
                                  << pair.second.b_m.transpose().format(Eigen::FullPrecision);
    };
    ASSERT_NEAR(ours.distance_m, oracle_m, kTolerance_m) << reproduce();
    ASSERT_NEAR(swapped_m, ours.distance_m, kTolerance_m) << reproduce();
    ASSERT_GE(ours.s, 0.0) << reproduce();
    ASSERT_LE(ours.s, 1.0) << reproduce();
    ASSERT_GE(ours.t, 0.0) << reproduce();
    ASSERT_LE(ours.t, 1.0) << reproduce();
  }
  for (int f = 0; f < static_cast<int>(Family::kCount); ++f) {
    std::printf("brute force, %-24s max |ours - oracle| = %.3g m (pair %d)\n", kFamilyNames[f], stats[f].max_error_m, stats[f].worst_index);
  }
}

TEST(GeometryOracle, RandomCapsulesMatchFcl) {
  // FCL 0.7 implements the textbook Ericson algorithm, whose (ae - b^2) denominator cancels for
  // nearly parallel segments: it agrees with us to kAgree_m on well-conditioned pairs and to
  // kFclAccuracy_m (what it achieves on these pairs: 2.5e-8 m) on all. Where the two differ by
  // more than kAgree_m, the brute-force oracle must side with us.
  constexpr double kAgree_m = 1e-12;
  constexpr double kFclAccuracy_m = 1e-7;
  const std::vector<RandomPair> pairs = random_pairs(kRandomPairs, kSeed);
  std::mt19937_64 rng(kSeed + 1);
  ErrorStats stats[static_cast<int>(Family::kCount)];
  int disagreements[static_cast<int>(Family::kCount)] = {};
  for (int i = 0; i < kRandomPairs; ++i) {
    const RandomPair& pair = pairs[static_cast<std::size_t>(i)];
    const double radius1_m = uniform(rng, 0.0, 0.3);
    const double radius2_m = uniform(rng, 0.0, 0.3);
    const Capsule first{pair.first, radius1_m};
    const Capsule second{pair.second, radius2_m};
    const double ours_m = capsule_distance_m(first, second);
    const double fcl_m = fcl_capsule_distance_m(first, second);
    const int family = static_cast<int>(pair.family);
    stats[family].add(std::abs(ours_m - fcl_m), i);
    const auto reproduce = [&] {
      return ::testing::Message() << "pair " << i << " (" << kFamilyNames[family] << "): first "
                                  << pair.first.a_m.transpose().format(Eigen::FullPrecision) << " -> "
                                  << pair.first.b_m.transpose().format(Eigen::FullPrecision) << " r " << radius1_m << ", second "
                                  << pair.second.a_m.transpose().format(Eigen::FullPrecision) << " -> "
                                  << pair.second.b_m.transpose().format(Eigen::FullPrecision) << " r " << radius2_m;
    };
    ASSERT_NEAR(ours_m, fcl_m, kFclAccuracy_m) << reproduce();
    if (std::abs(ours_m - fcl_m) > kAgree_m) {
      ++disagreements[family];
      const double oracle_m = brute_force_distance_m(pair.first, pair.second) - radius1_m - radius2_m;
      ASSERT_NEAR(ours_m, oracle_m, kAgree_m) << "FCL " << fcl_m << ", " << reproduce();
    }
    ASSERT_EQ(capsules_intersect(first, second), ours_m <= 0.0) << reproduce();
  }
  for (int f = 0; f < static_cast<int>(Family::kCount); ++f) {
    std::printf("FCL,         %-24s max |ours - FCL|    = %.3g m (pair %d), %d pairs > %.0e m\n", kFamilyNames[f], stats[f].max_error_m,
                stats[f].worst_index, disagreements[f], kAgree_m);
  }
}

}  // namespace
}  // namespace dynzone
