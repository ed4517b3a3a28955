#pragma once
// ROS camera_info-compatible YAML files (the format of camera_calibration_parsers): what
// `dynzone calibrate intrinsics` writes and what every command taking `--intrinsics` reads.
//
// Written keys: image_width, image_height, camera_name, camera_matrix {rows, cols, data},
// distortion_model (plumb_bob), distortion_coefficients {rows, cols, data}, rectification_matrix
// (identity, monocular), projection_matrix ([K | 0]); then dynzone's additions, which ROS tools
// ignore: board, rms_reprojection_error_px, sigma_fx_fy_cx_cy_px, per_view_reprojection_errors_px,
// skipped_views.

#include <filesystem>
#include <string>

#include "calibration/camera_intrinsics.hpp"
#include "calibration/intrinsics_calibration.hpp"

namespace dynzone::calibration {

/// The YAML text for a calibration result.
std::string camera_info_yaml(const IntrinsicsResult& result, const std::string& camera_name = "camera");

/// Writes camera_info_yaml() to `path`; throws naming the file when it cannot be written.
void write_camera_info_file(const std::filesystem::path& path, const IntrinsicsResult& result, const std::string& camera_name = "camera");

/// Parses camera_info YAML text. Strict: unknown keys, a missing key, a camera matrix that is not
/// [fx 0 cx; 0 fy cy; 0 0 1], a distortion model other than plumb_bob (5 coefficients) or invalid
/// intrinsics throw std::runtime_error naming `source` and the key.
CameraIntrinsics parse_camera_info(const std::string& text, const std::string& source);

/// Reads and parses a camera_info file; errors name the file.
CameraIntrinsics read_camera_info_file(const std::filesystem::path& path);

}  // namespace dynzone::calibration
