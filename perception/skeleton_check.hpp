#pragma once

// Validation of skeleton lists from the outside world (a tracker on the bus, a recorded
// session). A list that fails is rejected whole and counted by reason: dropping only the bad
// body would hide a person from the supervisor, while rejecting the message lets the freshness
// watchdog see that no valid skeleton arrived and stop the robot if that lasts (fail closed).
//
// Real-time contract: check_skeletons() is a pure function, noexcept, allocation-free; safe on
// the supervisor's path and from any thread. SkeletonRejectCounts is a plain value.

#include "perception/skeleton.hpp"

#include <array>
#include <cstdint>
#include <string>

namespace dynzone::perception {

/// Limits a skeleton list must respect.
struct SkeletonLimits {
  double max_abs_coordinate_m = 20.0;  ///< |x|, |y|, |z| of every present keypoint, any frame; > 0.
  int max_bodies = 10;                 ///< More bodies than this in one list is treated as garbage; >= 1.

  /// Throws std::invalid_argument naming the field and value if a limit is out of range.
  void validate() const;
};

/// Why a skeleton list was rejected.
enum class SkeletonReject : std::uint8_t {
  kNone = 0,       ///< Valid.
  kTooManyBodies,  ///< bodies.size() > max_bodies.
  kNonFinite,      ///< A present keypoint (confidence > 0) has a NaN or infinite coordinate.
  kTooFar,         ///< A present keypoint has |coordinate| > max_abs_coordinate_m.
  kBadConfidence,  ///< A confidence is NaN or outside [0, 1].
};
inline constexpr int kNumSkeletonRejects = 5;

/// Outcome of check_skeletons: the first problem found, with where it is and the bad value.
struct SkeletonCheck {
  SkeletonReject reason = SkeletonReject::kNone;
  int body = -1;       ///< Index into bodies, or -1.
  int keypoint = -1;   ///< COCO-18 index, or -1.
  double value = 0.0;  ///< The offending coordinate, confidence or body count.

  [[nodiscard]] bool ok() const { return reason == SkeletonReject::kNone; }
  /// One line, e.g. "body 0 keypoint 4 (RWrist): coordinate 25.3 m exceeds 20 m".
  [[nodiscard]] std::string describe(const SkeletonLimits& limits) const;
};

/// Checks a list against the limits; the first problem wins (bodies in order, keypoints in
/// order, confidence before position). Missing keypoints (confidence == 0) are not checked.
[[nodiscard]] SkeletonCheck check_skeletons(const SkeletonList& list, const SkeletonLimits& limits) noexcept;

/// Rejected lists counted by reason, for reports and telemetry.
struct SkeletonRejectCounts {
  std::array<std::int64_t, kNumSkeletonRejects> by_reason{};

  void add(SkeletonReject reason) { ++by_reason[static_cast<std::size_t>(reason)]; }
  [[nodiscard]] std::int64_t count(SkeletonReject reason) const { return by_reason[static_cast<std::size_t>(reason)]; }
  /// Number of rejected lists (valid ones are not counted).
  [[nodiscard]] std::int64_t rejected() const;
};

/// Short name of a reason: "ok", "too many bodies", "non-finite", "too far", "bad confidence".
[[nodiscard]] const char* to_string(SkeletonReject reason);

}  // namespace dynzone::perception
