#pragma once
// The camera calibration file: one YAML file with everything `live` and the overlay renderer need
// to place camera measurements in the robot base frame, and the error bound the supervisor adds to
// the uncertainty term ξ of the protective separation distance.
//
// Format (docs/calibration.md has a full example):
//   format: dynzone-camera-calibration
//   version: 1
//   X_BaseCamera: {rotation: [[r00, r01, r02], [r10, …], [r20, …]], translation_m: [x, y, z]}
//   intrinsics: {image_width_px, image_height_px, fx_px, fy_px, cx_px, cy_px,
//                distortion_model: plumb_bob, distortion_coefficients: [k1, k2, p1, p2, k3]}
//   expected_error: {position_error_m, workspace_distance_m, sigma_translation_m, sigma_rotation_deg}
//   provenance: {method, views, date_utc, details}
// Reading is strict: an unknown or missing key, a wrong type, a rotation that is not orthonormal
// with determinant +1 (tolerance 1e-6), a key given twice, a negative error, or a value beyond the
// plausibility limits below is an error naming the file, the key and the value.

#include <Eigen/Geometry>

#include <filesystem>
#include <string>

#include "calibration/camera_intrinsics.hpp"

namespace dynzone::calibration {

/// Default r_ws of the paper (Scalera et al. 2022, §4.3): radius of the robot's workspace around the
/// base, metres. The default workspace distance is the camera's distance to the base plus r_ws: the
/// farthest workspace point the camera must locate.
inline constexpr double kWorkspaceRadius_m = 0.855;

/// Plausibility limits of a calibration file (docs/parameters.md, "Plausibility limits"): a camera
/// farther than this from the base cannot resolve a person to centimetres, and SkeletonLimits
/// refuses keypoints beyond 20 m of the camera anyway.
inline constexpr double kMaxCameraDistance_m = 10.0;
/// Largest expected_error.position_error_m and sigma_translation_m: an error of a metre added to ξ
/// makes every zone a room; such a calibration must be redone, not used.
inline constexpr double kMaxPositionError_m = 1.0;
/// Largest expected_error.sigma_rotation_deg.
inline constexpr double kMaxRotationSigma_deg = 10.0;

/// One-sigma uncertainty of an estimated X_BaseCamera, as 3D RMS values (sqrt of the covariance trace).
/// Rotation errors are about axes through the camera centre, expressed in the base frame.
struct PoseUncertainty {
  double sigma_translation_m = 0.0;
  double sigma_rotation_rad = 0.0;

  /// Bound on the base-frame position error of a point the camera sees at `distance_m`:
  /// e = 3 · (σ_t + distance · σ_θ), the sum of the 3-sigma translation error and the 3-sigma
  /// rotation error's lever arm. This is what the supervisor adds to ξ.
  double position_error_bound_m(double distance_m) const;
};

/// Where a calibration came from.
struct CalibrationProvenance {
  std::string method;    ///< "target" (tag at a measured pose) or "handeye" (tag on the flange).
  int views = 0;         ///< Views used in the solution.
  std::string date_utc;  ///< ISO 8601, e.g. "2024-05-01T12:00:00Z".
  std::string details;   ///< Free text: board, per-method spread, residuals.
};

/// A complete camera calibration. A value type.
struct CameraCalibration {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();  ///< Camera frame C in the robot base frame.
  CameraIntrinsics intrinsics;
  PoseUncertainty uncertainty;
  double workspace_distance_m = 0.0;       ///< Camera-to-point distance at which the error is stated; > 0.
  double expected_position_error_m = 0.0;  ///< uncertainty.position_error_bound_m(workspace_distance_m); enters ξ.
  CalibrationProvenance provenance;

  /// Throws std::invalid_argument naming `source` and the field: rotation not orthonormal or det != +1,
  /// non-finite values, negative errors, non-positive distance, invalid intrinsics, a camera farther
  /// than kMaxCameraDistance_m, errors beyond kMaxPositionError_m / kMaxRotationSigma_deg.
  void validate(const std::string& source) const;
};

/// The current time as ISO 8601 UTC ("2024-05-01T12:00:00Z"), for provenance.date_utc.
std::string utc_now_iso8601();

/// The YAML text of a calibration (validated first).
std::string calibration_yaml(const CameraCalibration& calibration);
/// Writes calibration_yaml() to `path`; throws naming the file.
void write_calibration_file(const std::filesystem::path& path, const CameraCalibration& calibration);

/// Parses calibration YAML text strictly; errors name `source` and the key.
CameraCalibration parse_calibration(const std::string& text, const std::string& source);
/// Reads and parses a calibration file; errors name the file.
CameraCalibration read_calibration_file(const std::filesystem::path& path);

/// The uncertainty term ξ of eq. (1) (safety::SeparationParams::xi_m) for human measurements placed
/// in the base frame with this camera: `xi_m`, the uncertainty from everything else (the tracker's
/// own error; >= 0), plus calibration.expected_position_error_m. A worse calibration gives a larger
/// ξ and so larger zones. `dynzone live --calibration FILE` sets
///     params.separation.xi_m = xi_with_calibration_m(params.separation.xi_m, read_calibration_file(FILE));
/// Throws std::invalid_argument when xi_m is negative or not finite, or the calibration is invalid.
double xi_with_calibration_m(double xi_m, const CameraCalibration& calibration);
/// read_calibration_file(path), then xi_with_calibration_m(); errors name the file.
double xi_with_calibration_file_m(double xi_m, const std::filesystem::path& path);

}  // namespace dynzone::calibration
