#pragma once

// Skeleton -> the paper's six human capsules (Scalera et al. 2022 §4.3: chest, head, two upper
// arms, two forearms), sized for the 95th percentile of British adults aged 19-65 (Pheasant,
// "Bodyspace" ([pheasant] in docs/references.md); each number's source is
// given at its field in HumanBodyParams).
//
// Capsules (all in the skeleton's frame, normally the robot base):
//  - chest:     neck -> mid-hip, radius chest_radius_m (half the bideltoid shoulder breadth, so
//               the shoulders and the tops of the arms are inside it);
//  - head:      centred on the ears' midpoint, its axis along neck -> head, half-length
//               head_half_length_m, radius head_radius_m (half the head length); with both ears
//               but an estimated neck, a sphere there that holds that capsule in any direction;
//  - upper arm: shoulder -> elbow, radius arm_radius_m;
//  - forearm:   elbow -> towards the fingertips: the cap reaches max(elbow-fingertip length,
//               elbow-wrist + hand length) from the elbow along elbow -> wrist.
//
// Missing keypoints (confidence < min_confidence) are handled conservatively: the missing
// point is replaced by a point it is known to lie within distance d of, and the capsule's
// radius grows by d. This encloses the true capsule because a capsule is convex: moving either
// end of a segment by at most d moves every point of it by at most d. The bounds used:
//  - neck from the shoulders' midpoint (d from the biacromial breadth), or from one shoulder
//    (d = half the biacromial breadth);
//  - mid-hip from one hip (d = half the hip breadth); with both hips missing the chest becomes a
//    sphere around the neck of radius trunk_length_m + chest radius;
//  - a shoulder from the neck (d = half the biacromial breadth);
//  - a missing elbow makes the upper arm a sphere around the shoulder (radius upper-arm length +
//    arm radius) and the forearm a sphere around the shoulder reaching the fingertips;
//  - a missing wrist makes the forearm a sphere around the elbow reaching the fingertips;
//  - head centre from the mean of whichever of ears, eyes and nose are present
//    (d = face_to_head_centre_m); with none of them, a sphere around the neck
//    (radius neck_to_head_centre_m + head radius).
// Each such capsule is marked CapsuleQuality::kBounded. If neither the neck nor a shoulder is
// present the torso cannot be placed at all: human_capsules_from_skeleton() returns false and
// the person must be treated as unknown (stop).
//
// Real-time contract: noexcept, no allocation, pure; safe from any thread.

#include "perception/skeleton.hpp"
#include "core/capsule.hpp"

#include <array>
#include <cstdint>

namespace dynzone::perception {

/// Index of each capsule in PersonCapsules (same values as hrc.human_capsules_t's constants).
enum class HumanPart : int { kChest = 0, kHead, kRightUpperArm, kRightForearm, kLeftUpperArm, kLeftForearm };
inline constexpr int kNumHumanCapsules = 6;

enum class CapsuleQuality : std::uint8_t {
  kMeasured = 0,  ///< From its own keypoints.
  kBounded = 1,   ///< A keypoint was missing; enlarged to cover every place it could be.
};

/// Body dimensions behind the capsules (metres). Defaults: 95th percentile British men
/// (the larger of men and women in every row), [pheasant].
struct HumanBodyParams {
  double chest_radius_m = 0.255;        ///< Bideltoid shoulder breadth 510 mm / 2 (Pheasant #17).
  double head_radius_m = 0.1025;        ///< Head length 205 mm / 2 (Pheasant #26); covers head breadth + ears 200 mm / 2 (Pheasant #27).
  double head_half_length_m = 0.025;    ///< Half of head height 0.25 m minus the two caps (chosen; head height not in [pheasant]).
  double arm_radius_m = 0.060;          ///< Hand breadth 95 mm (Pheasant #29) + 25 mm glove allowance, / 2.
  double upper_arm_length_m = 0.395;    ///< Shoulder-elbow length (Pheasant #22), for a missing elbow.
  double elbow_fingertip_m = 0.510;     ///< Elbow-fingertip length (Pheasant #23): forearm reach.
  double hand_length_m = 0.205;         ///< Hand length, added beyond a measured wrist (Pheasant, unverified).
  double half_biacromial_m = 0.215;     ///< Biacromial breadth 430 mm / 2 (Pheasant #18): neck to shoulder.
  double half_hip_breadth_m = 0.2025;   ///< Hip breadth 405 mm / 2 (Pheasant #19): hip to mid-hip.
  double trunk_length_m = 0.60;         ///< Neck to mid-hip upper bound (chosen, generous), both hips missing.
  double face_to_head_centre_m = 0.13;  ///< Any ear, eye or the nose to the head centre (chosen: half head length + nose).
  double neck_to_head_centre_m = 0.30;  ///< Neck keypoint to head centre upper bound (chosen), no face points.
  double min_confidence = 0.3;          ///< Keypoints below this count as missing; in (0, 1].

  /// Throws std::invalid_argument naming the field if a value is not finite and > 0 (or
  /// min_confidence not in (0, 1]).
  void validate() const;
};

/// The six capsules of one person.
struct PersonCapsules {
  std::int32_t body_id = -1;
  std::array<Capsule, kNumHumanCapsules> capsules{};
  std::array<CapsuleQuality, kNumHumanCapsules> quality{};

  [[nodiscard]] const Capsule& operator[](HumanPart p) const { return capsules[static_cast<std::size_t>(p)]; }
};

/// Builds the capsules of `skeleton` into `out`. Returns false, leaving `out` unspecified, when
/// the torso cannot be placed (no neck and no shoulder present): the person is unknown.
/// `params` must be valid (validate()).
[[nodiscard]] bool human_capsules_from_skeleton(const Skeleton& skeleton, const HumanBodyParams& params, PersonCapsules& out) noexcept;

}  // namespace dynzone::perception
