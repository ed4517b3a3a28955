#include "perception/skeleton_check.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace dynzone::perception {

void SkeletonLimits::validate() const {
  if (!(max_abs_coordinate_m > 0.0 && std::isfinite(max_abs_coordinate_m)))
    throw std::invalid_argument("max_abs_coordinate_m = " + std::to_string(max_abs_coordinate_m) + " must be finite and > 0");
  if (max_bodies < 1) throw std::invalid_argument("max_bodies = " + std::to_string(max_bodies) + " must be >= 1");
}

SkeletonCheck check_skeletons(const SkeletonList& list, const SkeletonLimits& limits) noexcept {
  if (list.bodies.size() > static_cast<std::size_t>(limits.max_bodies))
    return {SkeletonReject::kTooManyBodies, -1, -1, static_cast<double>(list.bodies.size())};
  for (std::size_t b = 0; b < list.bodies.size(); ++b) {
    const Skeleton& s = list.bodies[b];
    for (int k = 0; k < kNumCoco18; ++k) {
      const double c = s.confidence[static_cast<std::size_t>(k)];
      if (!(c >= 0.0 && c <= 1.0)) return {SkeletonReject::kBadConfidence, static_cast<int>(b), k, c};
      if (c == 0.0) continue;
      for (const double x : s.p_m[static_cast<std::size_t>(k)]) {
        if (!std::isfinite(x)) return {SkeletonReject::kNonFinite, static_cast<int>(b), k, x};
        if (std::abs(x) > limits.max_abs_coordinate_m) return {SkeletonReject::kTooFar, static_cast<int>(b), k, x};
      }
    }
  }
  return {};
}

std::string SkeletonCheck::describe(const SkeletonLimits& limits) const {
  char text[160];
  const std::string where =
      "body " + std::to_string(body) + " keypoint " + std::to_string(keypoint) + " (" + std::string(coco18_name(keypoint)) + ")";
  switch (reason) {
    case SkeletonReject::kNone:
      return "valid";
    case SkeletonReject::kTooManyBodies:
      std::snprintf(text, sizeof text, "%.0f bodies exceed the limit of %d", value, limits.max_bodies);
      return text;
    case SkeletonReject::kNonFinite:
      std::snprintf(text, sizeof text, ": coordinate %g is not finite", value);
      return where + text;
    case SkeletonReject::kTooFar:
      std::snprintf(text, sizeof text, ": coordinate %g m exceeds %g m", value, limits.max_abs_coordinate_m);
      return where + text;
    case SkeletonReject::kBadConfidence:
      std::snprintf(text, sizeof text, ": confidence %g is outside [0, 1]", value);
      return where + text;
  }
  return "unknown";
}

std::int64_t SkeletonRejectCounts::rejected() const {
  std::int64_t n = 0;
  for (std::size_t i = 1; i < by_reason.size(); ++i) n += by_reason[i];
  return n;
}

const char* to_string(SkeletonReject reason) {
  switch (reason) {
    case SkeletonReject::kNone:
      return "ok";
    case SkeletonReject::kTooManyBodies:
      return "too many bodies";
    case SkeletonReject::kNonFinite:
      return "non-finite";
    case SkeletonReject::kTooFar:
      return "too far";
    case SkeletonReject::kBadConfidence:
      return "bad confidence";
  }
  return "unknown";
}

}  // namespace dynzone::perception
