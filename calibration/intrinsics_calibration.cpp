#include "calibration/intrinsics_calibration.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cfloat>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "calibration/detail/opencv_bridge.hpp"

namespace dynzone::calibration {
namespace {

BoardObservation find_chessboard(const GrayImage& image, const ChessboardSpec& board, std::string& why_not) {
  const cv::Mat mat = detail::as_mat(image);
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(mat, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    why_not = "no chessboard " + std::to_string(board.inner_cols) + "x" + std::to_string(board.inner_rows) + " found";
    return {};
  }
  cv::cornerSubPix(mat, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.0001));
  BoardObservation obs;
  obs.points_Board = board.corners_Board();
  for (const auto& c : corners) obs.points_px.emplace_back(c.x, c.y);
  return obs;
}

BoardObservation find_tag_board(const GrayImage& image, const TagBoard& board, const TagDetector& detector, int min_tags,
                                std::string& why_not) {
  BoardObservation obs = observe_tag_board(board, detector.detect(image));
  if (obs.tags_found < min_tags) {
    why_not = "only " + std::to_string(obs.tags_found) + " of " + std::to_string(board.tags.size()) + " board tags found (need " +
              std::to_string(min_tags) + ")";
    if (obs.duplicate_ids > 0) why_not += ", " + std::to_string(obs.duplicate_ids) + " ids seen twice";
    return {};
  }
  return obs;
}

}  // namespace

void IntrinsicsParams::validate() const {
  if (min_views < 1) throw std::invalid_argument("min_views = " + std::to_string(min_views) + " must be >= 1");
  if (min_tags_per_view < 1) {
    throw std::invalid_argument("min_tags_per_view = " + std::to_string(min_tags_per_view) + " must be >= 1");
  }
  detector.validate();
}

IntrinsicsResult calibrate_intrinsics(const std::vector<NamedImage>& views, const BoardSpec& board, const IntrinsicsParams& params) {
  params.validate();
  if (views.empty()) throw std::runtime_error("intrinsics: no views given");
  std::unique_ptr<TagDetector> detector;
  if (const auto* tags = std::get_if<TagBoard>(&board)) {
    TagDetectorParams detector_params = params.detector;
    detector_params.family = tags->family;
    detector = std::make_unique<TagDetector>(detector_params);
  }

  IntrinsicsResult result;
  result.board = describe(board);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<std::string> used_names;
  const GrayImage& first = views.front().image;
  for (const NamedImage& view : views) {
    if (view.image.width_px != first.width_px || view.image.height_px != first.height_px) {
      throw std::runtime_error("intrinsics: view '" + view.name + "' is " + std::to_string(view.image.width_px) + "x" +
                               std::to_string(view.image.height_px) + " but view '" + views.front().name + "' is " +
                               std::to_string(first.width_px) + "x" + std::to_string(first.height_px) +
                               "; all views must come from the same camera mode");
    }
    std::string why_not;
    const BoardObservation obs = std::holds_alternative<ChessboardSpec>(board)
                                     ? find_chessboard(view.image, std::get<ChessboardSpec>(board), why_not)
                                     : find_tag_board(view.image, std::get<TagBoard>(board), *detector, params.min_tags_per_view, why_not);
    if (obs.points_px.empty()) {
      result.skipped.push_back({view.name, why_not});
      continue;
    }
    std::vector<cv::Point3f> object;
    std::vector<cv::Point2f> image;
    for (std::size_t i = 0; i < obs.points_px.size(); ++i) {
      const Eigen::Vector3d& p = obs.points_Board[i];
      object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      image.emplace_back(static_cast<float>(obs.points_px[i].x()), static_cast<float>(obs.points_px[i].y()));
    }
    object_points.push_back(std::move(object));
    image_points.push_back(std::move(image));
    used_names.push_back(view.name);
  }
  if (static_cast<int>(used_names.size()) < params.min_views) {
    std::ostringstream msg;
    msg << "intrinsics: the board (" << result.board << ") was found in " << used_names.size() << " of " << views.size()
        << " views; need at least " << params.min_views << ". Skipped:";
    for (const auto& s : result.skipped) msg << " '" << s.view << "' (" << s.reason << ")";
    throw std::runtime_error(msg.str());
  }

  int flags = 0;
  if (params.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (params.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (params.fix_k3) flags |= cv::CALIB_FIX_K3;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat dist = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat sigma_intrinsics, sigma_extrinsics, per_view;
  const cv::Size size(first.width_px, first.height_px);
  result.rms_px = cv::calibrateCamera(object_points, image_points, size, K, dist, rvecs, tvecs, sigma_intrinsics, sigma_extrinsics,
                                      per_view, flags, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, DBL_EPSILON));

  CameraIntrinsics& intr = result.intrinsics;
  intr.width_px = size.width;
  intr.height_px = size.height;
  intr.fx_px = K.at<double>(0, 0);
  intr.fy_px = K.at<double>(1, 1);
  intr.cx_px = K.at<double>(0, 2);
  intr.cy_px = K.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) intr.distortion[i] = dist.at<double>(0, i);
  for (int i = 0; i < 4; ++i) result.sigma_fx_fy_cx_cy_px[i] = sigma_intrinsics.at<double>(i, 0);
  for (std::size_t v = 0; v < used_names.size(); ++v) {
    result.views.push_back({used_names[v], per_view.at<double>(static_cast<int>(v), 0), static_cast<int>(image_points[v].size())});
  }
  intr.validate("intrinsics calibration result");
  return result;
}

}  // namespace dynzone::calibration
