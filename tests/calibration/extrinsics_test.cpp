// Camera-to-robot extrinsics against synthetic ground truth: exact observations (the eye-to-hand recipe of [opencv]
// for cv::calibrateHandEye), and rendered, blurred, noisy images of a flange board at 15 robot poses.
#include "tests/support/error_of.hpp"
#include "calibration/extrinsics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>

#include "calibration/pose_estimation.hpp"
#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::calibration {
namespace {

using testing::pose_error;
using testing::rpy_deg;

constexpr double kDeg = std::numbers::pi / 180.0;

const testing::HandEyeScene kScene = testing::make_hand_eye_scene(0, 0, false);
const Eigen::Isometry3d& true_X_BaseCamera() { return kScene.X_BaseCamera; }
const Eigen::Isometry3d& true_X_FlangeBoard() { return kScene.X_FlangeBoard; }
const TagBoard& flange_board() { return kScene.board; }

// Noise-free board poses of the scene's distribution.
std::vector<Eigen::Isometry3d> camera_board_poses(int count, std::uint32_t seed) {
  return testing::make_hand_eye_scene(count, seed, false).X_CameraBoard;
}

// Robot pose noise as in the scene: 0.1 mm, 0.02 deg (3D RMS).
Eigen::Isometry3d with_robot_noise(const Eigen::Isometry3d& X, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Isometry3d noisy = X;
  noisy.translation() += 1e-4 / std::sqrt(3.0) * Eigen::Vector3d(n(rng), n(rng), n(rng));
  const Eigen::Vector3d w = 0.02 * kDeg / std::sqrt(3.0) * Eigen::Vector3d(n(rng), n(rng), n(rng));
  noisy.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * X.linear();
  return noisy;
}

// Exact corner projections, no image: every method must then be exact.
TEST(HandEye, NoiseFreeObservationsGiveTheExactPoseForAllFiveMethods) {
  const CameraIntrinsics camera = testing::hd_camera();
  const TagBoard board = flange_board();
  std::vector<ExtrinsicsView> views;
  for (const auto& X_CameraBoard : camera_board_poses(10, 7)) {
    ExtrinsicsView view;
    view.name = "view" + std::to_string(views.size());
    view.X_BaseFlange = true_X_BaseCamera() * X_CameraBoard * true_X_FlangeBoard().inverse();
    for (std::size_t t = 0; t < board.tags.size(); ++t) {
      for (const auto& p : board.corners_Board(t)) {
        view.observation.points_Board.push_back(p);
        view.observation.points_px.push_back(camera.project_px(X_CameraBoard * p));
      }
    }
    view.observation.tags_found = 4;
    views.push_back(view);
  }
  const ExtrinsicsResult result = calibrate_eye_to_hand(views, camera, HandEyeParams{});
  ASSERT_EQ(result.methods.size(), 5u);
  for (const auto& m : result.methods) {
    const auto e = pose_error(m.X_BaseCamera, true_X_BaseCamera());
    EXPECT_LT(e.translation_m, 1e-6) << to_string(m.method);
    EXPECT_LT(e.rotation_deg, 1e-5) << to_string(m.method);
  }
  const auto e = pose_error(result.X_BaseCamera, true_X_BaseCamera());
  EXPECT_LT(e.translation_m, 1e-7);
  EXPECT_LT(pose_error(result.X_AnchorBoard, true_X_FlangeBoard()).translation_m, 1e-7);
  EXPECT_LT(result.reprojection_rms_px, 1e-6);
}

// Detected board corners of the scene's rendered images, paired with the measured robot poses.
std::vector<ExtrinsicsView> detected_views(const testing::HandEyeScene& scene) {
  TagDetectorParams params;
  params.decimate = 1.0;
  const TagDetector detector(params);
  std::vector<ExtrinsicsView> views;
  for (std::size_t i = 0; i < scene.images.size(); ++i) {
    views.push_back(
        {"view" + std::to_string(i), observe_tag_board(scene.board, detector.detect(scene.images[i])), scene.X_BaseFlange_measured[i]});
  }
  return views;
}

// The acceptance test: 15 views at about 1 m, blur 0.8 px, noise 3 grey levels, robot
// noise 0.1 mm / 0.02 deg; X_BaseCamera within 2 mm and 0.2 deg.
TEST(HandEye, RenderedImagesGiveThePoseWithin2mmAnd0p2deg) {
  const testing::HandEyeScene scene = testing::make_hand_eye_scene(15, 2024, true);
  const ExtrinsicsResult result = calibrate_eye_to_hand(detected_views(scene), scene.camera, HandEyeParams{});
  EXPECT_TRUE(result.skipped.empty());
  for (const auto& m : result.methods) {
    const auto e = pose_error(m.X_BaseCamera, true_X_BaseCamera());
    RecordProperty(to_string(m.method) + "_error",
                   std::to_string(1e3 * e.translation_m) + " mm " + std::to_string(e.rotation_deg) + " deg");
    std::printf("  %-10s %6.2f mm %6.3f deg\n", to_string(m.method).c_str(), 1e3 * e.translation_m, e.rotation_deg);
  }
  const auto e = pose_error(result.X_BaseCamera, true_X_BaseCamera());
  std::printf("  refined    %6.2f mm %6.3f deg (from %s); sigma %.2f mm %.3f deg; bound at 1 m %.2f mm\n", 1e3 * e.translation_m,
              e.rotation_deg, to_string(result.initial_method).c_str(), 1e3 * result.uncertainty.sigma_translation_m,
              result.uncertainty.sigma_rotation_rad / kDeg, 1e3 * result.uncertainty.position_error_bound_m(1.0));
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
  // The stated bound covers the actual error of a point 1 m in front of the camera.
  const Eigen::Vector3d p_Camera(0.0, 0.0, 1.0);
  const double point_error_m = (result.X_BaseCamera * p_Camera - true_X_BaseCamera() * p_Camera).norm();
  EXPECT_LT(point_error_m, result.uncertainty.position_error_bound_m(1.0));
  EXPECT_LT(result.reprojection_rms_px, 0.3);
  EXPECT_GT(result.method_spread_translation_m, 0.0);
  EXPECT_EQ(result.views.size(), 15u);
}

// Lens distortion in the images is handled by the board pose and the refinement.
TEST(HandEye, DistortedImagesWithKnownDistortion) {
  CameraIntrinsics camera = testing::hd_camera();
  camera.distortion << -0.12, 0.08, 0.0007, -0.0004, -0.02;
  const testing::HandEyeScene scene = testing::make_hand_eye_scene(15, 77, true, 30.0, camera);
  const ExtrinsicsResult result = calibrate_eye_to_hand(detected_views(scene), camera, HandEyeParams{});
  const auto e = pose_error(result.X_BaseCamera, true_X_BaseCamera());
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
}

ExtrinsicsView exact_view(const CameraIntrinsics& camera, const Eigen::Isometry3d& X_CameraBoard, const std::string& name) {
  const TagBoard board = flange_board();
  ExtrinsicsView view;
  view.name = name;
  view.X_BaseFlange = true_X_BaseCamera() * X_CameraBoard * true_X_FlangeBoard().inverse();
  for (std::size_t t = 0; t < board.tags.size(); ++t) {
    for (const auto& p : board.corners_Board(t)) {
      view.observation.points_Board.push_back(p);
      view.observation.points_px.push_back(camera.project_px(X_CameraBoard * p));
    }
  }
  view.observation.tags_found = 4;
  return view;
}

using test::error_of;

// Relative rotations up to ~140° (yaw ±60° on top of ±35° tilts) with 0.15 px corner noise: some
// closed forms land decimetres off (with this seed Tsai and Daniilidis; over 29 seeds the failures
// came with pairs rotating > ~120°), the multi-start refinement still finds the optimum.
TEST(HandEye, LargeRotationsAreRecoveredByTheRefinement) {
  const CameraIntrinsics camera = testing::hd_camera();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> pixel_noise(0.0, 0.15);
  std::vector<ExtrinsicsView> views;
  for (int i = 0; i < 15; ++i) {
    Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
    X_CameraBoard.linear() = rpy_deg(35.0 * unit(rng), 35.0 * unit(rng), 60.0 * unit(rng));
    X_CameraBoard.translation() = Eigen::Vector3d(0.15 * unit(rng), 0.1 * unit(rng), 1.0 + 0.1 * unit(rng));
    ExtrinsicsView view = exact_view(camera, X_CameraBoard, "v" + std::to_string(i));
    for (auto& p : view.observation.points_px) p += Eigen::Vector2d(pixel_noise(rng), pixel_noise(rng));
    view.X_BaseFlange = with_robot_noise(view.X_BaseFlange, rng);
    views.push_back(view);
  }
  const ExtrinsicsResult result = calibrate_eye_to_hand(views, camera, HandEyeParams{});
  double worst_closed_form_m = 0.0;
  for (const auto& m : result.methods) {
    const auto e = pose_error(m.X_BaseCamera, true_X_BaseCamera());
    std::printf("  %-10s %8.2f mm %6.3f deg\n", to_string(m.method).c_str(), 1e3 * e.translation_m, e.rotation_deg);
    worst_closed_form_m = std::max(worst_closed_form_m, e.translation_m);
  }
  EXPECT_GT(worst_closed_form_m, 0.02) << "the scenario should defeat at least one closed form";
  EXPECT_GT(result.method_spread_translation_m, 0.02);
  const auto e = pose_error(result.X_BaseCamera, true_X_BaseCamera());
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
}

// A view whose image does not belong to its robot pose (swapped) is caught by the reprojection check.
TEST(HandEye, MismatchedImageAndPoseIsRejected) {
  const CameraIntrinsics camera = testing::hd_camera();
  std::vector<ExtrinsicsView> views;
  const std::vector<Eigen::Isometry3d> poses = camera_board_poses(8, 11);
  for (std::size_t i = 0; i < poses.size(); ++i) views.push_back(exact_view(camera, poses[i], "v" + std::to_string(i) + ".png"));
  std::swap(views[2].X_BaseFlange, views[5].X_BaseFlange);
  const std::string message = error_of([&] { calibrate_eye_to_hand(views, camera, HandEyeParams{}); });
  EXPECT_NE(message.find("reprojects with RMS"), std::string::npos) << message;
  EXPECT_NE(message.find("worst view"), std::string::npos) << message;
}

TEST(HandEye, DegenerateRotationsAboutOneAxisAreRejected) {
  const CameraIntrinsics camera = testing::hd_camera();
  std::vector<ExtrinsicsView> views;
  // The flange turns only about its own z axis (board normal): one rotation axis.
  for (int i = 0; i < 8; ++i) {
    Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
    X_CameraBoard.linear() = rpy_deg(0.0, 0.0, 10.0 * i);
    X_CameraBoard.translation() = Eigen::Vector3d(0.02 * i, 0.0, 1.0);
    views.push_back(exact_view(camera, X_CameraBoard, "v" + std::to_string(i)));
  }
  const std::string message = error_of([&] { calibrate_eye_to_hand(views, camera, HandEyeParams{}); });
  EXPECT_NE(message.find("about one axis"), std::string::npos) << message;
  EXPECT_NE(message.find("8 views"), std::string::npos) << message;

  // Pure translations: no rotation at all.
  for (auto& v : views) v.X_BaseFlange.linear() = views.front().X_BaseFlange.linear();
  const std::string none = error_of([&] { calibrate_eye_to_hand(views, camera, HandEyeParams{}); });
  EXPECT_NE(none.find("barely rotates"), std::string::npos) << none;
}

TEST(HandEye, TooFewViewsAndViewsWithoutTheBoardAreNamed) {
  const CameraIntrinsics camera = testing::hd_camera();
  const std::vector<Eigen::Isometry3d> poses = camera_board_poses(4, 3);
  std::vector<ExtrinsicsView> views = {exact_view(camera, poses[0], "a.png"), exact_view(camera, poses[1], "b.png")};
  ExtrinsicsView blank;
  blank.name = "empty.png";
  views.push_back(blank);
  const std::string message = error_of([&] { calibrate_eye_to_hand(views, camera, HandEyeParams{}); });
  EXPECT_NE(message.find("2 of 3 views"), std::string::npos) << message;
  EXPECT_NE(message.find("'empty.png' (no board tag found)"), std::string::npos) << message;

  views.push_back(exact_view(camera, poses[2], "c.png"));
  views.push_back(exact_view(camera, poses[3], "d.png"));
  const ExtrinsicsResult result = calibrate_eye_to_hand(views, camera, HandEyeParams{});
  ASSERT_EQ(result.skipped.size(), 1u);
  EXPECT_EQ(result.skipped[0].view, "empty.png");
  EXPECT_EQ(result.views.size(), 4u);
}

TEST(PoseDiversity, AxisSpreadOfOneTwoAndThreeAxes) {
  const auto spread_deg = [](const std::vector<Eigen::Matrix3d>& rotations) {
    std::vector<Eigen::Isometry3d> poses;
    for (const auto& R : rotations) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = R;
      poses.push_back(X);
    }
    return pose_diversity(poses, 2.0 * kDeg).axis_spread_rad / kDeg;
  };
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  EXPECT_NEAR(spread_deg({I, rpy_deg(20, 0, 0), rpy_deg(40, 0, 0)}), 0.0, 1e-6);
  // Two orthogonal rotations from identity, plus their relative one (about an oblique axis).
  EXPECT_GT(spread_deg({I, rpy_deg(30, 0, 0), rpy_deg(0, 30, 0)}), 60.0);
  const PoseDiversity d = [&] {
    std::vector<Eigen::Isometry3d> poses(3, Eigen::Isometry3d::Identity());
    poses[1].linear() = rpy_deg(30, 0, 0);
    poses[2].linear() = rpy_deg(60, 0, 0);
    return pose_diversity(poses, 2.0 * kDeg);
  }();
  EXPECT_NEAR(d.max_relative_rotation_rad / kDeg, 60.0, 1e-9);
  // All rotation about x: the axis to add is orthogonal to x.
  EXPECT_NEAR(d.least_rotated_axis_Flange.x(), 0.0, 1e-9);
}

// Way (a): a board at a measured pose in the base, three images from the fixed camera.
TEST(KnownTarget, RenderedImagesGiveThePoseWithin2mmAnd0p2deg) {
  const CameraIntrinsics camera = testing::hd_camera();
  const TagBoard board = TagBoard::grid("tag36h11", 3, 2, 0.08, 0.02, 10);
  Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
  X_CameraBoard.linear() = rpy_deg(25.0, -15.0, 5.0);
  X_CameraBoard.translation() = Eigen::Vector3d(0.05, -0.03, 0.95);
  KnownTargetParams params;
  params.X_BaseBoard = true_X_BaseCamera() * X_CameraBoard;
  TagDetectorParams detector_params;
  detector_params.decimate = 1.0;
  const TagDetector detector(detector_params);
  std::vector<ExtrinsicsView> views;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const GrayImage image = testing::render_board_view(board, camera, X_CameraBoard, {}, seed);
    views.push_back({"target" + std::to_string(seed), observe_tag_board(board, detector.detect(image)), {}});
    EXPECT_EQ(views.back().observation.tags_found, 6);
  }
  const ExtrinsicsResult result = calibrate_from_known_target(views, camera, params);
  const auto e = pose_error(result.X_BaseCamera, true_X_BaseCamera());
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
  // The declared target uncertainty dominates the bound: at least 3 * 2 mm.
  EXPECT_GT(result.uncertainty.position_error_bound_m(1.0), 0.006);
  EXPECT_EQ(result.views.size(), 3u);
}

TEST(KnownTarget, NoViewWithTheBoardIsAnError) {
  ExtrinsicsView blank;
  blank.name = "wall.png";
  const std::string message = error_of([&] { calibrate_from_known_target({blank}, testing::hd_camera(), KnownTargetParams{}); });
  EXPECT_NE(message.find("'wall.png'"), std::string::npos) << message;
  KnownTargetParams bad;
  bad.target_sigma_translation_m = -1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(HandEyeMethodNames, RoundTrip) {
  for (const HandEyeMethod m : kHandEyeMethods) EXPECT_EQ(parse_hand_eye_method(to_string(m)), m);
  EXPECT_THROW(parse_hand_eye_method("shah"), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::calibration
