#pragma once
// Pose of a tag or a tag board in the camera frame from its detected corners.
//
// Frames: camera frame C (x right, y down, z forward); tag frame T and board frame B as in
// tag_detector.hpp / board.hpp (z into the tag). The result X_CameraTarget maps target-frame points
// into C: p_Camera = X_CameraTarget * p_Target. Lens distortion is handled: AprilTag's solver gets
// undistorted corners, OpenCV's solvers get the distortion coefficients.
//
// A single planar square has a two-fold pose ambiguity at small image sizes (rendered tags:
// rotation tails of several degrees at 1 m for a 62 px tag). Both solvers return the
// solution with the lower error; boards of several tags or large tags avoid the ambiguity.

#include <Eigen/Geometry>

#include <string>

#include "calibration/board.hpp"
#include "calibration/camera_intrinsics.hpp"
#include "calibration/tag_detector.hpp"

namespace dynzone::calibration {

/// How to solve the pose of a single tag.
enum class TagPoseMethod {
  kAprilTag,  ///< The library's estimate_tag_pose: homography, then orthogonal iteration, best of two minima.
  kIppe,      ///< cv::solvePnP with SOLVEPNP_IPPE_SQUARE (infinitesimal plane-based pose, Collins & Bartoli 2014).
};
/// "apriltag" or "ippe".
std::string to_string(TagPoseMethod method);
/// Parses "apriltag" / "ippe"; throws std::invalid_argument quoting the text otherwise.
TagPoseMethod parse_tag_pose_method(const std::string& text);

/// A target pose seen by the camera.
struct TargetPose {
  Eigen::Isometry3d X_CameraTarget = Eigen::Isometry3d::Identity();
  double reprojection_rms_px = 0.0;  ///< RMS distance between the detected and reprojected corners.
};

/// Pose of one tag whose black square has edge `tag_size_m`.
TargetPose estimate_tag_pose(const TagDetection& detection, const CameraIntrinsics& intrinsics, double tag_size_m, TagPoseMethod method);

/// Pose of a board from all its observed corners: IPPE on the board plane, then Levenberg–Marquardt
/// on the reprojection error (cv::solvePnPRefineLM). Throws std::invalid_argument when the
/// observation has fewer than 4 points.
TargetPose estimate_board_pose(const BoardObservation& observation, const CameraIntrinsics& intrinsics);

/// RMS reprojection error, pixels, of `observation` under pose X_CameraBoard.
double reprojection_rms_px(const BoardObservation& observation, const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_CameraBoard);

}  // namespace dynzone::calibration
