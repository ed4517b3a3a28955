// Intrinsics against OpenCV's classic chessboard set and its reference result, against rendered tag
// grids with known intrinsics, and the camera_info file format.
#include "tests/support/error_of.hpp"
#include "calibration/intrinsics_calibration.hpp"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "calibration/camera_info_file.hpp"
#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::calibration {
namespace {

const std::filesystem::path kChessDir = std::filesystem::path(DYNZONE_THIRD_PARTY_DIR) / "calibration/opencv-chessboard";

// OpenCV's reference (left_intrinsics.yml, computed with a fixed aspect ratio).
constexpr double kRefFx = 535.91573396163199, kRefCx = 342.28315473308373, kRefCy = 235.57082909788173;

std::vector<NamedImage> chessboard_views() {
  std::vector<NamedImage> views;
  for (const auto& path : list_image_files(kChessDir)) views.push_back({path.filename().string(), load_gray_image(path)});
  return views;
}

const ChessboardSpec kChessboard{9, 6, 0.025};

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::path(DYNZONE_BINARY_DIR) / "calibration_test_tmp" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

using test::error_of;

class OpenCvChessboard : public ::testing::TestWithParam<bool> {};

// With the reference's own setting (fixed aspect ratio) and without it.
TEST_P(OpenCvChessboard, MatchesReferenceWithinHalfPercentAndOnePixel) {
  IntrinsicsParams params;
  params.fix_aspect_ratio = GetParam();
  const std::vector<NamedImage> views = chessboard_views();
  ASSERT_EQ(views.size(), 13u);
  const IntrinsicsResult r = calibrate_intrinsics(views, kChessboard, params);
  std::printf("  fix_aspect_ratio=%d: fx %.2f fy %.2f cx %.2f cy %.2f rms %.3f px (reference fx %.2f cx %.2f cy %.2f)\n", GetParam(),
              r.intrinsics.fx_px, r.intrinsics.fy_px, r.intrinsics.cx_px, r.intrinsics.cy_px, r.rms_px, kRefFx, kRefCx, kRefCy);
  EXPECT_EQ(r.views.size(), 13u);
  EXPECT_TRUE(r.skipped.empty());
  EXPECT_LT(std::abs(r.intrinsics.fx_px - kRefFx) / kRefFx, 0.005);
  EXPECT_LT(std::abs(r.intrinsics.fy_px - kRefFx) / kRefFx, 0.005);
  EXPECT_LT(std::abs(r.intrinsics.cx_px - kRefCx), 1.0);
  EXPECT_LT(std::abs(r.intrinsics.cy_px - kRefCy), 1.0);
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_EQ(r.intrinsics.width_px, 640);
  EXPECT_EQ(r.intrinsics.height_px, 480);
  double sum_sq = 0.0;
  int points = 0;
  for (const auto& v : r.views) {
    EXPECT_EQ(v.points, 54);
    sum_sq += v.rms_px * v.rms_px * v.points;
    points += v.points;
  }
  EXPECT_NEAR(std::sqrt(sum_sq / points), r.rms_px, 1e-6);  // Per-view errors add up to the RMS.
}

INSTANTIATE_TEST_SUITE_P(AspectRatio, OpenCvChessboard, ::testing::Bool());

// A view without the board is named and skipped; too few views is an error that names them.
TEST(Intrinsics, ViewsWithoutTheBoardAreNamedAndSkipped) {
  std::vector<NamedImage> views = chessboard_views();
  views.push_back({"blank.png", GrayImage(640, 480, 128)});
  const IntrinsicsResult r = calibrate_intrinsics(views, kChessboard, IntrinsicsParams{});
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].view, "blank.png");
  EXPECT_EQ(r.skipped[0].reason, "no chessboard 9x6 found");

  // The 9x6 board is not a 7x5 board... findChessboardCorners finds none of the 13.
  const std::string message = error_of([&] { calibrate_intrinsics(chessboard_views(), ChessboardSpec{7, 7, 0.025}, {}); });
  EXPECT_NE(message.find("found in 0 of 13 views"), std::string::npos) << message;
  EXPECT_NE(message.find("'left01.jpg' (no chessboard 7x7 found)"), std::string::npos) << message;
}

TEST(Intrinsics, DifferentImageSizesAreAnError) {
  std::vector<NamedImage> views = chessboard_views();
  views.push_back({"big.png", GrayImage(1280, 720, 0)});
  const std::string message = error_of([&] { calibrate_intrinsics(views, kChessboard, {}); });
  EXPECT_NE(message.find("'big.png' is 1280x720 but view 'left01.jpg' is 640x480"), std::string::npos) << message;
  EXPECT_NE(error_of([&] { calibrate_intrinsics({}, kChessboard, {}); }).find("no views"), std::string::npos);
}

// A rendered 5x4 tag grid from 14 poses through a camera with known plumb_bob distortion.
TEST(Intrinsics, TagGridRecoversKnownIntrinsics) {
  CameraIntrinsics truth = testing::vga_camera();
  truth.fx_px = 610.0;
  truth.fy_px = 612.5;
  truth.cx_px = 322.4;
  truth.cy_px = 236.8;
  truth.distortion << -0.18, 0.06, 0.0008, -0.0006, 0.0;
  const TagBoard board = TagBoard::grid("tag36h11", 5, 4, 0.04, 0.01, 0);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<NamedImage> views;
  for (int i = 0; i < 14; ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = testing::rpy_deg(30.0 * unit(rng), 30.0 * unit(rng), 15.0 * unit(rng));
    X.translation() = Eigen::Vector3d(0.06 * unit(rng), 0.04 * unit(rng), 0.42 + 0.05 * unit(rng));
    views.push_back({"grid" + std::to_string(i), testing::render_board_view(board, truth, X, {}, rng())});
  }
  views.push_back({"empty", GrayImage(640, 480, 200)});
  IntrinsicsParams params;
  params.fix_k3 = true;
  const IntrinsicsResult r = calibrate_intrinsics(views, board, params);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_NE(r.skipped[0].reason.find("only 0 of 20 board tags found (need 4)"), std::string::npos) << r.skipped[0].reason;
  std::printf("  fx %.2f (%.2f) fy %.2f (%.2f) cx %.2f (%.2f) cy %.2f (%.2f) k1 %.4f (%.4f) rms %.3f\n", r.intrinsics.fx_px, truth.fx_px,
              r.intrinsics.fy_px, truth.fy_px, r.intrinsics.cx_px, truth.cx_px, r.intrinsics.cy_px, truth.cy_px, r.intrinsics.distortion[0],
              truth.distortion[0], r.rms_px);
  EXPECT_LT(std::abs(r.intrinsics.fx_px - truth.fx_px) / truth.fx_px, 0.005);
  EXPECT_LT(std::abs(r.intrinsics.fy_px - truth.fy_px) / truth.fy_px, 0.005);
  EXPECT_LT(std::abs(r.intrinsics.cx_px - truth.cx_px), 1.0);
  EXPECT_LT(std::abs(r.intrinsics.cy_px - truth.cy_px), 1.0);
  EXPECT_NEAR(r.intrinsics.distortion[0], truth.distortion[0], 0.01);
  EXPECT_LT(r.rms_px, 0.2);
}

// Our plumb_bob projection against OpenCV's, the independent implementation.
TEST(CameraIntrinsics, ProjectionEqualsCvProjectPoints) {
  CameraIntrinsics k = testing::hd_camera();
  k.distortion << -0.21, 0.13, 0.002, -0.001, -0.04;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 100; ++i) points.emplace_back(u(rng), u(rng), 1.0 + u(rng));
  const cv::Matx33d K(k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
  std::vector<double> dist(k.distortion.data(), k.distortion.data() + 5);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, projected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d p = k.project_px({points[i].x, points[i].y, points[i].z});
    EXPECT_NEAR(p.x(), projected[i].x, 1e-9);
    EXPECT_NEAR(p.y(), projected[i].y, 1e-9);
  }
}

TEST(CameraInfoFile, RoundTripAndRosKeys) {
  const IntrinsicsResult r = calibrate_intrinsics(chessboard_views(), kChessboard, IntrinsicsParams{});
  const auto path = temp_dir("camera_info") / "camera.yaml";
  write_camera_info_file(path, r, "left");
  const CameraIntrinsics back = read_camera_info_file(path);
  EXPECT_EQ(back.width_px, 640);
  EXPECT_DOUBLE_EQ(back.fx_px, r.intrinsics.fx_px);
  EXPECT_DOUBLE_EQ(back.cy_px, r.intrinsics.cy_px);
  EXPECT_TRUE(back.distortion.isApprox(r.intrinsics.distortion, 1e-14));
  const std::string text = camera_info_yaml(r, "left");
  for (const char* key : {"image_width: 640", "camera_name: left", "distortion_model: plumb_bob",
                          "camera_matrix:", "rectification_matrix:", "projection_matrix:", "rms_reprojection_error_px:", "left14.jpg:"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
}

// A ROS-written camera_info (as camera_calibration writes it) is read.
TEST(CameraInfoFile, ReadsRosCameraInfo) {
  const std::string ros = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [535.9, 0, 342.3, 0, 535.9, 235.6, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.266, -0.0386, 0.00178, -0.00028, 0.238]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [535.9, 0, 342.3, 0, 0, 535.9, 235.6, 0, 0, 0, 1, 0]
)";
  const CameraIntrinsics k = parse_camera_info(ros, "ros.yaml");
  EXPECT_DOUBLE_EQ(k.fx_px, 535.9);
  EXPECT_DOUBLE_EQ(k.distortion[4], 0.238);
}

TEST(CameraInfoFile, StrictErrorsNameFileAndKey) {
  const std::string good =
      "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n"
      "distortion_model: plumb_bob\ndistortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n";
  EXPECT_NO_THROW(parse_camera_info(good, "c.yaml"));
  const auto expect_error = [](const std::string& text, const std::string& fragment) {
    const std::string message = error_of([&] { parse_camera_info(text, "c.yaml"); });
    EXPECT_NE(message.find(fragment), std::string::npos) << "got: " << message;
  };
  expect_error(good + "colour: red\n", "c.yaml: colour: unknown key");
  expect_error("image_width: 640\n", "c.yaml: image_height: missing key");
  expect_error(std::string(good).replace(good.find("plumb_bob"), 9, "equidistant"), "distortion_model = 'equidistant' is not supported");
  expect_error(std::string(good).replace(good.find("500, 0, 320"), 11, "500, 2, 320"), "camera_matrix must be [fx 0 cx");
  expect_error(std::string(good).replace(good.find("[0, 0, 0, 0, 0]"), 15, "[0, 0, 0, 0]"),
               "c.yaml: distortion_coefficients.data has 4 values, expected 5");
  expect_error(std::string(good).replace(good.find("640"), 3, "abc"), "c.yaml: image_width = 'abc' is not an integer");
  expect_error(std::string(good).replace(good.find("320"), 3, "900"), "c.yaml: cx = 900 must lie inside the image width");
  expect_error("image_width: [640\n", "c.yaml:");
  EXPECT_NE(error_of([] { read_camera_info_file("/nonexistent/camera.yaml"); }).find("'/nonexistent/camera.yaml'"), std::string::npos);
  // Issue #15: repeated keys (yaml-cpp keeps the first), implausible values, a device as the file.
  expect_error(good + "image_width: 64\n", "c.yaml: duplicate key 'image_width' (line 6)");
  expect_error(std::string(good).replace(good.find("500, 0, 320"), 3, "5e9"), "c.yaml: fx = 5000000000 must lie in (0, 64000");
  expect_error(std::string(good).replace(good.find("[0, 0, 0, 0, 0]"), 15, "[1e300, 0, 0, 0, 0]"),
               "distortion_coefficients[0] = 1e+300 must be finite and within +-1000");
  EXPECT_NE(error_of([] { read_camera_info_file("/dev/zero"); }).find("'/dev/zero': not a regular file"), std::string::npos);
}

}  // namespace
}  // namespace dynzone::calibration
