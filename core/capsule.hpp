#pragma once

// Capsules (sphere-swept segments), the shape of every body dynzone reasons about, and their
// geometry: closest points between segments and signed distances between capsules. Part of the
// shared vocabulary (core/): the robot's and the people's capsules, the zones, the renderer and
// the metrics all use these, and none of them needs the safety library for it. The robot is
// enclosed in 4 capsules and each person in 6 (the paper §4.3); every supervisor cycle checks
// all 24 pairs, so these functions are on the hot path.
//
// Frame: every point is a position in the robot base frame, in metres (p_BaseX_Base in monogram
// notation; the short names a_m, b_m below keep that frame implicit).
//
// Real-time contract: pure functions of their arguments, noexcept, no allocation, no locks, no
// global state; safe to call from any thread.
//
// Invalid input: a capsule with a non-finite endpoint or a negative or non-finite radius is
// invalid (Capsule::valid() is false). The distance functions never throw or abort on it:
//  - a non-finite (NaN or infinite) endpoint coordinate gives distance_m = NaN, in
//    closest_point_on_segment, closest_points and capsule_distance_m alike;
//  - a negative or non-finite radius gives capsule_distance_m = NaN;
//  - capsules_intersect() returns true whenever the distance is NaN, so bad data fails closed
//    (reads as a collision, which stops the robot). The supervisor should still check valid()
//    to report why it stopped.
// Coordinates are expected to be workspace-sized; beyond about 1e150 m the squared lengths
// overflow and the result is NaN or infinite.

#include <Eigen/Core>

namespace dynzone {

/// A line segment from a_m to b_m (base frame, metres). a_m == b_m is allowed: a point.
struct Segment {
  Eigen::Vector3d a_m;
  Eigen::Vector3d b_m;
};

/// A capsule: every point within radius_m of its axis segment (base frame, metres). A
/// zero-length axis is allowed (a sphere), and so is radius_m == 0 (a segment). Plain value
/// type: perception fills human capsules from skeletons, robot::Model places the robot's.
/// The axis is a Segment member rather than two loose points so that closest_points(c.axis, ...)
/// passes it by reference: building a temporary Segment per call costs more than the query
/// (measured on the development VM: 28 ns per call instead of 11 ns).
struct Capsule {
  Segment axis;
  double radius_m = 0.0;

  /// True if all six endpoint coordinates are finite and radius_m is finite and >= 0.
  [[nodiscard]] bool valid() const noexcept;
};

/// Closest point of a segment to a point.
struct PointSegmentClosest {
  double t;             ///< Parameter of q_m on the segment, in [0, 1]: q_m = a_m + t (b_m - a_m).
  Eigen::Vector3d q_m;  ///< Closest point on the segment (base frame).
  double distance_m;    ///< |p_m - q_m| >= 0, or NaN for non-finite input.
};

/// Closest points of two segments.
struct ClosestPoints {
  double s;             ///< Parameter of p_m on the first segment, in [0, 1].
  double t;             ///< Parameter of q_m on the second segment, in [0, 1].
  Eigen::Vector3d p_m;  ///< p_m = first.a_m + s (first.b_m - first.a_m) (base frame).
  Eigen::Vector3d q_m;  ///< q_m = second.a_m + t (second.b_m - second.a_m) (base frame).
  double distance_m;    ///< |p_m - q_m| >= 0, the segment–segment distance, or NaN.
};

/// Closest point on `segment` to `p_m`: the projection of p_m on the segment's line, clamped to
/// the segment. A zero-length segment returns t = 0, q_m = a_m.
[[nodiscard]] PointSegmentClosest closest_point_on_segment(const Eigen::Vector3d& p_m, const Segment& segment) noexcept;

/// Closest points between two segments: minimises |P(s) - Q(t)| over the unit square (s, t) in
/// [0, 1]^2, with P(s) = first.a_m + s d1 and Q(t) = second.a_m + t d2.
///
/// Algorithm: Ericson, Real-Time Collision Detection (2005), §5.1.9, ClosestPtSegmentSegment.
/// It minimises the convex quadratic |P(s) - Q(t)|^2 by clamping the s of the lines' closest
/// points to [0, 1], taking the best t for that s, and if t had to be clamped, the best s for
/// that t. One change keeps it accurate for nearly parallel segments: the lines' s is computed
/// as n·(d2 × r) / |n|^2, with n = d1 × d2 and r = first.a_m - second.a_m, instead of the
/// textbook (bf - ce) / (ae - b^2), whose denominator cancels catastrophically (at an angle of
/// 1e-9 rad, ae and b^2 agree to 18 digits; FCL 0.7, which uses it, is off by up to 2.5e-8 m
/// on the test pairs). Near parallel, s itself is ill-conditioned but the distance is not: it
/// varies with s only at the rate sin(angle) x length, so the result stays accurate down to
/// angles of 1e-15 rad.
///
/// Degenerate cases:
///  - Parallel and anti-parallel segments (d1 × d2 == 0), collinear ones included: the
///    minimiser is not unique when they overlap; s = 0 is tried first, as in Ericson, and the
///    returned pair is one of the minimising pairs.
///  - A zero-length segment is a point: the result is the point–segment solution (s or t = 0);
///    two zero-length segments give s = t = 0.
///  - Crossing segments give distance_m = 0 to rounding.
/// Accuracy: a few units of 1e-16 m for workspace-sized input. tests/safety/geometry_test.cpp
/// checks 1e-12 m against a brute-force oracle on 100,000 seeded random pairs, and FCL.
[[nodiscard]] ClosestPoints closest_points(const Segment& first, const Segment& second) noexcept;

/// Distance in the xy plane from the base's z axis to the segment's projection (metres): how near
/// a capsule's axis comes to the vertical axis of the robot, whatever the heights.
[[nodiscard]] double horizontal_distance_to_z_axis_m(const Segment& segment) noexcept;

/// Signed surface distance between two capsules: segment distance - first.radius_m -
/// second.radius_m (metres). Positive when apart, zero when touching, negative when
/// overlapping, when it is minus the penetration depth (the length of the shortest translation
/// that separates them). NaN if either capsule is invalid (see the top of this file).
[[nodiscard]] double capsule_distance_m(const Capsule& first, const Capsule& second) noexcept;

/// True if the capsules touch or overlap (capsule_distance_m <= 0), and also true if the
/// distance is NaN, i.e. for invalid input: fail closed.
[[nodiscard]] bool capsules_intersect(const Capsule& first, const Capsule& second) noexcept;

}  // namespace dynzone
