// The calibration file: round trip, the error bound that enters ξ, and strict rejection of bad files.
#include "tests/support/error_of.hpp"
#include "calibration/calibration_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>

namespace dynzone::calibration {
namespace {

using test::error_of;

CameraCalibration example() {
  CameraCalibration cal;
  cal.X_BaseCamera.linear() = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  cal.X_BaseCamera.translation() = Eigen::Vector3d(1.35, 0.55, 0.85);
  cal.intrinsics.width_px = 1280;
  cal.intrinsics.height_px = 720;
  cal.intrinsics.fx_px = 920.5;
  cal.intrinsics.fy_px = 921.25;
  cal.intrinsics.cx_px = 641.3;
  cal.intrinsics.cy_px = 362.7;
  cal.intrinsics.distortion << -0.1, 0.05, 0.001, -0.002, 0.0;
  cal.uncertainty = {0.0004, 0.0003};
  cal.workspace_distance_m = 2.5;
  cal.expected_position_error_m = cal.uncertainty.position_error_bound_m(cal.workspace_distance_m);
  cal.provenance = {"handeye", 15, "2024-05-01T12:00:00Z", "taggrid 2x2; refined from park"};
  return cal;
}

TEST(CalibrationFile, RoundTripIsExact) {
  const auto dir = std::filesystem::path(DYNZONE_BINARY_DIR) / "calibration_test_tmp" / "calibration_file";
  std::filesystem::create_directories(dir);
  const CameraCalibration cal = example();
  write_calibration_file(dir / "calibration.yaml", cal);
  const CameraCalibration back = read_calibration_file(dir / "calibration.yaml");
  EXPECT_TRUE(back.X_BaseCamera.isApprox(cal.X_BaseCamera, 1e-15));
  EXPECT_EQ(back.intrinsics.width_px, 1280);
  EXPECT_DOUBLE_EQ(back.intrinsics.fy_px, 921.25);
  EXPECT_TRUE(back.intrinsics.distortion.isApprox(cal.intrinsics.distortion));
  EXPECT_DOUBLE_EQ(back.expected_position_error_m, cal.expected_position_error_m);
  EXPECT_DOUBLE_EQ(back.workspace_distance_m, 2.5);
  EXPECT_NEAR(back.uncertainty.sigma_rotation_rad, 0.0003, 1e-15);
  EXPECT_EQ(back.provenance.method, "handeye");
  EXPECT_EQ(back.provenance.views, 15);
  EXPECT_EQ(back.provenance.details, cal.provenance.details);
}

// e = 3 (σ_t + d σ_θ): the bound grows with both sigmas and with the distance.
TEST(CalibrationFile, ErrorBoundFormula) {
  const PoseUncertainty u{0.001, 0.002};
  EXPECT_DOUBLE_EQ(u.position_error_bound_m(0.0), 0.003);
  EXPECT_DOUBLE_EQ(u.position_error_bound_m(2.0), 3.0 * (0.001 + 0.004));
  EXPECT_GT(PoseUncertainty({0.002, 0.002}).position_error_bound_m(2.0), u.position_error_bound_m(2.0));
  EXPECT_NEAR(example().expected_position_error_m, 3.0 * (0.0004 + 2.5 * 0.0003), 1e-15);
}

class BadCalibrationFile : public ::testing::Test {
 protected:
  std::string text_ = calibration_yaml(example());
  void expect_error(const std::string& from, const std::string& to, const std::string& fragment) {
    std::string bad = text_;
    const auto at = bad.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    bad.replace(at, from.size(), to);
    const std::string message = error_of([&] { parse_calibration(bad, "cal.yaml"); });
    EXPECT_NE(message.find(fragment), std::string::npos) << "got: " << message;
  }
};

TEST_F(BadCalibrationFile, RotationNotOrthonormal) {
  const std::size_t row = text_.find("rotation:");
  const std::size_t open = text_.find('[', row);
  const std::size_t comma = text_.find(',', open);
  expect_error(text_.substr(open, comma - open), "[0.5", "cal.yaml: X_BaseCamera.rotation is not orthonormal: max |R^T R - I| =");
}

TEST_F(BadCalibrationFile, Reflection) {
  const Eigen::Matrix3d R = example().X_BaseCamera.linear();
  CameraCalibration flipped = example();
  flipped.X_BaseCamera.linear() = -R;  // Orthonormal, determinant -1.
  std::string text = text_;
  const std::string message = error_of([&] { calibration_yaml(flipped); });
  EXPECT_NE(message.find("determinant"), std::string::npos) << message;
}

TEST_F(BadCalibrationFile, KeysAndValues) {
  expect_error("format: dynzone-camera-calibration", "format: something-else", "cal.yaml: format = 'something-else'");
  expect_error("version: 1", "version: 2", "cal.yaml: version = 2 is not supported");
  expect_error("  fx_px:", "  focal_px: 1\n  fx_px:", "cal.yaml: intrinsics.focal_px: unknown key");
  expect_error("  views: 15\n", "", "cal.yaml: provenance.views: missing key");
  expect_error("translation_m: [", "translation_m: [9, ", "cal.yaml: X_BaseCamera.translation_m has 4 values, expected 3");
  expect_error("workspace_distance_m: 2.5", "workspace_distance_m: -1",
               "expected_error.workspace_distance_m = -1 must lie in (0, 10.855] m");
  expect_error("position_error_m: ", "position_error_m: 0.0001 #",
               "must be >= 3 (sigma_translation_m + workspace_distance_m * sigma_rotation)");
  expect_error("sigma_translation_m: ", "sigma_translation_m: -0.1 #", "sigma_translation_m = -0.1 must lie in [0, 1] m");
  expect_error("fx_px: ", "fx_px: nope #", "cal.yaml: intrinsics.fx_px = 'nope' is not a finite number");
  expect_error("distortion_model: plumb_bob", "distortion_model: fisheye", "intrinsics.distortion_model = 'fisheye' is not supported");
  expect_error("X_BaseCamera:", "X_BaseCamera: 3\nunused:", "cal.yaml: X_BaseCamera must be a map of keys");
  const std::string message = error_of([] { parse_calibration("format: [", "cal.yaml"); });
  EXPECT_NE(message.find("cal.yaml:1:"), std::string::npos) << message;
  EXPECT_NE(error_of([] { read_calibration_file("/nonexistent/cal.yaml"); }).find("'/nonexistent/cal.yaml'"), std::string::npos);
}

// Issue #15: a translation of 1e300 or 1000 m passed `calibrate show` and gave a replay with NaN distances.
TEST_F(BadCalibrationFile, ImplausibleValues) {
  const std::size_t at = text_.find("translation_m: [");
  const std::string translation = text_.substr(at, text_.find(']', at) + 1 - at);
  expect_error(translation, "translation_m: [1e300, 0, 1]",
               "cal.yaml: X_BaseCamera.translation_m = [1e+300, 0, 1] puts the camera 1e+300 m");
  expect_error(translation, "translation_m: [1000, 0, 1]", "puts the camera 1000.0005 m from the robot base, more than the plausible 10 m");
  expect_error("fx_px: ", "fx_px: 1e300 #", "cal.yaml: intrinsics: fx = 1e+300 must lie in (0, ");
  expect_error("image_width_px: 1280", "image_width_px: 1000000", "image_width = 1000000 must lie in [1, 16384]");
  expect_error("sigma_rotation_deg: ", "sigma_rotation_deg: 45 #", "sigma_rotation_deg = 45 must lie in [0, 10] deg");
  expect_error("position_error_m: ", "position_error_m: 5 #", "expected_error.position_error_m = 5 m exceeds the plausible 1 m");
}

TEST_F(BadCalibrationFile, DuplicateKeys) {
  expect_error(
      "  translation_m:", "  translation_m: [1000, 0, 0]\n  translation_m:", "cal.yaml: duplicate key 'X_BaseCamera.translation_m' (line");
  expect_error("version: 1", "version: 1\nversion: 1", "cal.yaml: duplicate key 'version'");
}

TEST(CalibrationFile, ADirectoryOrDeviceIsNamed) {
  const auto dir = std::filesystem::path(DYNZONE_BINARY_DIR) / "calibration_test_tmp";
  std::filesystem::create_directories(dir);
  EXPECT_NE(error_of([&] { read_calibration_file(dir); }).find("'" + dir.string() + "': not a regular file"), std::string::npos);
  EXPECT_NE(error_of([] { read_calibration_file("/dev/zero"); }).find("'/dev/zero': not a regular file"), std::string::npos);
}

TEST(CalibrationFile, ARaisedErrorIsAccepted) {
  CameraCalibration cal = example();
  cal.expected_position_error_m *= 2.0;  // More conservative by hand: allowed.
  EXPECT_NO_THROW(parse_calibration(calibration_yaml(cal), "cal.yaml"));
}

}  // namespace
}  // namespace dynzone::calibration

namespace dynzone::calibration {
namespace {

// What `dynzone live --calibration FILE` adds to ξ: the file's expected_position_error_m, so a
// worse calibration (larger sigmas) gives a larger ξ. Oracle: 3 · (σ_t + d · σ_θ) by hand.
TEST(CalibrationFile, WorseCalibrationGivesALargerXi) {
  const std::filesystem::path dir = std::filesystem::path(DYNZONE_BINARY_DIR) / "calibration_test_tmp" / "xi";
  std::filesystem::create_directories(dir);
  CameraCalibration good = example();
  good.uncertainty = {0.0004, 0.0002};
  good.expected_position_error_m = good.uncertainty.position_error_bound_m(good.workspace_distance_m);
  CameraCalibration worse = good;
  worse.uncertainty = {0.0015, 0.0010};
  worse.expected_position_error_m = worse.uncertainty.position_error_bound_m(worse.workspace_distance_m);
  write_calibration_file(dir / "good.yaml", good);
  write_calibration_file(dir / "worse.yaml", worse);

  const double tracker_xi_m = 0.05;
  const double xi_good_m = xi_with_calibration_file_m(tracker_xi_m, dir / "good.yaml");
  const double xi_worse_m = xi_with_calibration_file_m(tracker_xi_m, dir / "worse.yaml");
  EXPECT_NEAR(xi_good_m, 0.05 + 3.0 * (0.0004 + 2.5 * 0.0002), 1e-12);
  EXPECT_NEAR(xi_worse_m, 0.05 + 3.0 * (0.0015 + 2.5 * 0.0010), 1e-12);
  EXPECT_GT(xi_worse_m, xi_good_m);
  // A file whose error was raised by hand (allowed: more conservative) raises ξ by the same amount.
  CameraCalibration raised = good;
  raised.expected_position_error_m += 0.01;
  EXPECT_NEAR(xi_with_calibration_m(0.0, raised) - xi_with_calibration_m(0.0, good), 0.01, 1e-12);

  EXPECT_NE(error_of([&] { xi_with_calibration_m(-0.001, good); }).find("xi_m = -0.001"), std::string::npos);
  EXPECT_NE(error_of([&] { xi_with_calibration_m(std::nan(""), good); }).find("xi_m"), std::string::npos);
  EXPECT_NE(error_of([&] { xi_with_calibration_file_m(0.0, dir / "missing.yaml"); }).find("missing.yaml"), std::string::npos);
  CameraCalibration bad = good;
  bad.expected_position_error_m = -1.0;
  EXPECT_FALSE(error_of([&] { xi_with_calibration_m(0.0, bad); }).empty());
}

}  // namespace
}  // namespace dynzone::calibration
