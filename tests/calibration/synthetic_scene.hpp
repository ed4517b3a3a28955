#pragma once
// Test support: photorealistic-enough images of tag boards at known poses, the ground truth for
// detector, pose, intrinsics and hand-eye tests and for the benchmarks.
//
// A ray caster rather than a warp: every pixel is supersampled S x S; each sample's ray is
// undistorted (plumb_bob, fixed-point iteration), intersected with the board plane, and looks up
// the tag bitmap module it hits (nearest module, so edges are exact), the white plate, or the grey
// background. Then Gaussian blur and Gaussian grey-level noise from a seeded generator. Pixel
// convention: the centre of pixel (col, row) is at (col, row), as in dynzone::calibration.

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "calibration/board.hpp"
#include "calibration/camera_intrinsics.hpp"
#include "calibration/image.hpp"

namespace dynzone::calibration::testing {

struct RenderSettings {
  int supersample = 4;                ///< Samples per pixel along each axis.
  double blur_sigma_px = 0.8;         ///< Optics blur; 0 = none.
  double noise_sigma_grey = 3.0;      ///< Sensor noise, grey levels; 0 = none.
  double plate_margin_modules = 1.0;  ///< White plate beyond the tags' own white borders.
  std::uint8_t background = 90;       ///< Grey level outside the plate.
};

/// The board seen from X_CameraBoard by a camera with `intrinsics`.
GrayImage render_board_view(const TagBoard& board, const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_CameraBoard,
                            const RenderSettings& settings, std::uint32_t seed);

/// A camera looking along +z of its frame: RealSense-like 1280x720 (fx = fy = 920 px) or 640x480 (615 px).
CameraIntrinsics hd_camera();
CameraIntrinsics vga_camera();

/// The hand-eye acceptance scene of issue 7: a fixed camera about 1 m from the working area of a
/// 2x2 tag board (0.07 m tags, 0.014 m gaps) fixed to the flange, seen from `views` robot poses.
struct HandEyeScene {
  Eigen::Isometry3d X_BaseCamera;   ///< Ground truth.
  Eigen::Isometry3d X_FlangeBoard;  ///< Ground truth.
  TagBoard board;
  CameraIntrinsics camera;
  std::vector<Eigen::Isometry3d> X_CameraBoard;          ///< True board pose per view.
  std::vector<Eigen::Isometry3d> X_BaseFlange_measured;  ///< Robot poses with 0.1 mm / 0.02 deg noise.
  std::vector<GrayImage> images;                         ///< Rendered views (RenderSettings defaults), if asked.
};
/// Board poses face the camera at 0.9-1.1 m, tilted by up to ±35 deg (roll, pitch) and ±max_yaw_deg.
HandEyeScene make_hand_eye_scene(int views, std::uint32_t seed, bool render, double max_yaw_deg = 30.0,
                                 const CameraIntrinsics& camera = hd_camera());

/// A rotation from roll-pitch-yaw in degrees (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d rpy_deg(double roll, double pitch, double yaw);

/// Translation and rotation error between two poses (metres, degrees).
struct PoseError {
  double translation_m;
  double rotation_deg;
};
PoseError pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth);

}  // namespace dynzone::calibration::testing
