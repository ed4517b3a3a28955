#pragma once
// Pinhole camera intrinsics with plumb_bob (Brown–Conrady) distortion: the model OpenCV's
// calibrateCamera estimates and ROS camera_info stores.
//
// Pixel convention: the centre of pixel (col, row) is at (col, row) (OpenCV, ROS). Camera frame C:
// origin at the optical centre, x right, y down, z forward along the optical axis.

#include <Eigen/Core>

#include <string>

namespace dynzone::calibration {

/// Plausibility limits of intrinsics read from files (docs/parameters.md, "Plausibility limits"):
/// the largest image side of any camera we support (16K), a focal length of at most 100 image
/// sides (a 0.6 deg field of view, narrower than any tracking lens), and a distortion coefficient
/// within +-1000 (OpenCV's fits of real fisheye lenses stay within a few hundred).
inline constexpr int kMaxImageSide_px = 16384;
inline constexpr double kMaxFocalLengthPerSide = 100.0;
inline constexpr double kMaxDistortion = 1000.0;

/// Intrinsics of one camera at one image size. A value type; cheap to copy; thread-safe to read.
struct CameraIntrinsics {
  int width_px = 0;    ///< Image width the intrinsics belong to.
  int height_px = 0;   ///< Image height the intrinsics belong to.
  double fx_px = 0.0;  ///< Focal length along x, in pixels.
  double fy_px = 0.0;  ///< Focal length along y, in pixels.
  double cx_px = 0.0;  ///< Principal point x, in pixels.
  double cy_px = 0.0;  ///< Principal point y, in pixels.
  /// plumb_bob coefficients in OpenCV / camera_info order: k1, k2, p1, p2, k3 (dimensionless).
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();

  /// Projects a point given in the camera frame to distorted pixel coordinates (the same model as
  /// cv::projectPoints). Requires p_Camera.z() > 0; points behind the camera are a programmer error.
  Eigen::Vector2d project_px(const Eigen::Vector3d& p_Camera) const;

  /// Throws std::invalid_argument naming `source` and the field when the size is not positive,
  /// a focal length is not positive, the principal point lies outside the image, a value is
  /// not finite, or one exceeds the plausibility limits above.
  void validate(const std::string& source) const;
};

}  // namespace dynzone::calibration
