#include "calibration/pose_estimation.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "calibration/detail/opencv_bridge.hpp"

namespace dynzone::calibration {
namespace {

constexpr double kCornerSigns[4][2] = {{-1.0, 1.0}, {1.0, 1.0}, {1.0, -1.0}, {-1.0, -1.0}};

bool has_distortion(const CameraIntrinsics& intrinsics) { return !intrinsics.distortion.isZero(0.0); }

// Corners mapped to where an ideal (distortion-free) camera with the same K would see them.
std::array<cv::Point2d, 4> undistorted_corners_px(const TagDetection& detection, const CameraIntrinsics& intrinsics) {
  std::vector<cv::Point2d> distorted, ideal;
  for (const auto& c : detection.corners_px) distorted.emplace_back(c.x(), c.y());
  if (has_distortion(intrinsics)) {
    const cv::Matx33d K = detail::camera_matrix(intrinsics);
    cv::undistortPoints(distorted, ideal, K, detail::distortion(intrinsics), cv::noArray(), K);
  } else {
    ideal = distorted;
  }
  return {ideal[0], ideal[1], ideal[2], ideal[3]};
}

// Owns the matd_t blocks the library's pose call reads and writes. Debian's libapriltag does not
// export matd_create/matd_destroy; in 3.3 a matd_t is one malloc'ed block (header + data), so it
// is created with calloc and released with free ([apriltag]: apriltag_pose.c).
struct Matd {
  matd_t* m;
  explicit Matd(matd_t* owned) : m(owned) {}
  static Matd create(unsigned rows, unsigned cols) {
    auto* block = static_cast<matd_t*>(std::calloc(1, sizeof(matd_t) + sizeof(double) * rows * cols));
    if (block == nullptr) throw std::bad_alloc();
    block->nrows = rows;
    block->ncols = cols;
    return Matd(block);
  }
  ~Matd() { std::free(m); }
  Matd(const Matd&) = delete;
  Matd& operator=(const Matd&) = delete;
  Matd(Matd&& other) noexcept : m(other.m) { other.m = nullptr; }
};

TargetPose apriltag_pose(const TagDetection& detection, const CameraIntrinsics& intrinsics, double tag_size_m) {
  const std::array<cv::Point2d, 4> corners = undistorted_corners_px(detection, intrinsics);
  // The library initialises from the detection's homography, which maps tag coordinates
  // (±1, ±1) in corner order onto the corners; rebuild it for the undistorted corners.
  std::vector<cv::Point2d> tag_xy, image_xy(corners.begin(), corners.end());
  for (const auto& sign : kCornerSigns) tag_xy.emplace_back(sign[0], sign[1]);
  const cv::Mat H = cv::findHomography(tag_xy, image_xy, 0);
  if (H.empty()) throw std::runtime_error("tag " + std::to_string(detection.id) + ": degenerate corners, no homography");
  Matd H_matd = Matd::create(3, 3);
  for (int i = 0; i < 9; ++i) H_matd.m->data[i] = H.at<double>(i / 3, i % 3);

  apriltag_detection_t det{};
  det.id = detection.id;
  det.hamming = detection.hamming;
  det.decision_margin = static_cast<float>(detection.decision_margin);
  det.H = H_matd.m;
  for (int k = 0; k < 4; ++k) {
    det.p[k][0] = corners[k].x;
    det.p[k][1] = corners[k].y;
  }
  const cv::Point2d centre = (corners[0] + corners[2]) * 0.5;
  det.c[0] = centre.x;
  det.c[1] = centre.y;

  apriltag_detection_info_t info{&det, tag_size_m, intrinsics.fx_px, intrinsics.fy_px, intrinsics.cx_px, intrinsics.cy_px};
  apriltag_pose_t pose{nullptr, nullptr};
  estimate_tag_pose(&info, &pose);
  const Matd R(pose.R), t(pose.t);

  TargetPose result;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) result.X_CameraTarget.linear()(r, c) = MATD_EL(R.m, r, c);
    result.X_CameraTarget.translation()[r] = MATD_EL(t.m, r, 0);
  }
  return result;
}

TargetPose ippe_square_pose(const TagDetection& detection, const CameraIntrinsics& intrinsics, double tag_size_m) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int k = 0; k < 4; ++k) {
    object.emplace_back(0.5 * tag_size_m * kCornerSigns[k][0], 0.5 * tag_size_m * kCornerSigns[k][1], 0.0);
    image.emplace_back(detection.corners_px[k].x(), detection.corners_px[k].y());
  }
  cv::Vec3d rvec, tvec;
  if (!cv::solvePnP(object, image, detail::camera_matrix(intrinsics), detail::distortion(intrinsics), rvec, tvec, false,
                    cv::SOLVEPNP_IPPE_SQUARE)) {
    throw std::runtime_error("tag " + std::to_string(detection.id) + ": IPPE found no pose");
  }
  return {detail::to_isometry(rvec, tvec), 0.0};
}

}  // namespace

std::string to_string(TagPoseMethod method) { return method == TagPoseMethod::kAprilTag ? "apriltag" : "ippe"; }

TagPoseMethod parse_tag_pose_method(const std::string& text) {
  if (text == "apriltag") return TagPoseMethod::kAprilTag;
  if (text == "ippe") return TagPoseMethod::kIppe;
  throw std::invalid_argument("pose method '" + text + "' is unknown; use apriltag or ippe");
}

TargetPose estimate_tag_pose(const TagDetection& detection, const CameraIntrinsics& intrinsics, double tag_size_m, TagPoseMethod method) {
  if (!(tag_size_m > 0.0)) throw std::invalid_argument("tag_size_m = " + std::to_string(tag_size_m) + " must be > 0");
  TargetPose pose = method == TagPoseMethod::kAprilTag ? apriltag_pose(detection, intrinsics, tag_size_m)
                                                       : ippe_square_pose(detection, intrinsics, tag_size_m);
  const TagBoard board = TagBoard::single(detection.family, detection.id, tag_size_m);
  pose.reprojection_rms_px = reprojection_rms_px(observe_tag_board(board, {detection}), intrinsics, pose.X_CameraTarget);
  return pose;
}

TargetPose estimate_board_pose(const BoardObservation& observation, const CameraIntrinsics& intrinsics) {
  if (observation.points_Board.size() < 4) {
    throw std::invalid_argument("board pose needs at least 4 points, got " + std::to_string(observation.points_Board.size()));
  }
  const std::vector<cv::Point3d> object = detail::to_cv(observation.points_Board);
  const std::vector<cv::Point2d> image = detail::to_cv(observation.points_px);
  const cv::Matx33d K = detail::camera_matrix(intrinsics);
  const cv::Mat dist = detail::distortion(intrinsics);
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(object, image, K, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
    throw std::runtime_error("board pose: IPPE found no pose");
  }
  cv::solvePnPRefineLM(object, image, K, dist, rvec, tvec);
  TargetPose pose{detail::to_isometry(cv::Vec3d(rvec), cv::Vec3d(tvec)), 0.0};
  pose.reprojection_rms_px = reprojection_rms_px(observation, intrinsics, pose.X_CameraTarget);
  return pose;
}

double reprojection_rms_px(const BoardObservation& observation, const CameraIntrinsics& intrinsics,
                           const Eigen::Isometry3d& X_CameraBoard) {
  if (observation.points_Board.empty()) return 0.0;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < observation.points_Board.size(); ++i) {
    const Eigen::Vector3d p_Camera = X_CameraBoard * observation.points_Board[i];
    if (p_Camera.z() <= 0.0) return std::numeric_limits<double>::infinity();
    sum_sq += (intrinsics.project_px(p_Camera) - observation.points_px[i]).squaredNorm();
  }
  return std::sqrt(sum_sq / static_cast<double>(observation.points_Board.size()));
}

}  // namespace dynzone::calibration
