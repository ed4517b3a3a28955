#include "calibration/extrinsics.hpp"

#include <opencv2/calib3d.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "calibration/detail/least_squares.hpp"
#include "calibration/detail/opencv_bridge.hpp"
#include "calibration/detail/rotation_math.hpp"
#include "calibration/pose_estimation.hpp"

namespace dynzone::calibration {
namespace {

using detail::exp_so3;
using detail::rotation_angle_between_rad;

// Residual for a corner that falls behind the camera: large, so LM backs off, but finite.
constexpr double kBehindCameraResidual_px = 1e4;

double to_deg(double rad) { return rad * 180.0 / std::numbers::pi; }

std::string fixed(double value, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

// A pose perturbed by delta = (rotation vector about the origin's own position in the parent
// frame's axes, translation in the parent frame): (exp(w) R, t + v).
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& X, const Eigen::Ref<const Eigen::VectorXd>& delta) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = exp_so3(delta.head<3>()) * X.linear();
  out.translation() = X.translation() + delta.segment<3>(3);
  return out;
}

struct Mean {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  double translation_rms_m = 0.0;
  double rotation_rms_rad = 0.0;
};

// Chordal mean of poses and their RMS deviation from it.
Mean mean_pose(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<Eigen::Matrix3d> rotations;
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  for (const auto& X : poses) {
    rotations.push_back(X.linear());
    t_sum += X.translation();
  }
  Mean mean;
  mean.X.linear() = detail::mean_rotation(rotations);
  mean.X.translation() = t_sum / static_cast<double>(poses.size());
  double t2 = 0.0, r2 = 0.0;
  for (const auto& X : poses) {
    t2 += (X.translation() - mean.X.translation()).squaredNorm();
    r2 += std::pow(rotation_angle_between_rad(mean.X.linear(), X.linear()), 2);
  }
  mean.translation_rms_m = std::sqrt(t2 / static_cast<double>(poses.size()));
  mean.rotation_rms_rad = std::sqrt(r2 / static_cast<double>(poses.size()));
  return mean;
}

cv::HandEyeCalibrationMethod cv_method(HandEyeMethod method) {
  switch (method) {
    case HandEyeMethod::kTsai:
      return cv::CALIB_HAND_EYE_TSAI;
    case HandEyeMethod::kPark:
      return cv::CALIB_HAND_EYE_PARK;
    case HandEyeMethod::kHoraud:
      return cv::CALIB_HAND_EYE_HORAUD;
    case HandEyeMethod::kAndreff:
      return cv::CALIB_HAND_EYE_ANDREFF;
    case HandEyeMethod::kDaniilidis:
      return cv::CALIB_HAND_EYE_DANIILIDIS;
  }
  return cv::CALIB_HAND_EYE_TSAI;
}

// Views with at least 4 board points; the rest are named as skipped.
std::vector<const ExtrinsicsView*> usable_views(const std::vector<ExtrinsicsView>& views, std::vector<SkippedView>& skipped) {
  std::vector<const ExtrinsicsView*> used;
  for (const auto& view : views) {
    if (view.observation.points_Board.size() >= 4) {
      used.push_back(&view);
    } else {
      std::string reason = view.observation.tags_found == 0 ? "no board tag found" : "too few board corners";
      if (view.observation.duplicate_ids > 0) reason += " (" + std::to_string(view.observation.duplicate_ids) + " ids seen twice)";
      skipped.push_back({view.name, reason});
    }
  }
  return used;
}

std::string skipped_list(const std::vector<SkippedView>& skipped) {
  std::string out;
  for (const auto& s : skipped) out += " '" + s.view + "' (" + s.reason + ")";
  return out;
}

// Adds the reprojection residuals of `observation` through X_CameraBoard to r, starting at `offset`.
void reprojection_residuals(const BoardObservation& observation, const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_CameraBoard,
                            Eigen::VectorXd& r, int& offset) {
  for (std::size_t k = 0; k < observation.points_Board.size(); ++k) {
    const Eigen::Vector3d p_Camera = X_CameraBoard * observation.points_Board[k];
    const Eigen::Vector2d e = p_Camera.z() > 0.0 ? Eigen::Vector2d(intrinsics.project_px(p_Camera) - observation.points_px[k])
                                                 : Eigen::Vector2d::Constant(kBehindCameraResidual_px);
    r.segment<2>(offset) = e;
    offset += 2;
  }
}

// The refinement's unknowns: X_BaseCamera, and X_AnchorBoard when it is free (hand-eye: the board
// on the flange). View i's chain is p_Camera = X_BaseCamera⁻¹ · A_i · X_AnchorBoard · p_Board with
// A_i = X_BaseFlange_i (hand-eye) or the identity (known target, X_AnchorBoard = X_BaseBoard).
struct Refinement {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_AnchorBoard = Eigen::Isometry3d::Identity();
  detail::LeastSquaresSummary summary;
};

Refinement refine(const std::vector<const ExtrinsicsView*>& used, const std::vector<Eigen::Isometry3d>& A,
                  const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BaseCamera_start,
                  const Eigen::Isometry3d& X_AnchorBoard_start, bool anchor_free, int left_out = -1) {
  Refinement out{X_BaseCamera_start, X_AnchorBoard_start, {}};
  detail::LeastSquaresProblem problem;
  problem.parameter_count = anchor_free ? 12 : 6;
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (static_cast<int>(i) != left_out) problem.residual_count += 2 * static_cast<int>(used[i]->observation.points_Board.size());
  }
  problem.evaluate = [&](const Eigen::VectorXd& delta, Eigen::VectorXd& r) {
    const Eigen::Isometry3d X_CameraBase = perturbed(out.X_BaseCamera, delta.head<6>()).inverse();
    const Eigen::Isometry3d X_AnchorBoard = anchor_free ? perturbed(out.X_AnchorBoard, delta.tail<6>()) : out.X_AnchorBoard;
    int offset = 0;
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (static_cast<int>(i) == left_out) continue;
      reprojection_residuals(used[i]->observation, intrinsics, X_CameraBase * A[i] * X_AnchorBoard, r, offset);
    }
  };
  problem.apply = [&](const Eigen::VectorXd& delta) {
    out.X_BaseCamera = perturbed(out.X_BaseCamera, delta.head<6>());
    if (anchor_free) out.X_AnchorBoard = perturbed(out.X_AnchorBoard, delta.tail<6>());
  };
  out.summary = detail::solve_least_squares(problem);
  return out;
}

// One-sigma 3D RMS values of X_BaseCamera: the larger of the least-squares covariance and the
// leave-one-view-out jackknife covariance (the latter only with >= 3 views).
PoseUncertainty uncertainty_of(const std::vector<const ExtrinsicsView*>& used, const std::vector<Eigen::Isometry3d>& A,
                               const CameraIntrinsics& intrinsics, const Refinement& full, bool anchor_free) {
  const Eigen::MatrixXd& ls = full.summary.covariance;
  PoseUncertainty u{std::sqrt(std::max(0.0, ls.block<3, 3>(3, 3).trace())), std::sqrt(std::max(0.0, ls.block<3, 3>(0, 0).trace()))};
  const int n = static_cast<int>(used.size());
  if (n < 3) return u;
  std::vector<Eigen::Matrix<double, 6, 1>> deltas;
  Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < n; ++i) {
    const Refinement r = refine(used, A, intrinsics, full.X_BaseCamera, full.X_AnchorBoard, anchor_free, i);
    Eigen::Matrix<double, 6, 1> d;
    d << detail::log_so3(r.X_BaseCamera.linear() * full.X_BaseCamera.linear().transpose()),
        r.X_BaseCamera.translation() - full.X_BaseCamera.translation();
    deltas.push_back(d);
    mean += d / n;
  }
  Eigen::Matrix<double, 6, 6> jackknife = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& d : deltas) jackknife += (d - mean) * (d - mean).transpose();
  jackknife *= static_cast<double>(n - 1) / n;
  u.sigma_rotation_rad = std::max(u.sigma_rotation_rad, std::sqrt(jackknife.block<3, 3>(0, 0).trace()));
  u.sigma_translation_m = std::max(u.sigma_translation_m, std::sqrt(jackknife.block<3, 3>(3, 3).trace()));
  return u;
}

std::vector<ViewResidual> view_residuals(const std::vector<const ExtrinsicsView*>& used, const std::vector<Eigen::Isometry3d>& A,
                                         const std::vector<Eigen::Isometry3d>& X_CameraBoard, const CameraIntrinsics& intrinsics,
                                         const Refinement& solution) {
  std::vector<ViewResidual> residuals;
  for (std::size_t i = 0; i < used.size(); ++i) {
    // This view's own estimate of the anchored board pose, against the solution's.
    const Eigen::Isometry3d X_AnchorBoard_view = A[i].inverse() * solution.X_BaseCamera * X_CameraBoard[i];
    residuals.push_back(
        {used[i]->name,
         reprojection_rms_px(used[i]->observation, intrinsics, solution.X_BaseCamera.inverse() * A[i] * solution.X_AnchorBoard),
         (X_AnchorBoard_view.translation() - solution.X_AnchorBoard.translation()).norm(),
         rotation_angle_between_rad(X_AnchorBoard_view.linear(), solution.X_AnchorBoard.linear())});
  }
  return residuals;
}

}  // namespace

std::string to_string(HandEyeMethod method) {
  switch (method) {
    case HandEyeMethod::kTsai:
      return "tsai";
    case HandEyeMethod::kPark:
      return "park";
    case HandEyeMethod::kHoraud:
      return "horaud";
    case HandEyeMethod::kAndreff:
      return "andreff";
    case HandEyeMethod::kDaniilidis:
      return "daniilidis";
  }
  return "tsai";
}

HandEyeMethod parse_hand_eye_method(const std::string& text) {
  for (const HandEyeMethod m : kHandEyeMethods) {
    if (text == to_string(m)) return m;
  }
  throw std::invalid_argument("hand-eye method '" + text + "' is unknown; use tsai, park, horaud, andreff or daniilidis");
}

PoseDiversity pose_diversity(const std::vector<Eigen::Isometry3d>& X_BaseFlange, double min_pair_rotation_rad) {
  PoseDiversity diversity;
  diversity.views = static_cast<int>(X_BaseFlange.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < X_BaseFlange.size(); ++i) {
    for (std::size_t j = i + 1; j < X_BaseFlange.size(); ++j) {
      const Eigen::AngleAxisd relative(X_BaseFlange[i].linear().transpose() * X_BaseFlange[j].linear());
      diversity.max_relative_rotation_rad = std::max(diversity.max_relative_rotation_rad, relative.angle());
      if (relative.angle() > min_pair_rotation_rad) scatter += relative.axis() * relative.axis().transpose();
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);  // Eigenvalues ascending.
  const Eigen::Vector3d lambda = eig.eigenvalues();
  if (lambda[2] > 0.0) {
    diversity.axis_spread_rad = 2.0 * std::atan(std::sqrt(std::max(0.0, lambda[1]) / lambda[2]));
    diversity.least_rotated_axis_Flange = eig.eigenvectors().col(0);
  }
  return diversity;
}

void HandEyeParams::validate() const {
  if (min_views < 3) throw std::invalid_argument("hand-eye min_views = " + std::to_string(min_views) + " must be >= 3");
  if (!(min_pair_rotation_rad >= 0.0)) throw std::invalid_argument("hand-eye min_pair_rotation_rad must be >= 0");
  if (!(min_axis_spread_rad >= 0.0)) throw std::invalid_argument("hand-eye min_axis_spread_rad must be >= 0");
  if (!(max_reprojection_rms_px > 0.0)) throw std::invalid_argument("hand-eye max_reprojection_rms_px must be > 0");
}

void KnownTargetParams::validate() const {
  if (!(std::isfinite(target_sigma_translation_m) && target_sigma_translation_m >= 0.0)) {
    throw std::invalid_argument("target_sigma_translation_m = " + std::to_string(target_sigma_translation_m) + " must be >= 0");
  }
  if (!(std::isfinite(target_sigma_rotation_rad) && target_sigma_rotation_rad >= 0.0)) {
    throw std::invalid_argument("target_sigma_rotation_rad = " + std::to_string(target_sigma_rotation_rad) + " must be >= 0");
  }
  const Eigen::Matrix3d R = X_BaseBoard.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0.0) {
    throw std::invalid_argument("X_BaseBoard's rotation is not orthonormal with determinant +1");
  }
}

ExtrinsicsResult calibrate_from_known_target(const std::vector<ExtrinsicsView>& views, const CameraIntrinsics& intrinsics,
                                             const KnownTargetParams& params) {
  params.validate();
  ExtrinsicsResult result;
  result.X_AnchorBoard = params.X_BaseBoard;
  const std::vector<const ExtrinsicsView*> used = usable_views(views, result.skipped);
  if (used.empty()) {
    throw std::runtime_error("extrinsics (target): the board was found in none of the " + std::to_string(views.size()) +
                             " views:" + skipped_list(result.skipped));
  }
  std::vector<Eigen::Isometry3d> X_CameraBoard, candidates;
  for (const auto* view : used) {
    X_CameraBoard.push_back(estimate_board_pose(view->observation, intrinsics).X_CameraTarget);
    candidates.push_back(params.X_BaseBoard * X_CameraBoard.back().inverse());
  }
  const std::vector<Eigen::Isometry3d> identity(used.size(), Eigen::Isometry3d::Identity());
  const Refinement solution = refine(used, identity, intrinsics, mean_pose(candidates).X, params.X_BaseBoard, false);

  result.X_BaseCamera = solution.X_BaseCamera;
  result.reprojection_rms_px = solution.summary.rms * std::sqrt(2.0);  // Per corner (2 residuals), not per coordinate.
  const PoseUncertainty fit = uncertainty_of(used, identity, intrinsics, solution, false);
  const double lever_m = (solution.X_BaseCamera.translation() - params.X_BaseBoard.translation()).norm();
  // A misplaced target moves the whole solution with it: its rotation error swings the camera about the target.
  result.uncertainty.sigma_rotation_rad = std::hypot(fit.sigma_rotation_rad, params.target_sigma_rotation_rad);
  result.uncertainty.sigma_translation_m =
      std::sqrt(fit.sigma_translation_m * fit.sigma_translation_m + params.target_sigma_translation_m * params.target_sigma_translation_m +
                std::pow(params.target_sigma_rotation_rad * lever_m, 2));
  result.views = view_residuals(used, identity, X_CameraBoard, intrinsics, solution);
  return result;
}

ExtrinsicsResult calibrate_eye_to_hand(const std::vector<ExtrinsicsView>& views, const CameraIntrinsics& intrinsics,
                                       const HandEyeParams& params) {
  params.validate();
  ExtrinsicsResult result;
  const std::vector<const ExtrinsicsView*> used = usable_views(views, result.skipped);
  if (static_cast<int>(used.size()) < params.min_views) {
    throw std::runtime_error("hand-eye: the board was found in " + std::to_string(used.size()) + " of " + std::to_string(views.size()) +
                             " views; need at least " + std::to_string(params.min_views) +
                             (result.skipped.empty() ? "" : ". Skipped:" + skipped_list(result.skipped)));
  }
  std::vector<Eigen::Isometry3d> X_BaseFlange;
  for (const auto* view : used) X_BaseFlange.push_back(view->X_BaseFlange);
  result.diversity = pose_diversity(X_BaseFlange, params.min_pair_rotation_rad);
  if (result.diversity.max_relative_rotation_rad <= params.min_pair_rotation_rad) {
    throw std::runtime_error("hand-eye: degenerate robot poses: the flange barely rotates between the " + std::to_string(used.size()) +
                             " views (largest relative rotation " + fixed(to_deg(result.diversity.max_relative_rotation_rad), 2) +
                             " deg); rotate it about at least two different axes");
  }
  if (result.diversity.axis_spread_rad < params.min_axis_spread_rad) {
    const Eigen::Vector3d a = result.diversity.least_rotated_axis_Flange;
    throw std::runtime_error("hand-eye: degenerate robot poses: all rotations between the " + std::to_string(used.size()) +
                             " views are about one axis (axis spread " + fixed(to_deg(result.diversity.axis_spread_rad), 2) + " deg < " +
                             fixed(to_deg(params.min_axis_spread_rad), 2) +
                             " deg); add views rotated about another axis, e.g. the flange axis (" + fixed(a.x(), 2) + ", " +
                             fixed(a.y(), 2) + ", " + fixed(a.z(), 2) + ")");
  }

  std::vector<Eigen::Isometry3d> X_CameraBoard;
  std::vector<cv::Mat> R_flange_base, t_flange_base, R_camera_board, t_camera_board;
  for (const auto* view : used) {
    X_CameraBoard.push_back(estimate_board_pose(view->observation, intrinsics).X_CameraTarget);
    const Eigen::Isometry3d X_FlangeBase = view->X_BaseFlange.inverse();
    R_flange_base.push_back(cv::Mat(detail::rotation_to_cv(X_FlangeBase.linear())).clone());
    t_flange_base.push_back(
        (cv::Mat_<double>(3, 1) << X_FlangeBase.translation().x(), X_FlangeBase.translation().y(), X_FlangeBase.translation().z()));
    const Eigen::Isometry3d& X = X_CameraBoard.back();
    R_camera_board.push_back(cv::Mat(detail::rotation_to_cv(X.linear())).clone());
    t_camera_board.push_back((cv::Mat_<double>(3, 1) << X.translation().x(), X.translation().y(), X.translation().z()));
  }

  const auto flange_boards = [&](const Eigen::Isometry3d& X_BaseCamera) {
    std::vector<Eigen::Isometry3d> X_FlangeBoard;
    for (std::size_t i = 0; i < used.size(); ++i) X_FlangeBoard.push_back(X_BaseFlange[i].inverse() * X_BaseCamera * X_CameraBoard[i]);
    return X_FlangeBoard;
  };

  for (const HandEyeMethod method : kHandEyeMethods) {
    cv::Mat R, t;
    cv::calibrateHandEye(R_flange_base, t_flange_base, R_camera_board, t_camera_board, R, t, cv_method(method));
    HandEyeEstimate estimate;
    estimate.method = method;
    // Re-orthonormalise: some methods return a rotation that is orthonormal only to ~1e-8.
    estimate.X_BaseCamera.linear() = detail::nearest_rotation(detail::rotation_from_cv(R));
    estimate.X_BaseCamera.translation() = Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
    if (estimate.X_BaseCamera.matrix().allFinite()) {
      const Mean loop = mean_pose(flange_boards(estimate.X_BaseCamera));
      estimate.loop_translation_rms_m = loop.translation_rms_m;
      estimate.loop_rotation_rms_rad = loop.rotation_rms_rad;
    } else {
      estimate.loop_translation_rms_m = estimate.loop_rotation_rms_rad = std::numeric_limits<double>::infinity();
    }
    result.methods.push_back(estimate);
  }

  // Starts in order of their loop residual; a later start replaces the kept one only when it
  // reaches a clearly lower cost (a different minimum), so the report names the natural start.
  std::vector<const HandEyeEstimate*> starts;
  for (const auto& estimate : result.methods) {
    if (!std::isfinite(estimate.loop_translation_rms_m)) continue;
    if (params.initial_method && estimate.method != *params.initial_method) continue;
    starts.push_back(&estimate);
  }
  std::sort(starts.begin(), starts.end(),
            [](const HandEyeEstimate* a, const HandEyeEstimate* b) { return a->loop_translation_rms_m < b->loop_translation_rms_m; });
  std::optional<Refinement> best;
  for (const HandEyeEstimate* estimate : starts) {
    Refinement r = refine(used, X_BaseFlange, intrinsics, estimate->X_BaseCamera, mean_pose(flange_boards(estimate->X_BaseCamera)).X, true);
    if (!best || r.summary.rms < best->summary.rms * (1.0 - 1e-6)) {
      best = std::move(r);
      result.initial_method = estimate->method;
    }
  }
  if (!best) {
    throw std::runtime_error("hand-eye: no method found a finite solution for the " + std::to_string(used.size()) + " views");
  }
  result.X_BaseCamera = best->X_BaseCamera;
  result.X_AnchorBoard = best->X_AnchorBoard;
  result.reprojection_rms_px = best->summary.rms * std::sqrt(2.0);  // Per corner (2 residuals), not per coordinate.
  result.views = view_residuals(used, X_BaseFlange, X_CameraBoard, intrinsics, *best);
  if (result.reprojection_rms_px > params.max_reprojection_rms_px) {
    const auto worst = std::max_element(result.views.begin(), result.views.end(), [](const ViewResidual& a, const ViewResidual& b) {
      return a.reprojection_rms_px < b.reprojection_rms_px;
    });
    throw std::runtime_error("hand-eye: the solution reprojects with RMS " + fixed(result.reprojection_rms_px, 2) + " px > " +
                             fixed(params.max_reprojection_rms_px, 2) + " px (worst view '" + worst->view + "' " +
                             fixed(worst->reprojection_rms_px, 2) +
                             " px); check that each image matches its robot pose, the board size and the intrinsics");
  }
  result.uncertainty = uncertainty_of(used, X_BaseFlange, intrinsics, *best, true);
  for (const auto& estimate : result.methods) {
    if (!std::isfinite(estimate.loop_translation_rms_m)) continue;
    result.method_spread_translation_m =
        std::max(result.method_spread_translation_m, (estimate.X_BaseCamera.translation() - result.X_BaseCamera.translation()).norm());
    result.method_spread_rotation_rad = std::max(result.method_spread_rotation_rad,
                                                 rotation_angle_between_rad(estimate.X_BaseCamera.linear(), result.X_BaseCamera.linear()));
  }
  return result;
}

}  // namespace dynzone::calibration
