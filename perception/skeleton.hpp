#pragma once

// The human skeleton every source produces and every consumer reads: COCO-18 keypoints in
// OpenPose order ([openpose] in docs/references.md). Trackers with other joint
// sets (BODY_25, Azure Kinect, Nuitrack) are mapped to it by joint name (docs/sessions.md) before they
// publish; the BVH converter (bvh_to_coco.hpp) maps motion capture to it.
//
// Plain value types; no allocation beyond SkeletonList::bodies.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dynzone::perception {

/// COCO-18 keypoint indices, OpenPose order (same values as hrc.human_skeleton_t's constants).
enum class Coco18 : int {
  kNose = 0,
  kNeck = 1,
  kRightShoulder = 2,
  kRightElbow = 3,
  kRightWrist = 4,
  kLeftShoulder = 5,
  kLeftElbow = 6,
  kLeftWrist = 7,
  kRightHip = 8,
  kRightKnee = 9,
  kRightAnkle = 10,
  kLeftHip = 11,
  kLeftKnee = 12,
  kLeftAnkle = 13,
  kRightEye = 14,
  kLeftEye = 15,
  kRightEar = 16,
  kLeftEar = 17,
};
inline constexpr int kNumCoco18 = 18;

/// Index of a keypoint in Skeleton's arrays.
constexpr int index(Coco18 k) { return static_cast<int>(k); }

/// OpenPose's name of a keypoint ("Nose", "Neck", "RShoulder", ...).
std::string_view coco18_name(int keypoint);

/// Which tracker produced a skeleton list (hrc.human_skeleton_list_t.source).
enum class SkeletonSource : std::int8_t {
  kUnknown = 0,
  kCubemos = 1,
  kOpenPoseCoco18 = 2,
  kOpenPoseBody25 = 3,
  kAzureKinect = 4,
  kNuitrack = 5,
  kSimulation = 6,  ///< Simulated humans and skeletons converted from motion capture.
};

/// One person. p_m[k] is keypoint k's position in the list's frame (metres); it is meaningful
/// only where confidence[k] > 0 (0 = missing; a missing keypoint's position may be anything,
/// NaN included).
struct Skeleton {
  std::int32_t body_id = -1;  ///< Tracker id, stable across frames; -1 = none.
  std::array<Eigen::Vector3d, kNumCoco18> p_m{};
  std::array<double, kNumCoco18> confidence{};

  [[nodiscard]] bool has(Coco18 k) const { return confidence[index(k)] > 0.0; }
  [[nodiscard]] const Eigen::Vector3d& at(Coco18 k) const { return p_m[index(k)]; }
};

/// Everyone seen in one camera frame: the content of one hrc.human_skeleton_list_t message.
struct SkeletonList {
  std::int64_t utime_us = 0;          ///< Publish time, µs since the epoch (session clock).
  std::int64_t capture_utime_us = 0;  ///< Exposure time of the frame, same clock.
  SkeletonSource source = SkeletonSource::kUnknown;
  std::string frame_id;  ///< Frame of every p_m, e.g. "panda_link0" (robot base).
  std::vector<Skeleton> bodies;
};

/// Name of the robot base frame, the frame human capsules and the supervisor work in.
inline constexpr std::string_view kBaseFrameId = "panda_link0";

/// Default LCM channel of skeleton lists (docs/sessions.md lists every channel).
inline constexpr std::string_view kSkeletonChannel = "HUMAN_SKELETONS";

}  // namespace dynzone::perception
