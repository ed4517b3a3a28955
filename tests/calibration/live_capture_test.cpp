// Live hand-eye capture over LCM (calibration/live_feed.hpp and the wizard's --live mode) with
// real peer processes: lcm-logplayer replays a synthetic calibration session onto the UDP
// multicast bus, the wizard captures views automatically or on Enter; lcm-logger records a session
// from the bus that the --robot-log path then reads. Skipped (with the reason) when a probe message
// does not come back over multicast.
#include "calibration/live_feed.hpp"

#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "calibration/wizard.hpp"
#include "tests/calibration/synthetic_session.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/panda.hpp"

namespace dynzone::calibration {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::pose_error;

const std::string kUrl = "udpm://239.255.76.67:7667?ttl=0";

// Channel names of this process, so parallel test runs on the same bus do not mix.
std::string channel(const std::string& stem) { return "DYNZONE_TEST_" + stem + "_" + std::to_string(::getpid()); }

// Empty when a message published on the bus comes back, else why not.
std::string multicast_problem() {
  lcm::LCM bus(kUrl);
  if (!bus.good()) return "liblcm cannot open " + kUrl;
  struct Probe {  // liblcm's C API: the C++ wrapper's subscriptions fail UBSan's vptr check (LCM 1.3.1)
    bool received = false;
    static void on(const lcm_recv_buf_t*, const char*, void* self) { static_cast<Probe*>(self)->received = true; }
  } probe;
  const std::string name = channel("PROBE");
  lcm_subscribe(bus.getUnderlyingLCM(), name.c_str(), &Probe::on, &probe);
  const std::uint8_t payload[4] = {1, 2, 3, 4};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!probe.received && std::chrono::steady_clock::now() < deadline) {
    bus.publish(name, payload, sizeof payload);
    bus.handleTimeout(200);
  }
  return probe.received ? "" : "a probe message on " + kUrl + " did not come back within 2 s (no multicast on loopback?)";
}

// A child process (tests/support/cli.hpp's spawner), stopped by SIGINT (lcm-logger then closes
// its file) and waited for when the handle goes.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& output)
      : pid_(dynzone::test::spawn_process(args, output.string(), output.string() + ".err")) {}
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  int stop() {
    if (pid_ <= 0) return 0;
    ::kill(pid_, SIGINT);
    return wait();
  }
  int wait() {
    const int code = dynzone::test::wait_process(pid_);
    pid_ = -1;
    return code;
  }

 private:
  pid_t pid_ = -1;
};

const FlangeKinematics& panda_kinematics() {
  static const FlangeKinematics k =
      load_flange_kinematics(dynzone::test::data_path("robots/panda.urdf"), dynzone::test::data_path("robots/panda_params.yaml"));
  return k;
}

// 15 rest poses of 1.2 s, 10 Hz MJPEG images during rests and one while moving, 200 Hz states.
testing::SyntheticSession live_session(int poses) {
  testing::SessionSpec spec;
  spec.poses = poses;
  spec.seed = 31;
  spec.camera = testing::vga_camera();
  spec.camera_distance_m = 0.7;
  spec.status_rate_hz = 200.0;
  spec.rest_s = 1.2;
  spec.move_s = 0.4;
  spec.image_period_s = 0.1;
  spec.format = testing::PixelFormat::kMjpeg;
  spec.status_channel = channel("STATUS");
  spec.image_channel = channel("CAMERA");
  return testing::make_synthetic_session(spec);
}

fs::path write_log(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  EXPECT_NE(f, nullptr);
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  return path;
}

WizardConfig live_config(const fs::path& dir, const testing::SyntheticSession& s) {
  WizardConfig config;
  config.interactive = false;
  config.intrinsics_file = testing::write_camera_yaml(dir, s.camera);
  config.method = "handeye";
  config.board = "taggrid:2x2:0.07:0.014";
  config.live = true;
  config.lcm_url = kUrl;
  config.robot_log_params.status_channel = channel("STATUS");
  config.robot_log_params.image_channel = channel("CAMERA");
  config.capture_rest_s = 0.4;
  config.live_timeout_s = 3.0;
  config.flange_kinematics = panda_kinematics();
  config.output = dir / "calibration.yaml";
  return config;
}

std::unique_ptr<Child> play(const fs::path& log, double speed) {
  return std::make_unique<Child>(std::vector<std::string>{LCM_LOGPLAYER, "-s", std::to_string(speed), "-l", kUrl, log.string()},
                                 log.string() + ".player.txt");
}

TEST(LiveCapture, AutoCaptureFromLcmLogplayerUntilEnoughViews) {
  if (const std::string why = multicast_problem(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = testing::fresh_test_dir("live_auto");
  const testing::SyntheticSession s = live_session(15);
  const fs::path log = write_log(dir / "session.lcmlog", s.log_bytes());
  WizardConfig config = live_config(dir, s);
  config.auto_capture = true;
  std::istringstream in;
  std::ostringstream out;
  const auto t0 = std::chrono::steady_clock::now();
  const auto player = play(log, 1.5);
  const CameraCalibration cal = run_wizard(config, in, out);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  player->stop();
  const std::string text = out.str();
  const auto e = pose_error(cal.X_BaseCamera, s.X_BaseCamera);
  std::printf("  live auto-capture: %d views in %.1f s; %.2f mm %.3f deg\n", cal.provenance.views, wall_s, 1e3 * e.translation_m,
              e.rotation_deg);
  // Enough views stops the capture: 12 views with 30 deg rotation and axis spread.
  EXPECT_GE(cal.provenance.views, 12);
  EXPECT_LE(cal.provenance.views, 15);
  EXPECT_LT(e.translation_m, 0.002) << text;
  EXPECT_LT(e.rotation_deg, 0.2) << text;
  for (const char* expected : {"live on udpm://", "a view is taken each time the robot has been at rest for 0.4 s", "live: t ", "at rest",
                               "4 of 4 board tags", "view 1 'live view at t", "enough views"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << expected << " in\n" << text;
  }
}

TEST(LiveCapture, InteractiveEnterTakesOneViewPerRestPose) {
  if (const std::string why = multicast_problem(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = testing::fresh_test_dir("live_enter");
  const testing::SyntheticSession s = live_session(8);
  const fs::path log = write_log(dir / "session.lcmlog", s.log_bytes());
  WizardConfig config = live_config(dir, s);
  config.interactive = true;
  std::istringstream in("\n\nnot a command\n\n\n\ndone\n");
  std::ostringstream out;
  const auto player = play(log, 2.0);
  const CameraCalibration cal = run_wizard(config, in, out);
  player->stop();
  const std::string text = out.str();
  EXPECT_EQ(cal.provenance.views, 5) << text;
  EXPECT_NE(text.find("press Enter to take a view, or type 'done'"), std::string::npos) << text;
  EXPECT_NE(text.find("taking a view as soon as the robot is at rest"), std::string::npos) << text;
  // The five views are five different rest poses (one view per rest period).
  EXPECT_LT(pose_error(cal.X_BaseCamera, s.X_BaseCamera).translation_m, 0.005) << text;
}

// `dynzone calibrate wizard --live` with Enter presses from a pipe on stdin: the command's stdin
// check sees lines std::cin has already buffered, so three Enters sent at once give three views
// at three rest poses, then 'done' ends the capture.
TEST(LiveCapture, CommandLineTakesAViewPerEnterFromStdin) {
  if (const std::string why = multicast_problem(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = testing::fresh_test_dir("live_cli");
  const testing::SyntheticSession s = live_session(6);
  const fs::path log = write_log(dir / "session.lcmlog", s.log_bytes());
  const fs::path camera = testing::write_camera_yaml(dir, s.camera);
  const auto player = play(log, 1.0);
  const std::string command = "(printf '\\n\\n\\n'; sleep 7; echo done) | " + std::string(DYNZONE_BINARY_DIR) +
                              "/dynzone calibrate wizard --live --intrinsics " + camera.string() +
                              " --method handeye --board taggrid:2x2:0.07:0.014 --status-channel " + channel("STATUS") +
                              " --image-channel " + channel("CAMERA") + " --rest-time-s 0.4 --lcm-url '" + kUrl + "' --out " +
                              (dir / "calibration.yaml").string() + " > " + (dir / "out.txt").string() + " 2>&1";
  const int code = std::system(command.c_str());
  player->stop();
  std::ifstream file(dir / "out.txt");
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("view 3 'live view"), std::string::npos) << text;
  EXPECT_EQ(text.find("view 4 'live view"), std::string::npos) << text;
  EXPECT_EQ(read_calibration_file(dir / "calibration.yaml").provenance.views, 3);
}

TEST(LiveCapture, LcmLoggerRecordsASessionTheLogPathReads) {
  if (const std::string why = multicast_problem(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = testing::fresh_test_dir("live_record");
  const testing::SyntheticSession s = live_session(4);
  const fs::path source = write_log(dir / "source.lcmlog", s.log_bytes());
  const fs::path recorded = dir / "recorded.lcmlog";
  Child logger({LCM_LOGGER, "-q", "-f", "-c", "DYNZONE_TEST_.*_" + std::to_string(::getpid()), "--lcm-url=" + kUrl, recorded.string()},
               dir / "logger.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the logger subscribes
  const auto player = play(source, 4.0);
  EXPECT_EQ(player->wait(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  logger.stop();
  RobotLogParams params;
  params.status_channel = channel("STATUS");
  params.image_channel = channel("CAMERA");
  const RobotLogViews views = read_robot_log_file(recorded, params, panda_kinematics());
  // UDP may lose an image; every received rest pose gives one view at its true flange pose.
  EXPECT_GE(views.views.size(), 3u);
  for (const auto& v : views.views) {
    double best_m = 1.0;
    for (const auto& X : s.X_BaseFlange_true) best_m = std::min(best_m, (X.translation() - v.X_BaseFlange.translation()).norm());
    EXPECT_LT(best_m, 1e-3) << v.name;
  }
}

// Raw 640x480 grey images are 300 KB in back-to-back UDP fragments: with the kernel's default
// receive buffer about half were lost; the feed's larger buffer and receiver thread keep them.
TEST(LiveCapture, RawImagesArriveWhole) {
  if (const std::string why = multicast_problem(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = testing::fresh_test_dir("live_raw");
  testing::SessionSpec spec;
  spec.poses = 4;
  spec.seed = 8;
  spec.camera = testing::vga_camera();
  spec.camera_distance_m = 0.7;
  spec.status_rate_hz = 500.0;
  spec.rest_s = 0.5;
  spec.image_period_s = 0.05;  // 9 per rest, 20 Hz
  spec.status_channel = channel("RAW_STATUS");
  spec.image_channel = channel("RAW_CAMERA");
  const testing::SyntheticSession s = testing::make_synthetic_session(spec);
  int published = 0;
  for (const auto& e : s.events) published += e.channel == spec.image_channel ? 1 : 0;
  LiveFeedParams params;
  params.lcm_url = kUrl;
  params.status_channel = spec.status_channel;
  params.image_channel = spec.image_channel;
  LiveFeed feed(params);
  const auto player = play(write_log(dir / "raw.lcmlog", s.log_bytes()), 1.0);
  EXPECT_EQ(player->wait(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const LiveSnapshot snap = feed.snapshot();
  std::printf("  raw 640x480 images: %lld of %d received\n", static_cast<long long>(snap.images), published);
  EXPECT_GE(snap.images, published * 9 / 10);
  EXPECT_EQ(snap.bad_messages, 0) << snap.last_problem;
  const auto image = feed.newest_image(0);
  ASSERT_TRUE(image.has_value());
  EXPECT_EQ(image->image.width_px, 640);
}

TEST(LiveCapture, UrlGetsALargeReceiveBuffer) {
  EXPECT_EQ(live_feed_url(kUrl), kUrl + "&recv_buf_size=" + std::to_string(kLiveReceiveBufferBytes));
  EXPECT_EQ(live_feed_url("udpm://239.255.76.67:7667"), "udpm://239.255.76.67:7667?recv_buf_size=4194304");
  EXPECT_EQ(live_feed_url("udpm://239.255.76.67:7667?recv_buf_size=1000"), "udpm://239.255.76.67:7667?recv_buf_size=1000");
  EXPECT_EQ(live_feed_url("file:///tmp/x.log?speed=2"), "file:///tmp/x.log?speed=2");
  ::setenv("LCM_DEFAULT_URL", "udpm://239.255.1.1:7000?ttl=0", 1);
  EXPECT_EQ(live_feed_url(""), "udpm://239.255.1.1:7000?ttl=0&recv_buf_size=4194304");
  ::unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(live_feed_url(""), kUrl + "&recv_buf_size=4194304");
}

TEST(LiveCapture, SilentBusIsAnErrorNamingTheChannels) {
  if (const std::string why = multicast_problem(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = testing::fresh_test_dir("live_silent");
  testing::SyntheticSession s;
  s.camera = testing::vga_camera();
  WizardConfig config = live_config(dir, s);
  config.auto_capture = true;
  config.live_timeout_s = 0.5;
  std::istringstream in;
  std::ostringstream out;
  const std::string error = error_of([&] { run_wizard(config, in, out); });
  EXPECT_NE(error.find("calibrate --live: no message on '" + channel("STATUS") + "' or '" + channel("CAMERA") + "' for 0.5 s"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("0 views taken, need 3"), std::string::npos) << error;
}

TEST(LiveCapture, BadMessagesAreCountedWithTheReason) {
  if (const std::string why = multicast_problem(); !why.empty()) GTEST_SKIP() << why;
  LiveFeedParams params;
  params.lcm_url = kUrl;
  params.status_channel = channel("BAD_STATUS");
  params.image_channel = channel("BAD_CAMERA");
  LiveFeed feed(params);
  lcm::LCM bus(kUrl);
  const std::vector<std::uint8_t> garbage = {0x12, 0x34, 0x56, 0x78, 0x9a, 0xbc, 0xde, 0xf0, 1};
  const std::vector<std::uint8_t> six = testing::encode_status(5, robot::Vector7d::Zero(), robot::Vector7d::Zero(), 6);
  const std::vector<std::uint8_t> status = testing::encode_status(7, robot::Vector7d::Constant(0.2), robot::Vector7d::Zero());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < deadline) {
    bus.publish(params.status_channel, garbage.data(), static_cast<unsigned>(garbage.size()));
    bus.publish(params.status_channel, six.data(), static_cast<unsigned>(six.size()));
    bus.publish(params.status_channel, status.data(), static_cast<unsigned>(status.size()));
    bus.publish(params.image_channel, garbage.data(), static_cast<unsigned>(garbage.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (feed.snapshot().has_state && feed.snapshot().images > 0) break;
  }
  const LiveSnapshot snap = feed.snapshot();
  EXPECT_TRUE(snap.has_state);
  EXPECT_EQ(snap.state_utime_us, 7);
  EXPECT_TRUE(snap.at_rest);
  EXPECT_DOUBLE_EQ(snap.q_rad[3], 0.2);
  EXPECT_GE(snap.bad_messages, 2);
  EXPECT_FALSE(feed.newest_image(0).has_value());
  EXPECT_NE(feed.snapshot().last_problem.find(params.image_channel + ": fingerprint 0x123456789abcdef0 is no known type"),
            std::string::npos)
      << feed.snapshot().last_problem;
}

TEST(LiveCapture, SetupErrorsNameTheFlag) {
  LiveFeedParams params;
  params.lcm_url = "nosuchprovider://x";
  EXPECT_NE(error_of([&] { LiveFeed feed(params); }).find("cannot open the LCM bus 'nosuchprovider://x'"), std::string::npos);
  params = {};
  params.image_channel = params.status_channel;
  EXPECT_NE(error_of([&] { LiveFeed feed(params); }).find("both 'PANDA_STATUS'"), std::string::npos);
  const fs::path dir = testing::fresh_test_dir("live_setup");
  testing::SyntheticSession s;
  s.camera = testing::vga_camera();
  WizardConfig config = live_config(dir, s);
  std::istringstream in;
  std::ostringstream out;
  EXPECT_NE(error_of([&] { run_wizard(config, in, out); }).find("--live without --auto-capture needs the interactive wizard"),
            std::string::npos);
  config.auto_capture = true;
  config.capture_rest_s = 0.0;
  EXPECT_NE(error_of([&] { run_wizard(config, in, out); }).find("--rest-time-s"), std::string::npos);
}

}  // namespace
}  // namespace dynzone::calibration
