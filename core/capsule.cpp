#include "core/capsule.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace dynzone {
namespace {

double clamp01(double x) noexcept { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

double clamped_ratio(double numerator, double denominator) noexcept { return denominator > 0.0 ? clamp01(numerator / denominator) : 0.0; }

// |delta|, or NaN unless `sum_of_squares` (a sum of squared input differences) is finite: a
// non-finite input must not come out as a plausible distance, and the clamps can turn an
// infinite parameter into 0 or 1.
double norm_if_finite(const Eigen::Vector3d& delta, double sum_of_squares) noexcept {
  return std::isfinite(sum_of_squares) ? delta.norm() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

bool Capsule::valid() const noexcept { return axis.a_m.allFinite() && axis.b_m.allFinite() && std::isfinite(radius_m) && radius_m >= 0.0; }

PointSegmentClosest closest_point_on_segment(const Eigen::Vector3d& p_m, const Segment& segment) noexcept {
  const Eigen::Vector3d d = segment.b_m - segment.a_m;
  const double length2 = d.squaredNorm();
  const double t = clamped_ratio((p_m - segment.a_m).dot(d), length2);
  const Eigen::Vector3d q_m = segment.a_m + t * d;
  return {t, q_m, norm_if_finite(p_m - q_m, length2 + (p_m - segment.a_m).squaredNorm())};
}

ClosestPoints closest_points(const Segment& first, const Segment& second) noexcept {
  const Eigen::Vector3d d1 = first.b_m - first.a_m;
  const Eigen::Vector3d d2 = second.b_m - second.a_m;
  const Eigen::Vector3d r = first.a_m - second.a_m;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double b = d1.dot(d2);
  const double c = d1.dot(r);
  const double f = d2.dot(r);
  const Eigen::Vector3d n = d1.cross(d2);
  const double n2 = n.squaredNorm();

  // Ericson §5.1.9 with s of the lines' closest points computed as n·(d2 × r) / |n|^2.
  // n2 == 0: parallel or a zero-length segment; any s works for the lines, take 0.
  double s = n2 > 0.0 ? clamp01(n.dot(d2.cross(r)) / n2) : 0.0;
  double t = 0.0;
  if (e > 0.0) {
    t = (b * s + f) / e;
    if (t < 0.0) {
      t = 0.0;
      s = clamped_ratio(-c, a);
    } else if (t > 1.0) {
      t = 1.0;
      s = clamped_ratio(b - c, a);
    }
  } else {
    s = clamped_ratio(-c, a);
  }
  const Eigen::Vector3d p_m = first.a_m + s * d1;
  const Eigen::Vector3d q_m = second.a_m + t * d2;
  // a + e is finite exactly when all four endpoints are (barring overflow).
  return {s, t, p_m, q_m, norm_if_finite(p_m - q_m, a + e)};
}

double capsule_distance_m(const Capsule& first, const Capsule& second) noexcept {
  const bool radii_valid =
      std::isfinite(first.radius_m) && std::isfinite(second.radius_m) && first.radius_m >= 0.0 && second.radius_m >= 0.0;
  const double distance_m = closest_points(first.axis, second.axis).distance_m - first.radius_m - second.radius_m;
  return radii_valid ? distance_m : std::numeric_limits<double>::quiet_NaN();
}

bool capsules_intersect(const Capsule& first, const Capsule& second) noexcept { return !(capsule_distance_m(first, second) > 0.0); }

double horizontal_distance_to_z_axis_m(const Segment& segment) noexcept {
  const Eigen::Vector2d a = segment.a_m.head<2>(), d = segment.b_m.head<2>() - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp(-a.dot(d) / dd, 0.0, 1.0) : 0.0;
  return (a + t * d).norm();
}

}  // namespace dynzone
