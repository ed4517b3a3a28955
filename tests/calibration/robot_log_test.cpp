// Hand-eye views from a recorded calibration session (calibration/robot_log.hpp): the flange
// kinematics against Franka's published DH table, the pose back from a synthetic 1 kHz session
// through the log and the wizard, the pixel formats, one view per rest period, and every kind of
// bad log.
#include "calibration/robot_log.hpp"

#include <gtest/gtest.h>

#include <bot_core/image_t.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "calibration/wizard.hpp"
#include "perception/event_log.hpp"
#include "tests/calibration/synthetic_session.hpp"
#include "tests/support/panda.hpp"

namespace dynzone::calibration {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::pose_error;
using testing::SessionSpec;

const FlangeKinematics& panda_kinematics() {
  static const FlangeKinematics k =
      load_flange_kinematics(dynzone::test::data_path("robots/panda.urdf"), dynzone::test::data_path("robots/panda_params.yaml"));
  return k;
}

// Franka's documented modified (Craig) DH parameters of the Panda, flange d = 0.107 m: an oracle
// independent of the URDF and of robot::forward_kinematics.
Eigen::Isometry3d franka_dh_flange(const Eigen::VectorXd& q) {
  const double kPi = std::numbers::pi;
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const double d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double alpha[8] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2, 0};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 8; ++i) {
    X = X * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()) * Eigen::Translation3d(a[i], 0, 0) *
        Eigen::AngleAxisd(i < 7 ? q[i] : 0.0, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]);
  }
  return X;
}

TEST(RobotLog, FlangeKinematicsEqualFrankasDhTable) {
  std::mt19937_64 rng(17);
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = dynzone::test::random_q(rng);
    const Eigen::Isometry3d ours = panda_kinematics().X_BaseFlange(q);
    const Eigen::Isometry3d dh = franka_dh_flange(q);
    EXPECT_LT((ours.translation() - dh.translation()).norm(), 1e-9) << i;
    EXPECT_LT((ours.linear() - dh.linear()).norm(), 1e-9) << i;
  }
  EXPECT_THROW(panda_kinematics().X_BaseFlange(Eigen::VectorXd::Zero(6)), std::invalid_argument);
}

fs::path write_log(const fs::path& dir, const std::vector<std::uint8_t>& bytes, const std::string& name = "session.lcmlog") {
  std::FILE* f = std::fopen((dir / name).c_str(), "wb");
  EXPECT_NE(f, nullptr);
  if (!bytes.empty()) std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  return dir / name;
}

WizardConfig log_config(const fs::path& dir, const CameraIntrinsics& camera, const fs::path& log) {
  WizardConfig config;
  config.interactive = false;
  config.intrinsics_file = testing::write_camera_yaml(dir, camera);
  config.method = "handeye";
  config.board = "taggrid:2x2:0.07:0.014";
  config.robot_log = log;
  config.flange_kinematics = panda_kinematics();
  config.output = dir / "calibration.yaml";
  return config;
}

// The acceptance figure through the log path: 15 rest poses of a 1 kHz session, one
// image per rest plus one while moving, camera 1 m from the board, blur 0.8 px and noise 3 grey
// levels, joint offsets of 1e-4 rad per rest: X_BaseCamera within 2 mm and 0.2 deg.
TEST(RobotLog, SessionLogGivesThePoseWithin2mmAnd0p2deg) {
  SessionSpec spec;
  spec.seed = 2026;
  const testing::SyntheticSession session = testing::make_synthetic_session(spec);
  const fs::path dir = testing::fresh_test_dir("robot_log_accuracy");
  const fs::path log = write_log(dir, session.log_bytes());

  const RobotLogViews views = read_robot_log_file(log, RobotLogParams{}, panda_kinematics());
  EXPECT_EQ(views.image_events, 29);
  EXPECT_EQ(views.views.size(), 15u);
  ASSERT_EQ(views.skipped.size(), 14u);
  for (const auto& s : views.skipped) EXPECT_NE(s.reason.find("robot moving"), std::string::npos) << s.reason;
  for (std::size_t i = 0; i < views.views.size(); ++i) {
    // Oracle: the true flange pose the image was rendered at, within the joint noise.
    const auto e = pose_error(views.views[i].X_BaseFlange, session.X_BaseFlange_true[i]);
    EXPECT_LT(e.translation_m, 1e-3) << i;
    EXPECT_LE(views.views[i].time_offset_s, 0.0005) << i;
  }

  std::istringstream in;
  std::ostringstream out;
  const CameraCalibration cal = run_wizard(log_config(dir, session.camera, log), in, out);
  const auto e = pose_error(cal.X_BaseCamera, session.X_BaseCamera);
  std::printf("  log path: %.2f mm %.3f deg; sigma %.2f mm %.3f deg; expected error %.1f mm at %.2f m\n", 1e3 * e.translation_m,
              e.rotation_deg, 1e3 * cal.uncertainty.sigma_translation_m, cal.uncertainty.sigma_rotation_rad * 180 / std::numbers::pi,
              1e3 * cal.expected_position_error_m, cal.workspace_distance_m);
  RecordProperty("error", std::to_string(1e3 * e.translation_m) + " mm " + std::to_string(e.rotation_deg) + " deg");
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
  EXPECT_EQ(cal.provenance.views, 15);
  EXPECT_NE(cal.provenance.details.find("views from robot log " + log.string() + " (PANDA_STATUS, CAMERA)"), std::string::npos)
      << cal.provenance.details;
  const std::string text = out.str();
  for (const char* expected :
       {"29 images on 'CAMERA'", "15 robot poses at rest", "skipped 'session.lcmlog event", "robot moving", "enough views"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << expected << " in\n" << text;
  }
}

// A small session for the format and bad-input tests: 4 poses at VGA, 0.7 m.
const testing::SyntheticSession& small_session() {
  static const testing::SyntheticSession s = [] {
    SessionSpec spec;
    spec.poses = 4;
    spec.seed = 5;
    spec.camera = testing::vga_camera();
    spec.camera_distance_m = 0.7;
    spec.status_rate_hz = 500.0;
    spec.image_while_moving = false;
    return testing::make_synthetic_session(spec);
  }();
  return s;
}

std::vector<std::uint8_t> log_of(const std::vector<testing::SessionEvent>& events) {
  testing::SyntheticSession s;
  s.events = events;
  return s.log_bytes();
}

std::string read_error(const std::vector<std::uint8_t>& log, const RobotLogParams& params = {}) {
  return error_of([&] { read_robot_log(log, "bad.lcmlog", params, panda_kinematics()); });
}

TEST(RobotLog, RgbBgrAndMjpegImagesGiveTheGreyImage) {
  const testing::SyntheticSession& s = small_session();
  const RobotLogViews grey = read_robot_log(s.log_bytes(), "grey.lcmlog", {}, panda_kinematics());
  ASSERT_EQ(grey.views.size(), 4u);
  for (const auto format : {testing::PixelFormat::kRgb, testing::PixelFormat::kBgr, testing::PixelFormat::kMjpeg}) {
    std::vector<testing::SessionEvent> events = s.events;
    std::size_t k = 0;
    for (auto& e : events) {
      if (e.channel == "CAMERA") e.data = testing::encode_image(e.timestamp_us, grey.views[k++].image, format);
    }
    const RobotLogViews other = read_robot_log(log_of(events), "other.lcmlog", {}, panda_kinematics());
    ASSERT_EQ(other.views.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& a = grey.views[i].image.pixels;
      const auto& b = other.views[i].image.pixels;
      ASSERT_EQ(a.size(), b.size());
      double sum_abs = 0.0;
      int max_abs = 0;
      for (std::size_t p = 0; p < a.size(); ++p) {
        const int d = std::abs(int(a[p]) - int(b[p]));
        sum_abs += d;
        max_abs = std::max(max_abs, d);
      }
      if (format == testing::PixelFormat::kMjpeg) {
        EXPECT_LT(sum_abs / static_cast<double>(a.size()), 2.0);  // JPEG quality 95
      } else {
        EXPECT_EQ(max_abs, 0);  // R = G = B = grey converts back exactly
      }
    }
  }
  // A coloured pixel follows the ITU-R BT.601 luma weights (OpenCV's RGB2GRAY), R and B in their places.
  const std::vector<std::uint8_t> rgb = {200, 100, 50, 200, 100, 50};
  const std::vector<std::uint8_t> bgr = {50, 100, 200, 50, 100, 200};
  const double luma = 0.299 * 200 + 0.587 * 100 + 0.114 * 50;
  for (const auto& [data, format] : {std::pair<std::vector<std::uint8_t>, int>{rgb, bot_core::image_t::PIXEL_FORMAT_RGB},
                                     std::pair<std::vector<std::uint8_t>, int>{bgr, bot_core::image_t::PIXEL_FORMAT_BGR}}) {
    std::vector<testing::SessionEvent> events = s.events;
    for (auto& e : events) {
      if (e.channel == "CAMERA") e.data = testing::encode_raw_image(e.timestamp_us, 2, 1, 6, format, data);
    }
    const RobotLogViews tiny = read_robot_log(log_of(events), "tiny.lcmlog", {}, panda_kinematics());
    ASSERT_EQ(tiny.views.size(), 4u);
    EXPECT_NEAR(tiny.views[0].image.at(0, 0), luma, 0.51);
    EXPECT_NEAR(tiny.views[0].image.at(1, 0), luma, 0.51);
  }
}

TEST(RobotLog, OneViewPerRestPeriodTheLastImage) {
  SessionSpec spec;
  spec.poses = 3;
  spec.seed = 9;
  spec.camera = testing::vga_camera();
  spec.camera_distance_m = 0.7;
  spec.status_rate_hz = 200.0;
  spec.rest_s = 1.0;
  spec.image_period_s = 0.1;  // 9 images per rest
  const testing::SyntheticSession s = testing::make_synthetic_session(spec);
  const RobotLogViews v = read_robot_log(s.log_bytes(), "many.lcmlog", {}, panda_kinematics());
  EXPECT_EQ(v.image_events, 3 * 9 + 2);
  EXPECT_EQ(v.views.size(), 3u);
  EXPECT_EQ(v.same_pose_images, 3 * 8);
  EXPECT_EQ(v.skipped.size(), 2u);  // the two images while moving
  // The last image of each rest: 0.9 s into it.
  for (std::size_t k = 0; k < v.views.size(); ++k) {
    const std::int64_t rest_start_us = spec.start_utime_us + static_cast<std::int64_t>(k) * 1'400'000;
    EXPECT_EQ(v.views[k].utime_us, rest_start_us + 900'000) << k;
  }
}

TEST(RobotLog, TruncatedTailIsNotedAndIgnored) {
  std::vector<std::uint8_t> log = small_session().log_bytes();
  log.resize(log.size() - 100);
  const RobotLogViews v = read_robot_log(log, "cut.lcmlog", {}, panda_kinematics());
  EXPECT_EQ(v.views.size(), 4u);
  EXPECT_NE(v.note.find("ends inside an event"), std::string::npos);
}

TEST(RobotLog, NoImagesOnTheChannelNamesTheLogAndTheChannelsPresent) {
  std::vector<testing::SessionEvent> events = small_session().events;
  for (auto& e : events) {
    if (e.channel == "CAMERA") e.channel = "CAMERA_LEFT";
  }
  const std::string error = read_error(log_of(events));
  EXPECT_NE(error.find("robot log 'bad.lcmlog' has no images on channel 'CAMERA'"), std::string::npos) << error;
  EXPECT_NE(error.find("CAMERA_LEFT (4)"), std::string::npos) << error;
  EXPECT_NE(error.find("--image-channel"), std::string::npos) << error;
  EXPECT_NE(read_error({}).find("the log has no events"), std::string::npos);
}

TEST(RobotLog, NoStatusOnTheChannel) {
  RobotLogParams params;
  params.status_channel = "PANDA_STATE";
  const std::string error = read_error(small_session().log_bytes(), params);
  EXPECT_NE(error.find("has no robot state on channel 'PANDA_STATE'"), std::string::npos) << error;
  EXPECT_NE(error.find("PANDA_STATUS ("), std::string::npos) << error;
}

TEST(RobotLog, UnknownFingerprintOrWrongTypeOnTheStatusChannelNamesTheEvent) {
  std::vector<testing::SessionEvent> events = small_session().events;
  events[3].data = {0x12, 0x34, 0x56, 0x78, 0x9a, 0xbc, 0xde, 0xf0, 1, 2, 3};
  std::string error = read_error(log_of(events));
  EXPECT_NE(error.find("robot log 'bad.lcmlog', event 3 on 'PANDA_STATUS': fingerprint 0x123456789abcdef0 is no known type"),
            std::string::npos)
      << error;
  events = small_session().events;
  events[5].data = testing::encode_raw_image(0, 1, 1, 1, bot_core::image_t::PIXEL_FORMAT_GRAY, {7});
  error = read_error(log_of(events));
  EXPECT_NE(error.find("event 5 on 'PANDA_STATUS': message is a bot_core.image_t, not drake.lcmt_panda_status"), std::string::npos)
      << error;
  events = small_session().events;
  events[2].data = testing::encode_status(0, robot::Vector7d::Zero(), robot::Vector7d::Zero(), 6);
  error = read_error(log_of(events));
  EXPECT_NE(error.find("event 2 on 'PANDA_STATUS': num_joints = 6, the robot model has 7"), std::string::npos) << error;
  events = small_session().events;
  events[4].data.resize(events[4].data.size() - 9);  // truncated message
  error = read_error(log_of(events));
  EXPECT_NE(error.find("event 4 on 'PANDA_STATUS': "), std::string::npos) << error;
}

std::size_t first_image(const std::vector<testing::SessionEvent>& events) {
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (events[i].channel == "CAMERA") return i;
  }
  return events.size();
}

TEST(RobotLog, BadImagesNameTheEvent) {
  using I = bot_core::image_t;
  const auto with_first_image = [](std::vector<std::uint8_t> data) {
    std::vector<testing::SessionEvent> events = small_session().events;
    const std::size_t i = first_image(events);
    events[i].data = std::move(data);
    return std::pair{log_of(events), i};
  };
  const std::int64_t t = small_session().events[first_image(small_session().events)].timestamp_us;
  struct Case {
    std::vector<std::uint8_t> data;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {testing::encode_raw_image(t, 640, 480, 640, I::PIXEL_FORMAT_GRAY, std::vector<std::uint8_t>(640 * 479)),
       "data has 306560 bytes, 640x480 with row_stride 640 needs 307200"},
      {testing::encode_raw_image(t, 640, 480, 600, I::PIXEL_FORMAT_GRAY, std::vector<std::uint8_t>(640 * 480)),
       "row_stride 600 is shorter than a row of 640x480 (640 bytes)"},
      {testing::encode_raw_image(t, 0, 480, 0, I::PIXEL_FORMAT_GRAY, {}), "image size 0x480 is not positive"},
      {testing::encode_raw_image(t, 640, 480, 1920, I::PIXEL_FORMAT_RGB, std::vector<std::uint8_t>(640 * 480)), "data has 307200 bytes"},
      {testing::encode_raw_image(t, 2, 2, 8, I::PIXEL_FORMAT_RGBA, std::vector<std::uint8_t>(16)), "pixel format RGBA is not supported"},
      {testing::encode_raw_image(t, 640, 480, 0, I::PIXEL_FORMAT_MJPEG, std::vector<std::uint8_t>(500, 0xff)),
       "MJPEG data of 500 bytes does not decode"},
  };
  for (const Case& c : cases) {
    const auto [log, event] = with_first_image(c.data);
    const std::string error = read_error(log);
    EXPECT_NE(error.find("robot log 'bad.lcmlog', event " + std::to_string(event) + " on 'CAMERA': " + c.reason), std::string::npos)
        << error;
  }
  // A JPEG whose size differs from the header's.
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), jpeg));
  const auto [log, event] = with_first_image(testing::encode_raw_image(t, 640, 480, 0, I::PIXEL_FORMAT_MJPEG, jpeg));
  EXPECT_NE(read_error(log).find("event " + std::to_string(event) + " on 'CAMERA': MJPEG data is 320x240 but the message says 640x480"),
            std::string::npos)
      << read_error(log);
}

TEST(RobotLog, CorruptLogIsAnErrorNamingTheLog) {
  std::vector<std::uint8_t> log = small_session().log_bytes();
  for (std::size_t i = 1000; i < 1100; ++i) log[i] ^= 0x5a;
  std::string error = read_error(log);
  EXPECT_NE(error.find("robot log 'bad.lcmlog' is corrupt: "), std::string::npos) << error;
  std::mt19937 rng(3);
  std::vector<std::uint8_t> noise(5000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  error = read_error(noise);
  EXPECT_FALSE(error.empty());
  EXPECT_NE(error.find("bad.lcmlog"), std::string::npos) << error;
  EXPECT_NE(error_of([] {
              read_robot_log_file("/nonexistent/x.lcmlog", {}, panda_kinematics());
            }).find("robot log '/nonexistent/x.lcmlog' cannot be opened"),
            std::string::npos);
  const fs::path dir = testing::fresh_test_dir("robot_log_files");
  EXPECT_NE(error_of([&] { read_robot_log_file(dir, {}, panda_kinematics()); }).find("is not a regular file"), std::string::npos);
  const fs::path empty = write_log(dir, {}, "empty.lcmlog");
  EXPECT_NE(error_of([&] { read_robot_log_file(empty, {}, panda_kinematics()); }).find("empty.lcmlog' has no images"), std::string::npos);
}

// Seeded random corruption of a valid session: every outcome is a result or a std::exception
// naming the log, never a crash or another exception type (run under the sanitizer build too).
TEST(RobotLog, RandomByteFlipsGiveAResultOrANamedError) {
  const std::vector<std::uint8_t> clean = small_session().log_bytes();
  std::mt19937 rng(2027);
  int errors = 0;
  for (int trial = 0; trial < dynzone::test::oracle_cases(300); ++trial) {
    std::vector<std::uint8_t> log = clean;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int f = 0; f < flips; ++f) log[rng() % log.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    try {
      const RobotLogViews v = read_robot_log(log, "flipped.lcmlog", {}, panda_kinematics());
      EXPECT_LE(v.views.size(), 4u);
    } catch (const std::runtime_error& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find("flipped.lcmlog"), std::string::npos) << e.what();
    }
  }
  RecordProperty("errors", errors);
}

// Through the wizard: images the states do not reach, a robot moving at every image, images of
// the wrong size; each error names the log and an event.
TEST(RobotLog, WizardErrorsNameTheLogAndTheEvent) {
  const fs::path dir = testing::fresh_test_dir("robot_log_bad");
  const testing::SyntheticSession& s = small_session();
  std::istringstream in;
  std::ostringstream out;

  // The state stream stops before the images (different clocks, a logger started late).
  std::vector<testing::SessionEvent> events = s.events;
  for (auto& e : events) {
    if (e.channel == "CAMERA") {
      e.data = testing::encode_image(e.timestamp_us + 30'000'000, GrayImage(640, 480, 100), testing::PixelFormat::kGray);
    }
  }
  fs::path log = write_log(dir, log_of(events), "late.lcmlog");
  std::string error = error_of([&] { run_wizard(log_config(dir, s.camera, log), in, out); });
  EXPECT_NE(error.find("robot log '" + log.string() + "': only 0 of 4 images"), std::string::npos) << error;
  EXPECT_NE(error.find("'late.lcmlog event "), std::string::npos) << error;
  EXPECT_NE(error.find("no robot state within 20 ms of the image (nearest 2"), std::string::npos) << error;

  // A robot moving at every image.
  events = s.events;
  for (auto& e : events) {
    if (e.channel == "PANDA_STATUS") {
      robot::Vector7d q = robot::Vector7d::Constant(0.1);
      robot::Vector7d qd = robot::Vector7d::Zero();
      qd[3] = 0.3;
      e.data = testing::encode_status(e.timestamp_us, q, qd);
    }
  }
  log = write_log(dir, log_of(events), "moving.lcmlog");
  error = error_of([&] { run_wizard(log_config(dir, s.camera, log), in, out); });
  EXPECT_NE(error.find("moving.lcmlog': only 0 of 4 images"), std::string::npos) << error;
  EXPECT_NE(error.find("robot moving: |qd| = 0.3000 rad/s at joint 4"), std::string::npos) << error;

  // Images of another size than the intrinsics.
  log = write_log(dir, s.log_bytes(), "vga.lcmlog");
  error = error_of([&] { run_wizard(log_config(dir, testing::hd_camera(), log), in, out); });
  EXPECT_NE(error.find("view 'vga.lcmlog event "), std::string::npos) << error;
  EXPECT_NE(error.find("is 640x480 but the intrinsics are for 1280x720"), std::string::npos) << error;

  // Two sources at once, or a log for the known-target method.
  WizardConfig both = log_config(dir, s.camera, log);
  both.images = dir;
  EXPECT_NE(error_of([&] { run_wizard(both, in, out); }).find("give views by one of"), std::string::npos);
  WizardConfig target = log_config(dir, s.camera, log);
  target.method = "target";
  target.target_pose = "0 0 1 1 0 0 0";
  EXPECT_NE(error_of([&] { run_wizard(target, in, out); }).find("need --method handeye"), std::string::npos);
  WizardConfig no_fk = log_config(dir, s.camera, log);
  no_fk.flange_kinematics = {};
  EXPECT_NE(error_of([&] { run_wizard(no_fk, in, out); }).find("forward kinematics"), std::string::npos);
}

TEST(RobotLog, ParamsValidateNamesTheField) {
  RobotLogParams p;
  p.image_channel = "";
  EXPECT_NE(error_of([&] { p.validate(); }).find("--image-channel"), std::string::npos);
  p = {};
  p.image_channel = p.status_channel;
  EXPECT_NE(error_of([&] { p.validate(); }).find("both 'PANDA_STATUS'"), std::string::npos);
  p = {};
  p.max_time_offset_s = 0.0;
  EXPECT_NE(error_of([&] { p.validate(); }).find("max_time_offset_s"), std::string::npos);
  p = {};
  p.max_joint_speed_radps = -1.0;
  EXPECT_NE(error_of([&] { p.validate(); }).find("max_joint_speed_radps"), std::string::npos);
}

}  // namespace
}  // namespace dynzone::calibration
