#pragma once
// The camera the renderer draws through: pinhole intrinsics with plumb_bob (Brown–Conrady)
// distortion, the model of OpenCV's calibrateCamera / cv::projectPoints and ROS camera_info, and
// the camera's pose X_BaseCamera in the robot base frame. The same type describes a virtual camera
// for simulations and the calibrated real camera whose frames the overlay is composed over.
//
// Camera frame C: origin at the optical centre, x right, y down, z forward along the optical axis.
// Pixel convention: the centre of pixel (col, row) is at (u, v) = (col, row).
//
// Projection of a point p_C = (X, Y, Z) in the camera frame, Z > 0:
//   x = X / Z, y = Y / Z,  r² = x² + y²,  radial = 1 + k1 r² + k2 r⁴ + k3 r⁶
//   x_d = x radial + 2 p1 x y + p2 (r² + 2 x²)
//   y_d = y radial + p1 (r² + 2 y²) + 2 p2 x y
//   u = fx x_d + cx,  v = fy y_d + cy
//
// Value type; cheap to copy; every member function is const and thread-safe.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>

namespace dynzone::render {

struct CameraModel {
  int width_px = 640;   ///< Image width; > 0.
  int height_px = 480;  ///< Image height; > 0.
  double fx_px = 0.0;   ///< Focal length along x, pixels; > 0.
  double fy_px = 0.0;   ///< Focal length along y, pixels; > 0.
  double cx_px = 0.0;   ///< Principal point x, pixels; within [0, width_px].
  double cy_px = 0.0;   ///< Principal point y, pixels; within [0, height_px].
  double k1 = 0.0;      ///< plumb_bob radial coefficients (dimensionless), OpenCV order k1 k2 p1 p2 k3.
  double k2 = 0.0;
  double p1 = 0.0;  ///< plumb_bob tangential coefficients (dimensionless).
  double p2 = 0.0;
  double k3 = 0.0;
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();  ///< Camera frame C in the base frame [m].

  /// Throws std::invalid_argument naming the field and its value ("camera model: fx_px = -1 must
  /// be > 0") when a size or focal length is not positive, the principal point lies outside the
  /// image, the image is larger than 16384 px (the renderer's limit), a value is not finite, or
  /// X_BaseCamera's rotation is not orthonormal with determinant +1 (tolerance 1e-6).
  void validate() const;

  /// True if any of k1 k2 p1 p2 k3 is non-zero.
  [[nodiscard]] bool has_distortion() const;

  /// Applies the distortion to undistorted normalized coordinates (x, y) = (X/Z, Y/Z).
  [[nodiscard]] Eigen::Vector2d distort(const Eigen::Vector2d& xy_undistorted) const;

  /// Inverts distort() by Newton's method from xy_distorted: the undistorted normalized
  /// coordinates that distort() maps to xy_distorted within 1e-12. Empty if the iteration does
  /// not converge or lands where the distortion folds over (Jacobian determinant <= 0), i.e. no
  /// ray of the lens's usable field reaches that image point.
  [[nodiscard]] std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& xy_distorted) const;

  /// Pixel coordinates (u, v) of a point given in the base frame, with distortion; the same
  /// mapping as cv::projectPoints. Empty for points on or behind the camera plane (Z <= 0).
  [[nodiscard]] std::optional<Eigen::Vector2d> project_px(const Eigen::Vector3d& p_BaseP_Base_m) const;
};

/// The pose of a camera at p_BaseEye_Base_m looking at p_BaseTarget_Base_m, its image "up" (-y)
/// as close to up_Base as possible. Throws std::invalid_argument if eye and target coincide or
/// the viewing direction is parallel to up_Base.
Eigen::Isometry3d X_BaseCamera_looking_at(const Eigen::Vector3d& p_BaseEye_Base_m, const Eigen::Vector3d& p_BaseTarget_Base_m,
                                          const Eigen::Vector3d& up_Base = Eigen::Vector3d::UnitZ());

}  // namespace dynzone::render
