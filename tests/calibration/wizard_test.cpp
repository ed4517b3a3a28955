// The wizard driven through its streams: an interactive hand-eye session typed line by line, a
// non-interactive known-target run from configuration, and the errors of both modes.
#include "tests/support/error_of.hpp"
#include "calibration/wizard.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>

#include "calibration/camera_info_file.hpp"
#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::calibration {
namespace {

namespace fs = std::filesystem;
using testing::pose_error;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(DYNZONE_BINARY_DIR) / "calibration_test_tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_png(const fs::path& path, const GrayImage& image) {
  cv::Mat mat(image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  ASSERT_TRUE(cv::imwrite(path.string(), mat)) << path;
}

fs::path write_camera_info(const fs::path& dir, const CameraIntrinsics& camera) {
  IntrinsicsResult r;
  r.intrinsics = camera;
  r.board = "synthetic";
  write_camera_info_file(dir / "camera.yaml", r);
  return dir / "camera.yaml";
}

std::string pose_line(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  std::ostringstream out;
  out.precision(12);
  out << X.translation().x() << " " << X.translation().y() << " " << X.translation().z() << " " << q.w() << " " << q.x() << " " << q.y()
      << " " << q.z();
  return out.str();
}

// The scene's images and poses on disk: view00.png … and poses.csv naming them.
struct HandEyeFiles {
  testing::HandEyeScene scene;
  fs::path dir, images, camera_info, poses;
};

HandEyeFiles write_hand_eye_files(const std::string& name, int views) {
  HandEyeFiles f{testing::make_hand_eye_scene(views, 99, true), fresh_dir(name), {}, {}, {}};
  f.images = f.dir / "images";
  fs::create_directories(f.images);
  std::ofstream poses(f.dir / "poses.csv");
  poses << "# image, x y z [m], qw qx qy qz: X_BaseFlange\n";
  for (int i = 0; i < views; ++i) {
    const std::string file = "view" + std::string(i < 10 ? "0" : "") + std::to_string(i) + ".png";
    write_png(f.images / file, f.scene.images[static_cast<std::size_t>(i)]);
    poses << file << ", " << pose_line(f.scene.X_BaseFlange_measured[static_cast<std::size_t>(i)]) << "\n";
  }
  f.poses = f.dir / "poses.csv";
  f.camera_info = write_camera_info(f.dir, f.scene.camera);
  return f;
}

using test::error_of;

// A person at the terminal: a wrong method, the board, 15 views typed with their poses, a typo'd
// image, then done and the output path.
TEST(Wizard, InteractiveHandEyeSession) {
  const HandEyeFiles f = write_hand_eye_files("wizard_interactive", 15);
  std::ostringstream script;
  script << f.camera_info.string() << "\n"
         << "3\n"
         << "handeye\n"
         << "taggrid:2x2:0.07:0.014\n"
         << (f.images / "nope.png").string() << " 0 0 0 1 0 0 0\n";
  for (std::size_t i = 0; i < 15; ++i) {
    const std::string file = "view" + std::string(i < 10 ? "0" : "") + std::to_string(i) + ".png";
    script << (f.images / file).string() << " " << pose_line(f.scene.X_BaseFlange_measured[i]) << "\n";
  }
  script << "done\n" << (f.dir / "calibration.yaml").string() << "\n";
  std::istringstream in(script.str());
  std::ostringstream out;
  const CameraCalibration cal = run_wizard(WizardConfig{}, in, out);
  const std::string log = out.str();
  for (const char* expected :
       {"Step 1/4", "error: method '3' is unknown", "error: image '", "nope.png' does not exist", "4 of 4 board tags", "diversity: 2 views",
        "rotate about the flange axis", "enough views for a good solution; add more or type 'done'", "daniilidis",
        "spread of the five methods", "expected position error", "adds the", "larger zones"}) {
    EXPECT_NE(log.find(expected), std::string::npos) << "missing '" << expected << "' in:\n" << log;
  }
  const auto e = pose_error(cal.X_BaseCamera, f.scene.X_BaseCamera);
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
  EXPECT_EQ(cal.provenance.method, "handeye");
  EXPECT_EQ(cal.provenance.views, 15);
  // The default workspace distance: camera to base plus r_ws.
  EXPECT_NEAR(cal.workspace_distance_m, cal.X_BaseCamera.translation().norm() + kWorkspaceRadius_m, 1e-12);
  EXPECT_DOUBLE_EQ(cal.expected_position_error_m, cal.uncertainty.position_error_bound_m(cal.workspace_distance_m));
  if (::testing::Test::HasFailure()) std::cout << log;
  const CameraCalibration file = read_calibration_file(f.dir / "calibration.yaml");
  EXPECT_TRUE(file.X_BaseCamera.isApprox(cal.X_BaseCamera, 1e-15));
}

// The same session from flags and files only: images folder + named poses file.
TEST(Wizard, NonInteractiveHandEyeFromFiles) {
  const HandEyeFiles f = write_hand_eye_files("wizard_batch_handeye", 15);
  WizardConfig config;
  config.interactive = false;
  config.intrinsics_file = f.camera_info;
  config.method = "handeye";
  config.board = "taggrid:2x2:0.07:0.014";
  config.images = f.images;
  config.poses = f.poses;
  config.workspace_distance_m = 1.5;
  config.output = f.dir / "calibration.yaml";
  std::istringstream no_input;
  std::ostringstream out;
  const CameraCalibration cal = run_wizard(config, no_input, out);
  EXPECT_LT(pose_error(cal.X_BaseCamera, f.scene.X_BaseCamera).translation_m, 0.002);
  EXPECT_DOUBLE_EQ(cal.workspace_distance_m, 1.5);
  EXPECT_TRUE(fs::exists(f.dir / "calibration.yaml"));

  // One pose too few.
  std::ofstream(f.dir / "short.csv") << "0 0 0 1 0 0 0\n0.1 0 0 1 0 0 0\n";
  config.poses = f.dir / "short.csv";
  const std::string message = error_of([&] { run_wizard(config, no_input, out); });
  EXPECT_NE(message.find("short.csv has 2 robot poses but there are 15 images"), std::string::npos) << message;
}

// Way (a) from configuration: a 3x2 grid at a measured pose, two images.
TEST(Wizard, NonInteractiveKnownTarget) {
  const fs::path dir = fresh_dir("wizard_target");
  const CameraIntrinsics camera = testing::hd_camera();
  const TagBoard board = TagBoard::grid("tag36h11", 3, 2, 0.08, 0.02, 10);
  const testing::HandEyeScene scene = testing::make_hand_eye_scene(0, 0, false);
  Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
  X_CameraBoard.linear() = testing::rpy_deg(25.0, -15.0, 5.0);
  X_CameraBoard.translation() = Eigen::Vector3d(0.05, -0.03, 0.95);
  fs::create_directories(dir / "images");
  for (std::uint32_t seed = 1; seed <= 2; ++seed) {
    write_png(dir / "images" / ("t" + std::to_string(seed) + ".png"), testing::render_board_view(board, camera, X_CameraBoard, {}, seed));
  }
  WizardConfig config;
  config.interactive = false;
  config.intrinsics_file = write_camera_info(dir, camera);
  config.method = "target";
  config.board = "taggrid:3x2:0.08:0.02:10";
  config.target_pose = pose_line(scene.X_BaseCamera * X_CameraBoard);
  config.images = dir / "images";
  config.output = dir / "calibration.yaml";
  std::istringstream no_input;
  std::ostringstream out;
  const CameraCalibration cal = run_wizard(config, no_input, out);
  const auto e = pose_error(cal.X_BaseCamera, scene.X_BaseCamera);
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
  EXPECT_EQ(cal.provenance.method, "target");
  EXPECT_NE(out.str().find("warning: fewer or less varied views than recommended"), std::string::npos) << out.str();
  // The declared target uncertainty (2 mm, 0.5 deg) dominates the stated error.
  EXPECT_GT(cal.expected_position_error_m, 0.02);
}

TEST(Wizard, NonInteractiveMissingFlagsAreNamed) {
  const fs::path dir = fresh_dir("wizard_missing");
  WizardConfig config;
  config.interactive = false;
  std::istringstream no_input;
  std::ostringstream out;
  EXPECT_NE(error_of([&] { run_wizard(config, no_input, out); }).find("missing --intrinsics"), std::string::npos);
  config.intrinsics_file = write_camera_info(dir, testing::hd_camera());
  EXPECT_NE(error_of([&] { run_wizard(config, no_input, out); }).find("missing --method"), std::string::npos);
  config.method = "handeye";
  EXPECT_NE(error_of([&] { run_wizard(config, no_input, out); }).find("missing --board"), std::string::npos);
  config.board = "chessboard:9x6:0.025";
  EXPECT_NE(error_of([&] { run_wizard(config, no_input, out); }).find("extrinsics need a tag board"), std::string::npos);
  config.board = "tag:0:0.1";
  config.images = dir;  // Holds no image.
  EXPECT_NE(error_of([&] { run_wizard(config, no_input, out); }).find("holds no image file"), std::string::npos);
  config.method = "sideways";
  EXPECT_NE(error_of([&] { run_wizard(config, no_input, out); }).find("method 'sideways' is unknown"), std::string::npos);
  config.method = "handeye";
  config.workspace_distance_m = -2.0;
  EXPECT_NE(error_of([&] { run_wizard(config, no_input, out); }).find("--workspace-distance-m"), std::string::npos);
}

// Intrinsics calibrated in the wizard from the 640x480 chessboard set, then 1280x720 views.
TEST(Wizard, ViewsOfAnotherImageSizeAreAnError) {
  const HandEyeFiles f = write_hand_eye_files("wizard_size", 3);
  WizardConfig config;
  config.interactive = false;
  config.intrinsics_images = fs::path(DYNZONE_THIRD_PARTY_DIR) / "calibration/opencv-chessboard";
  config.intrinsics_board = "chessboard:9x6:0.025";
  config.intrinsics_out = f.dir / "camera.yaml";
  config.method = "handeye";
  config.board = "taggrid:2x2:0.07:0.014";
  config.images = f.images;
  config.poses = f.poses;
  config.output = f.dir / "calibration.yaml";
  std::istringstream no_input;
  std::ostringstream out;
  const std::string message = error_of([&] { run_wizard(config, no_input, out); });
  EXPECT_NE(message.find("view00.png' is 1280x720 but the intrinsics are for 640x480"), std::string::npos) << message;
  EXPECT_NE(out.str().find("calibrated from 13 of 13 views"), std::string::npos) << out.str();
  EXPECT_TRUE(fs::exists(f.dir / "camera.yaml"));
}

TEST(Wizard, InteractiveInputEndingEarlyIsAnError) {
  std::istringstream in("");
  std::ostringstream out;
  const std::string message = error_of([&] { run_wizard(WizardConfig{}, in, out); });
  EXPECT_NE(message.find("input ended"), std::string::npos) << message;
}

// Degenerate views typed interactively: the wizard reports it and asks for more views.
TEST(Wizard, InteractiveDegenerateViewsAskForMore) {
  const HandEyeFiles f = write_hand_eye_files("wizard_degenerate", 4);
  std::ostringstream script;
  script << f.camera_info.string() << "\nhandeye\ntaggrid:2x2:0.07:0.014\n";
  // Four images but every pose claims the same orientation: no rotation between views.
  for (int i = 0; i < 4; ++i) {
    Eigen::Isometry3d X = f.scene.X_BaseFlange_measured[0];
    X.translation().x() += 0.01 * i;
    script << (f.images / ("view0" + std::to_string(i) + ".png")).string() << " " << pose_line(X) << "\n";
  }
  script << "done\n";
  std::istringstream in(script.str());
  std::ostringstream out;
  const std::string message = error_of([&] { run_wizard(WizardConfig{}, in, out); });
  EXPECT_NE(out.str().find("error: hand-eye: degenerate robot poses: the flange barely rotates"), std::string::npos) << out.str();
  EXPECT_NE(message.find("input ended"), std::string::npos) << message;
}

}  // namespace
}  // namespace dynzone::calibration
