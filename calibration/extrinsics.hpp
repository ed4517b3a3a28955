#pragma once
// Camera-to-robot extrinsics X_BaseCamera, two ways:
//
//  (a) Known target: a tag board is fixed at a measured pose X_BaseBoard; the camera sees it in
//      one or more images, so X_BaseCamera = X_BaseBoard · X_CameraBoard⁻¹.
//  (b) Eye-to-hand: a tag board is fixed to the flange at an unknown pose X_FlangeBoard; the robot
//      visits N poses X_BaseFlange_i and the fixed camera sees the board each time. The closed-loop
//      X_BaseCamera · X_CameraBoard_i = X_BaseFlange_i · X_FlangeBoard is solved with
//      cv::calibrateHandEye, all five methods (Tsai–Lenz, Park–Martin, Horaud–Dornaika, Andreff,
//      Daniilidis), fed as [opencv]'s eye-to-hand use requires (tests/calibration/extrinsics_test.cpp): "gripper2base" = X_FlangeBase
//      (X_BaseFlange⁻¹), "target2cam" = X_CameraBoard, so the result "cam2gripper" is X_BaseCamera.
//
// Both then refine by minimising the reprojection error of every observed corner over the unknown
// poses (Levenberg–Marquardt). For (b) the refinement runs jointly over X_BaseCamera and
// X_FlangeBoard from each of the five closed-form answers and keeps the lowest cost: the closed
// forms can be off by centimetres with large or near-180° relative rotations, the refinement then
// still reaches the optimum. A refined RMS above HandEyeParams::max_reprojection_rms_px is an error.
//
// Uncertainty: for each of rotation and translation, the larger of (1) the least-squares covariance
// σ²(JᵀJ)⁻¹, σ² the residual variance, and (2) the leave-one-view-out jackknife covariance (≥ 3
// views), which also sees errors shared by all corners of a view (robot pose noise, a view's blur).
// (a) adds the declared uncertainty of the measured target pose. It does not see errors of the
// intrinsics, of the robot's kinematic model or of the tag print: keep those small (docs/calibration.md).
//
// Setup-time code: allocates, throws std::runtime_error with the offending view or count.

#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "calibration/board.hpp"
#include "calibration/calibration_file.hpp"
#include "calibration/camera_intrinsics.hpp"
#include "calibration/image.hpp"

namespace dynzone::calibration {

/// One image's contribution: the board's corners in it and, for hand-eye, the flange pose then.
struct ExtrinsicsView {
  std::string name;              ///< Reported in residuals and errors (the image's file name).
  BoardObservation observation;  ///< From observe_tag_board(); views with fewer than 4 points are skipped.
  Eigen::Isometry3d X_BaseFlange = Eigen::Isometry3d::Identity();  ///< Hand-eye only.
};

/// Per-view residuals of a solution.
struct ViewResidual {
  std::string view;
  double reprojection_rms_px = 0.0;  ///< Corners reprojected through the solved chain.
  /// Hand-eye: disagreement of this view's X_FlangeBoard (from its own board pose) with the solution's,
  /// translation in metres and rotation in radians. Known target: the same for X_BaseBoard.
  double translation_m = 0.0;
  double rotation_rad = 0.0;
};

/// The five cv::calibrateHandEye methods.
enum class HandEyeMethod { kTsai, kPark, kHoraud, kAndreff, kDaniilidis };
inline constexpr std::array<HandEyeMethod, 5> kHandEyeMethods = {HandEyeMethod::kTsai, HandEyeMethod::kPark, HandEyeMethod::kHoraud,
                                                                 HandEyeMethod::kAndreff, HandEyeMethod::kDaniilidis};
/// "tsai", "park", "horaud", "andreff", "daniilidis".
std::string to_string(HandEyeMethod method);
/// Inverse of to_string(); throws std::invalid_argument listing the names.
HandEyeMethod parse_hand_eye_method(const std::string& text);

/// One method's closed-form answer, before refinement.
struct HandEyeEstimate {
  HandEyeMethod method = HandEyeMethod::kTsai;
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  double loop_translation_rms_m = 0.0;  ///< RMS of the views' X_FlangeBoard translations about their mean.
  double loop_rotation_rms_rad = 0.0;   ///< Same for rotations.
};

/// How much the flange rotated between views: hand-eye needs rotations about at least two distinct
/// axes (Tsai & Lenz 1989), and is better conditioned the larger and more varied they are.
struct PoseDiversity {
  int views = 0;
  double max_relative_rotation_rad = 0.0;  ///< Largest rotation between two flange poses.
  /// Spread of the relative rotations' axes (in the flange frame): 2·atan(sqrt(λ2/λ1)) of their scatter
  /// matrix Σ a aᵀ over pairs rotating more than the threshold. 0 = one axis, 90° = two or more equal axes.
  double axis_spread_rad = 0.0;
  /// Unit axis (flange frame) about which the views rotate least: the next view should rotate about it.
  Eigen::Vector3d least_rotated_axis_Flange = Eigen::Vector3d::UnitX();
};
/// Diversity of a set of flange poses; pairs rotating less than `min_pair_rotation_rad` are ignored.
PoseDiversity pose_diversity(const std::vector<Eigen::Isometry3d>& X_BaseFlange, double min_pair_rotation_rad);

struct HandEyeParams {
  int min_views = 3;                     ///< Views with the board found; >= 3 (two motions).
  double min_pair_rotation_rad = 0.035;  ///< 2°: smaller relative rotations carry no axis information.
  double min_axis_spread_rad = 0.087;    ///< 5°: below this the views are degenerate (one rotation axis).
  /// Refine only from this closed-form method's answer; empty = from all five, keep the best.
  std::optional<HandEyeMethod> initial_method;
  double max_reprojection_rms_px = 2.0;  ///< A refined solution worse than this is rejected.
  void validate() const;
};

struct KnownTargetParams {
  Eigen::Isometry3d X_BaseBoard = Eigen::Isometry3d::Identity();  ///< Measured pose of the board in the base.
  double target_sigma_translation_m = 0.002;                      ///< One-sigma error of that measurement's position (3D RMS).
  double target_sigma_rotation_rad = 0.0087;                      ///< One-sigma error of its orientation (0.5°).
  void validate() const;
};

/// A solved X_BaseCamera with its diagnostics.
struct ExtrinsicsResult {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  /// Hand-eye: the solved board pose on the flange. Known target: X_BaseBoard as given.
  Eigen::Isometry3d X_AnchorBoard = Eigen::Isometry3d::Identity();
  PoseUncertainty uncertainty;
  double reprojection_rms_px = 0.0;  ///< Over all corners of all used views, after refinement.
  std::vector<ViewResidual> views;   ///< Used views, in input order.
  std::vector<SkippedView> skipped;  ///< Views without enough board corners.
  /// Hand-eye only: every method's closed-form answer, and their largest distance from the refined
  /// X_BaseCamera (translation, rotation): the "spread" that shows how well the data pin the pose.
  std::vector<HandEyeEstimate> methods;
  HandEyeMethod initial_method = HandEyeMethod::kTsai;  ///< The start whose refinement was kept.
  double method_spread_translation_m = 0.0;
  double method_spread_rotation_rad = 0.0;
  PoseDiversity diversity;  ///< Hand-eye only.
};

/// Way (a). Throws when no view has the board.
ExtrinsicsResult calibrate_from_known_target(const std::vector<ExtrinsicsView>& views, const CameraIntrinsics& intrinsics,
                                             const KnownTargetParams& params);

/// Way (b). Throws when fewer than params.min_views views have the board, or when the flange poses
/// are degenerate (no rotation, or all rotations about one axis), naming the numbers.
ExtrinsicsResult calibrate_eye_to_hand(const std::vector<ExtrinsicsView>& views, const CameraIntrinsics& intrinsics,
                                       const HandEyeParams& params);

}  // namespace dynzone::calibration
