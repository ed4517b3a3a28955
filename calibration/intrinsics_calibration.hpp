#pragma once
// Camera intrinsics from views of a chessboard or a tag grid (cv::calibrateCamera, Zhang's method
// with plumb_bob distortion), with the RMS and per-view reprojection errors. Views where the board
// is not found are named and skipped; calibration fails only when too few views remain.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "calibration/board.hpp"
#include "calibration/camera_intrinsics.hpp"
#include "calibration/image.hpp"
#include "calibration/tag_detector.hpp"

namespace dynzone::calibration {

/// Settings of the intrinsics calibration.
struct IntrinsicsParams {
  bool fix_aspect_ratio = false;  ///< Estimate one focal length (fx = fy); OpenCV's CALIB_FIX_ASPECT_RATIO.
  bool zero_tangential = false;   ///< Force p1 = p2 = 0 (CALIB_ZERO_TANGENT_DIST).
  bool fix_k3 = false;            ///< Force k3 = 0 (CALIB_FIX_K3); advisable with few or central-only views.
  int min_views = 3;              ///< Views with the board found needed to calibrate; >= 1.
  int min_tags_per_view = 4;      ///< Tag boards: tags a view needs to count; >= 1.
  /// Tag boards: detector settings. Full resolution (decimate 1) by default: corners matter more than speed here.
  TagDetectorParams detector = [] {
    TagDetectorParams p;
    p.decimate = 1.0;
    return p;
  }();

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// An image with the name it is reported under (normally its file name).
struct NamedImage {
  std::string name;
  GrayImage image;
};

/// Reprojection error of one used view.
struct ViewError {
  std::string view;
  double rms_px = 0.0;
  int points = 0;
};

struct IntrinsicsResult {
  CameraIntrinsics intrinsics;
  double rms_px = 0.0;  ///< RMS reprojection error over all used points (calibrateCamera's return).
  /// One-sigma standard deviations of fx, fy, cx, cy (pixels) from calibrateCamera's covariance.
  Eigen::Vector4d sigma_fx_fy_cx_cy_px = Eigen::Vector4d::Zero();
  std::vector<ViewError> views;      ///< Used views, in input order.
  std::vector<SkippedView> skipped;  ///< Views where the board was not found, with the reason.
  std::string board;                 ///< describe(board).
};

/// Calibrates from the views. Chessboard corners: cv::findChessboardCorners, then cornerSubPix with
/// an 11x11 window (as OpenCV's calibration sample). Tag grids: every board tag found, 4 corners each. Throws std::runtime_error when a
/// view's size differs from the first view's (naming both), or when fewer than params.min_views views contain the board (naming the skipped
/// views and why).
IntrinsicsResult calibrate_intrinsics(const std::vector<NamedImage>& views, const BoardSpec& board, const IntrinsicsParams& params);

}  // namespace dynzone::calibration
