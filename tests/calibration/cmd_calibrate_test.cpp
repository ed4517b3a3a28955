// `dynzone calibrate …` end to end through dynzone::app::run: output, files written, exit codes
// and the "dynzone: error: …" messages for bad input.
#include "app/cli.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "calibration/camera_info_file.hpp"
#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::app {
namespace {

namespace fs = std::filesystem;
namespace cal = dynzone::calibration;

const std::string kData = DYNZONE_THIRD_PARTY_DIR;
const std::string kPhoto = kData + "/apriltag/nasa-swarmathon/34139872896_defdb2f8d9_c.jpg";
const std::string kChess = kData + "/calibration/opencv-chessboard";

struct CommandResult {
  int code;
  std::string out, err;
};

CommandResult dynzone(std::initializer_list<std::string> args) {
  std::vector<std::string> storage = {"dynzone"};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const int code = run(static_cast<int>(argv.size()), argv.data());
  std::fflush(stdout);
  CommandResult r{code, ::testing::internal::GetCapturedStdout(), ::testing::internal::GetCapturedStderr()};
  return r;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(DYNZONE_BINARY_DIR) / "calibration_test_tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(CalibrateDetect, JsonHasEveryDetection) {
  const CommandResult r = dynzone({"calibrate", "detect", kPhoto, "--decimate", "1", "--refine-edges", "0", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["images"].size(), 1u);
  const auto& dets = j["images"][0]["detections"];
  EXPECT_EQ(dets.size(), 10u);
  EXPECT_EQ(dets[0]["family"], "tag36h11");
  EXPECT_EQ(dets[0]["corners_px"].size(), 4u);
  EXPECT_TRUE(dets[0].contains("decision_margin"));
  EXPECT_TRUE(dets[0].contains("hamming"));
  EXPECT_TRUE(dets[0].contains("center_px"));
}

TEST(CalibrateDetect, BadInputExitsWithANamedError) {
  CommandResult r = dynzone({"calibrate", "detect", "/nonexistent/x.png"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dynzone: error: image '/nonexistent/x.png' does not exist"), std::string::npos) << r.err;

  r = dynzone({"calibrate", "detect", kChess + "/left01.jpg"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no tag36h11 tag found in '" + kChess + "/left01.jpg'"), std::string::npos) << r.err;

  r = dynzone({"calibrate", "detect", kPhoto, "--family", "tag12h1"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("tag family 'tag12h1' is unknown"), std::string::npos) << r.err;

  r = dynzone({"calibrate", "detect", kPhoto, "--tag-size-m", "0.1"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("need both --intrinsics and --tag-size-m"), std::string::npos) << r.err;

  r = dynzone({"calibrate", "detect", kPhoto, "--refine-edges", "2"});
  EXPECT_GT(r.code, 1);  // A usage error, reported by CLI11 with its own exit code.
}

TEST(CalibrateIntrinsics, WritesCameraInfo) {
  const fs::path dir = fresh_dir("cmd_intrinsics");
  const CommandResult r =
      dynzone({"calibrate", "intrinsics", "--images", kChess, "--board", "chessboard:9x6:0.025", "--out", (dir / "camera.yaml").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("views        13 used of 13"), std::string::npos) << r.out;
  const cal::CameraIntrinsics k = cal::read_camera_info_file(dir / "camera.yaml");
  EXPECT_NEAR(k.fx_px, 535.92, 0.005 * 535.92);

  const CommandResult bad = dynzone({"calibrate", "intrinsics", "--images", kChess, "--board", "chessboard:9x6"});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("board 'chessboard:9x6'"), std::string::npos) << bad.err;
  EXPECT_GT(dynzone({"calibrate", "intrinsics", "--images", kChess}).code, 1);  // --board is required (usage error).
}

TEST(CalibrateExtrinsics, HandEyeFromFilesThenShow) {
  const fs::path dir = fresh_dir("cmd_extrinsics");
  const cal::testing::HandEyeScene scene = cal::testing::make_hand_eye_scene(12, 5, true);
  fs::create_directories(dir / "images");
  std::ofstream poses(dir / "poses.csv");
  for (std::size_t i = 0; i < scene.images.size(); ++i) {
    const std::string name = "v" + std::to_string(10 + i) + ".png";
    const cal::GrayImage& image = scene.images[i];
    cv::imwrite((dir / "images" / name).string(),
                cv::Mat(image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data())));
    const Eigen::Quaterniond q(scene.X_BaseFlange_measured[i].linear());
    const Eigen::Vector3d t = scene.X_BaseFlange_measured[i].translation();
    poses.precision(12);
    poses << name << " " << t.x() << " " << t.y() << " " << t.z() << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << "\n";
  }
  poses.close();
  cal::IntrinsicsResult intrinsics;
  intrinsics.intrinsics = scene.camera;
  cal::write_camera_info_file(dir / "camera.yaml", intrinsics);

  const CommandResult r = dynzone({"calibrate", "extrinsics", "--intrinsics", (dir / "camera.yaml").string(), "--method", "handeye",
                                   "--board", "taggrid:2x2:0.07:0.014", "--images", (dir / "images").string(), "--poses",
                                   (dir / "poses.csv").string(), "--out", (dir / "calibration.yaml").string()});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const cal::CameraCalibration c = cal::read_calibration_file(dir / "calibration.yaml");
  EXPECT_LT((c.X_BaseCamera.translation() - scene.X_BaseCamera.translation()).norm(), 0.002);

  const CommandResult shown = dynzone({"calibrate", "show", (dir / "calibration.yaml").string()});
  EXPECT_EQ(shown.code, 0) << shown.err;
  EXPECT_NE(shown.out.find("added to xi by the supervisor"), std::string::npos) << shown.out;

  // The same with one pose missing, and with the method missing.
  std::ofstream(dir / "short.csv") << "v10.png 0 0 0 1 0 0 0\n";
  CommandResult bad = dynzone({"calibrate", "extrinsics", "--intrinsics", (dir / "camera.yaml").string(), "--method", "handeye", "--board",
                               "taggrid:2x2:0.07:0.014", "--images", (dir / "images").string(), "--poses", (dir / "short.csv").string(),
                               "--out", (dir / "c2.yaml").string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("short.csv has 1 robot poses but there are 12 images"), std::string::npos) << bad.err;
  bad = dynzone({"calibrate", "extrinsics", "--intrinsics", (dir / "camera.yaml").string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("dynzone: error: calibrate: missing --method"), std::string::npos) << bad.err;
}

/// A calibration file with the given X_BaseCamera rows (YAML flow sequences) and valid rest.
std::string calibration_yaml(const std::string& rotation, const std::string& translation_m) {
  return "format: dynzone-camera-calibration\n"
         "version: 1\n"
         "X_BaseCamera:\n"
         "  rotation: " +
         rotation +
         "\n"
         "  translation_m: " +
         translation_m + "\n" +
         R"(intrinsics: {image_width_px: 640, image_height_px: 480, fx_px: 600, fy_px: 600, cx_px: 320, cy_px: 240,
             distortion_model: plumb_bob, distortion_coefficients: [0, 0, 0, 0, 0]}
expected_error: {position_error_m: 0.01, workspace_distance_m: 2, sigma_translation_m: 0.001, sigma_rotation_deg: 0.01}
provenance: {method: target, views: 1, date_utc: "2024-01-01T00:00:00Z", details: ""}
)";
}

TEST(CalibrateShow, NonOrthonormalRotationIsNamed) {
  const fs::path dir = fresh_dir("cmd_show");
  std::ofstream(dir / "bad.yaml") << calibration_yaml("[[1, 0, 0], [0, 1, 0.1], [0, 0, 1]]", "[1, 0, 1]");
  const CommandResult r = dynzone({"calibrate", "show", (dir / "bad.yaml").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find((dir / "bad.yaml").string() + ": X_BaseCamera.rotation is not orthonormal"), std::string::npos) << r.err;
}

TEST(CalibrateShow, AnImplausibleTranslationIsRefused) {
  const fs::path dir = fresh_dir("cmd_show_far");
  std::ofstream(dir / "far.yaml") << calibration_yaml("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[1e300, 0, 1]");
  const CommandResult r = dynzone({"calibrate", "show", (dir / "far.yaml").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dynzone: error: " + (dir / "far.yaml").string() + ": X_BaseCamera.translation_m = [1e+300, 0, 1]"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace dynzone::app

#include "tests/calibration/synthetic_session.hpp"

namespace dynzone::app {
namespace {

// --robot-log end to end: the session log of a small synthetic session gives a calibration file;
// a corrupt log and an empty image channel exit 1 naming the log.
TEST(CalibrateCommand, ExtrinsicsFromARobotLog) {
  cal::testing::SessionSpec spec;
  spec.poses = 6;
  spec.seed = 12;
  spec.camera = cal::testing::vga_camera();
  spec.camera_distance_m = 0.7;
  spec.status_rate_hz = 500.0;
  spec.status_channel = "ARM";
  spec.image_channel = "CAM";
  const cal::testing::SyntheticSession session = cal::testing::make_synthetic_session(spec);
  const fs::path dir = cal::testing::fresh_test_dir("cmd_robot_log");
  const fs::path camera = cal::testing::write_camera_yaml(dir, session.camera);
  const std::vector<std::uint8_t> bytes = session.log_bytes();
  const auto write = [&](const fs::path& path, const std::vector<std::uint8_t>& data) {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  };
  write(dir / "session.lcmlog", bytes);
  const CommandResult ok = dynzone({"calibrate", "extrinsics", "--intrinsics", camera.string(), "--method", "handeye", "--board",
                                    "taggrid:2x2:0.07:0.014", "--robot-log", (dir / "session.lcmlog").string(), "--status-channel", "ARM",
                                    "--image-channel", "CAM", "--out", (dir / "calibration.yaml").string()});
  ASSERT_EQ(ok.code, 0) << ok.out << ok.err;
  EXPECT_NE(ok.out.find("6 robot poses at rest with an image"), std::string::npos) << ok.out;
  const cal::CameraCalibration c = cal::read_calibration_file(dir / "calibration.yaml");
  EXPECT_EQ(c.provenance.views, 6);
  EXPECT_LT(cal::testing::pose_error(c.X_BaseCamera, session.X_BaseCamera).translation_m, 0.005);

  std::vector<std::uint8_t> corrupt = bytes;
  // The log opens with states of 28 + 3 + 486 bytes: break the sync word of the fourth event's header.
  const std::size_t event3 = 3 * (28 + 3 + session.events[0].data.size());
  for (std::size_t i = event3; i < event3 + 4; ++i) corrupt[i] = 0;
  write(dir / "corrupt.lcmlog", corrupt);
  const CommandResult bad = dynzone({"calibrate", "extrinsics", "--intrinsics", camera.string(), "--method", "handeye", "--board",
                                     "taggrid:2x2:0.07:0.014", "--robot-log", (dir / "corrupt.lcmlog").string(), "--status-channel", "ARM",
                                     "--image-channel", "CAM", "--out", (dir / "x.yaml").string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("dynzone: error: robot log '" + (dir / "corrupt.lcmlog").string() + "' is corrupt"), std::string::npos) << bad.err;
  const CommandResult channel =
      dynzone({"calibrate", "extrinsics", "--intrinsics", camera.string(), "--method", "handeye", "--board", "taggrid:2x2:0.07:0.014",
               "--robot-log", (dir / "session.lcmlog").string(), "--out", (dir / "x.yaml").string()});
  EXPECT_EQ(channel.code, 1);
  EXPECT_NE(channel.err.find("has no images on channel 'CAMERA' (channels in the log: ARM ("), std::string::npos) << channel.err;
  EXPECT_FALSE(fs::exists(dir / "x.yaml"));
}

TEST(CalibrateCommand, LiveWithoutSomeoneToPressEnterIsAnError) {
  const fs::path dir = cal::testing::fresh_test_dir("cmd_live");
  const fs::path camera = cal::testing::write_camera_yaml(dir, cal::testing::vga_camera());
  const CommandResult r = dynzone({"calibrate", "wizard", "--non-interactive", "--intrinsics", camera.string(), "--method", "handeye",
                                   "--board", "taggrid:2x2:0.07:0.014", "--live", "--out", (dir / "x.yaml").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--live without --auto-capture needs the interactive wizard"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dynzone::app
