// `dynzone replay`, `dynzone record` and `dynzone live` end to end.
//  - replay in-process: its outputs, its telemetry (through LCM's file provider) matching its
//    events and cycles, the video, and every kind of bad input: a clear error and exit 1, or a
//    corrupt region skipped with a warning;
//  - record, lcm-logger and lcm-logplayer in both directions, as real processes on a UDP
//    multicast bus (skipped, with the reason, where the host has no multicast on loopback);
//  - live against lcm-logplayer as the tracker: no skeletons at first means "human unknown"
//    (stale input: stop), skeletons arriving let the robot go; and SIGINT keeps the outputs.
#include "calibration/calibration_file.hpp"
#include "hrc/event_t.hpp"
#include "hrc/metrics_t.hpp"
#include "lcmtypes/checked_decode.hpp"
#include "perception/event_log.hpp"
#include "perception/skeleton_lcm.hpp"
#include "perception/skeleton_session.hpp"

#include "tests/support/cli.hpp"
#include "tests/support/lcm_bus.hpp"
#include "tests/support/skeletons.hpp"
#include "tests/support/panda.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <thread>

namespace dynzone::app {
namespace {

using test::read_text;
using test::run_cli;
using test::TempDir;

const std::string kSession = test::data_path("sessions/walk_131_02.lcmlog");

std::map<std::string, int> count_channels(const std::string& path) {
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(path);
  perception::LogReader reader(bytes);
  std::map<std::string, int> n;
  while (auto e = reader.next()) ++n[std::string(e->channel)];
  return n;
}

int count_lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST(Replay, WritesItsOutputsAndTelemetryAgreesWithThem) {
  TempDir dir("dynzone_replay");
  const std::string telemetry = dir / "telemetry.lcmlog";
  const test::CliResult r = run_cli(
      {"replay", kSession, "--seed", "1", "--out", dir / "out", "--no-plots", "--video", "--telemetry", "file://" + telemetry + "?mode=w"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("The robot finished the task in"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stopped 1 time for the person"), std::string::npos) << r.out;  // tests/golden holds the same run
  const nlohmann::json events = nlohmann::json::parse(read_text(dir / "out/events.json"));
  const nlohmann::json metrics = nlohmann::json::parse(read_text(dir / "out/metrics.json"));
  EXPECT_EQ(metrics["r_stops"].get<int>(), 1);
  const int cycles = count_lines(read_text(dir / "out/cycles.csv")) - 1;
  EXPECT_EQ(cycles, static_cast<int>(std::llround(metrics["t_time_s"].get<double>() / 0.005)) + 1);
  const std::map<std::string, int> channels = count_channels(telemetry);
  EXPECT_EQ(channels.at("ROBOT_STATE"), cycles);
  EXPECT_EQ(channels.at("SAFETY_ZONES"), cycles);
  EXPECT_EQ(channels.at("HUMAN_CAPSULES"), cycles);
  EXPECT_EQ(channels.at("SAFETY_EVENTS"), static_cast<int>(events.size()));
  EXPECT_GE(channels.at("SESSION_METRICS"), 10);
  // The last SESSION_METRICS are metrics.json's figures, bit for bit (one accumulator for both).
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(telemetry);
  perception::LogReader reader(bytes);
  hrc::metrics_t last;
  int decoded = 0;
  while (auto e = reader.next())
    if (e->channel == "SESSION_METRICS") {
      ASSERT_EQ(lcmtypes::decode_checked(e->data, last), "");
      ++decoded;
    }
  ASSERT_GT(decoded, 0);
  EXPECT_EQ(last.t_task_s, metrics["t_time_s"].get<double>());
  EXPECT_EQ(last.r_idle_percent, metrics["r_idle_pct"].get<double>());
  EXPECT_EQ(last.c_act_ws_percent, metrics["c_act_ws_pct"].get<double>());
  EXPECT_EQ(last.num_stops, metrics["r_stops"].get<int>());
  EXPECT_EQ(last.t_stop_rms_s, metrics["t_stop_rms_s"].get<double>());
  ASSERT_EQ(last.num_zones, 4);
  for (int z = 0; z < 4; ++z) EXPECT_EQ(last.r_sz_rms_m[z], metrics["r_sz_rms_m"][z].get<double>()) << z;
  EXPECT_EQ(last.cycles, cycles);
  // The video covers the session at 30 fps, and a still of the closest approach exists.
  EXPECT_TRUE(std::filesystem::file_size(dir / "out/session.mp4") > 10000);
  EXPECT_NE(r.out.find("(" + std::to_string(static_cast<int>(std::floor(metrics["t_time_s"].get<double>() * 30)) + 1) + " frames"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "out/closest.png"));
}

TEST(Replay, ASessionCarriesOnWithoutVideoAndRecordsWhy) {
  TempDir dir("dynzone_replay_novideo");
  std::filesystem::create_directories(dir / "out/session.mp4");  // a folder where the video should go
  const test::CliResult r = run_cli({"replay", kSession, "--out", dir / "out", "--no-plots", "--video"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("dynzone: event: video disabled:"), std::string::npos) << r.err;
  const nlohmann::json events = nlohmann::json::parse(read_text(dir / "out/events.json"));
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["kind"], "error");
  EXPECT_NE(events.back()["text"].get<std::string>().find("video disabled"), std::string::npos) << events.back();
  EXPECT_TRUE(std::filesystem::exists(dir / "out/metrics.json"));
}

TEST(Replay, ABadTelemetryBusIsReportedAndTheSessionCarriesOn) {
  TempDir dir("dynzone_replay_notelemetry");
  const test::CliResult r = run_cli({"replay", kSession, "--out", dir / "out", "--no-plots", "--telemetry", "nonsense://x"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("dynzone: event: telemetry disabled:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nonsense://x"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out/metrics.json"));
}

// A session seen by a calibrated camera: the skeletons are in the camera frame, the calibration
// places them in the base frame, and its expected error enlarges ξ and so every zone.
TEST(Replay, ACalibrationPlacesCameraSkeletonsAndEnlargesTheZones) {
  TempDir dir("dynzone_replay_calibration");
  calibration::CameraCalibration cal;
  cal.X_BaseCamera = Eigen::Translation3d(2.5, -1.0, 1.5) * Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.2, 0.4, -0.9).normalized());
  cal.intrinsics.width_px = 640;
  cal.intrinsics.height_px = 480;
  cal.intrinsics.fx_px = cal.intrinsics.fy_px = 600.0;
  cal.intrinsics.cx_px = 320.0;
  cal.intrinsics.cy_px = 240.0;
  cal.uncertainty = {0.004, 0.002};
  cal.workspace_distance_m = 2.5;
  cal.expected_position_error_m = cal.uncertainty.position_error_bound_m(cal.workspace_distance_m);
  cal.provenance = {"target", 10, "2026-12-13T00:00:00Z", "test"};
  calibration::write_calibration_file(dir / "camera.yaml", cal);
  // The shipped session, re-expressed in the camera frame.
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(kSession);
  const perception::SkeletonSession session = perception::load_skeleton_session(bytes, "HUMAN_SKELETONS", perception::SkeletonLimits{});
  std::vector<std::uint8_t> camera_log;
  std::int64_t n = 0;
  for (perception::SessionSkeletons e : session.skeletons) {
    e.list.frame_id = "camera_color_optical_frame";
    for (perception::Skeleton& b : e.list.bodies)
      for (Eigen::Vector3d& p : b.p_m) p = cal.X_BaseCamera.inverse() * p;
    perception::append_log_event(camera_log, n++, e.log_utime_us, "HUMAN_SKELETONS", perception::encode_skeleton_list(e.list));
  }
  test::write_text(dir / "camera.lcmlog", std::string(camera_log.begin(), camera_log.end()));

  const test::CliResult base = run_cli({"replay", kSession, "--seed", "1", "--out", dir / "base", "--no-plots"});
  const test::CliResult cam =
      run_cli({"replay", dir / "camera.lcmlog", "--seed", "1", "--calibration", dir / "camera.yaml", "--out", dir / "cam", "--no-plots"});
  ASSERT_EQ(base.code, 0) << base.err;
  ASSERT_EQ(cam.code, 0) << cam.err;
  char xi[64];
  std::snprintf(xi, sizeof xi, "xi %.3f m", cal.expected_position_error_m);
  EXPECT_NE(cam.out.find(xi), std::string::npos) << cam.out;
  const nlohmann::json m0 = nlohmann::json::parse(read_text(dir / "base/metrics.json"));
  const nlohmann::json m1 = nlohmann::json::parse(read_text(dir / "cam/metrics.json"));
  // The person is where the base-frame session has them (float32 keypoints: to a micrometre) ...
  EXPECT_NEAR(m1["human_in_workspace_s"].get<double>(), m0["human_in_workspace_s"].get<double>(), 0.01);
  // ... and every zone is larger by about ξ (the radii are RMS over slightly different runs).
  for (int z = 0; z < 4; ++z)
    EXPECT_NEAR(m1["r_sz_rms_m"][z].get<double>() - m0["r_sz_rms_m"][z].get<double>(), cal.expected_position_error_m, 0.01) << z;
  EXPECT_GE(m1["r_stops"].get<int>(), m0["r_stops"].get<int>());
}

TEST(Replay, BadInputIsAClearError) {
  TempDir dir("dynzone_replay_bad");
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string message;
  };
  // A log of garbage, a log whose skeletons are in a camera frame, a log with nothing on the channel.
  test::write_text(dir / "garbage.lcmlog", std::string(5000, 'x'));
  perception::SkeletonList list;
  list.frame_id = "camera_color_optical_frame";
  list.utime_us = 1;
  std::vector<std::uint8_t> camera_log;
  perception::append_log_event(camera_log, 0, 1, "HUMAN_SKELETONS", perception::encode_skeleton_list(list));
  test::write_text(dir / "camera.lcmlog", std::string(camera_log.begin(), camera_log.end()));
  const std::vector<Case> cases = {
      {{"replay", dir / "missing.lcmlog"}, 1, "missing.lcmlog"},
      {{"replay", dir / "garbage.lcmlog"}, 1, "holds no valid skeleton list"},
      {{"replay", kSession, "--channel", "NOBODY"}, 1, "holds no valid skeleton list on channel NOBODY"},
      {{"replay", dir / "camera.lcmlog", "--out", dir / "o"}, 1, "camera_color_optical_frame"},
      {{"replay", kSession, "--approach", "4"}, 1, "--approach '4'"},
      {{"replay", kSession, "--solver", "magic"}, 1, "--solver 'magic'"},
      {{"replay", kSession, "--max-age", "-1"}, 1, "--max-age -1"},
      {{"replay", kSession, "--max-age", "1e9"}, 1, "--max-age 1000000000"},
      {{"replay", kSession, "--max-gap", "nan"}, 1, "--max-gap nan"},
      {{"replay", kSession, "--late-allowance", "soon"}, 1, "--late-allowance 'soon'"},
      {{"replay", kSession, "--late-allowance", "0.5"}, 1, "--late-allowance 0.5"},
      {{"replay", kSession, "--restart-dwell", "-0.1"}, 1, "--restart-dwell -0.1"},
      {{"replay", kSession, "--forget-after", "0"}, 1, "--forget-after 0"},
      {{"replay", kSession, "--stop-end", "middle"}, 1, "--stop-end 'middle'"},
      {{"replay", kSession, "--directed-speed", "fast"}, 1, "--directed-speed 'fast'"},
      {{"replay", kSession, "--static-zones", "round"}, 1, "--static-zones 'round'"},
      {{"replay", kSession, "--torque-margin", "0.9"}, 1, "--torque-margin 0.9"},
      {{"replay", kSession, "--xi", "1e300"}, 1, "--xi"},
      {{"replay", kSession, "--seed", "-1"}, 1, "--seed -1 must be >= 0"},
      {{"replay", kSession, "--seed", "1", "--waypoints", "1000000"}, 1, "--waypoints = 1000000"},
      {{"replay", kSession, "--stream-rate", "-1"}, 1, "--stream-rate -1"},
      {{"replay", kSession, "--tracking-error", "5"}, 1, "--tracking-error 5"},
      {{"replay", kSession, "--scenario", dir / "none.yaml"}, 1, "none.yaml"},
      {{"replay", kSession, "--calibration", dir / "none.yaml"}, 1, "none.yaml"},
      {{"replay", kSession, "--seed", "1", "--scenario", "x"}, 2, "excludes"},
      {{"replay"}, 2, "session is required"},
  };
  for (const Case& c : cases) {
    const test::CliResult r = run_cli(c.args);
    EXPECT_EQ(r.code, c.code) << c.args.back() << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << r.err;
  }
}

TEST(Replay, SkipsAndCountsACorruptRegion) {
  TempDir dir("dynzone_replay_corrupt");
  std::string log = read_text(kSession);
  log[log.size() / 2 - 7] ^= 0x5a;  // somewhere inside an event: a bad message or a bad header
  for (size_t i = 0; i < 40; ++i) log[log.size() / 3 + i] = '\0';
  test::write_text(dir / "corrupt.lcmlog", log);
  const test::CliResult r = run_cli({"replay", dir / "corrupt.lcmlog", "--out", dir / "out", "--no-plots"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("dynzone: warning:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out/metrics.json"));
}

// ---- real processes on a multicast bus ----

using test::multicast_url;

TEST(Record, RecordsWhatLcmLogplayerPlaysAndLcmToolsReadWhatItWrites) {
  const std::string url = multicast_url(7681);
  if (url.empty()) GTEST_SKIP() << "no UDP multicast on loopback on this host (docs/sessions.md: ip route add 224.0.0.0/4 dev lo)";
  TempDir dir("dynzone_record");
  const std::string ours = dir / "ours.lcmlog", theirs = dir / "theirs.lcmlog";
  // 1. lcm-logplayer -> dynzone record.
  const pid_t recorder =
      test::spawn_process({test::dynzone_binary(), "record", "--out", ours, "--lcm-url", url}, dir / "rec.out", dir / "rec.err");
  ASSERT_GT(recorder, 0);
  ASSERT_TRUE(test::wait_for_text(dir / "rec.out", "recording")) << read_text(dir / "rec.err");
  const pid_t player = test::spawn_process({"lcm-logplayer", "--speed=4", "--lcm-url=" + url, kSession}, dir / "p.out", dir / "p.err");
  ASSERT_EQ(test::wait_process(player), 0) << read_text(dir / "p.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // > one flush interval (100 ms)
  // A crash loses at most the last flush interval: kill -9 and every event is already on disk.
  ::kill(recorder, SIGKILL);
  EXPECT_EQ(test::wait_process(recorder), 128 + SIGKILL);
  const std::vector<std::uint8_t> original_bytes = perception::read_file_bytes(kSession), ours_bytes = perception::read_file_bytes(ours);
  perception::LogReader original(original_bytes), recorded(ours_bytes);
  int n = 0;
  while (auto e = original.next()) {
    auto r = recorded.next();
    ASSERT_TRUE(r) << "the recording stops after " << n << " events";
    EXPECT_EQ(r->channel, e->channel);
    EXPECT_TRUE(std::equal(r->data.begin(), r->data.end(), e->data.begin(), e->data.end())) << "event " << n;
    ++n;
  }
  EXPECT_EQ(n, 312);
  EXPECT_TRUE(recorded.stats().clean()) << recorded.stats().first_problem;

  // 2. lcm-logplayer plays what dynzone wrote; lcm-logger records it; dynzone replays lcm-logger's file.
  const pid_t logger = test::spawn_process({"lcm-logger", "--lcm-url=" + url, "-q", "-f", theirs}, dir / "l.out", dir / "l.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const pid_t player2 = test::spawn_process({"lcm-logplayer", "--speed=4", "--lcm-url=" + url, ours}, dir / "p2.out", dir / "p2.err");
  ASSERT_EQ(test::wait_process(player2), 0) << read_text(dir / "p2.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(logger, SIGINT);
  test::wait_process(logger);
  const test::CliResult r = run_cli({"replay", theirs, "--out", dir / "out", "--no-plots"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("312 skeleton lists"), std::string::npos) << r.out;
}

TEST(Live, StopsWithoutSkeletonsAndGoesWhenTheyArrive) {
  const std::string url = multicast_url(7682);
  if (url.empty()) GTEST_SKIP() << "no UDP multicast on loopback on this host (docs/sessions.md: ip route add 224.0.0.0/4 dev lo)";
  TempDir dir("dynzone_live");
  const pid_t live = test::spawn_process({test::dynzone_binary(), "live", "--lcm-url", url, "--telemetry", "off", "--duration", "5",
                                          "--seed", "1", "--out", dir / "out", "--no-plots"},
                                         dir / "live.out", dir / "live.err");
  ASSERT_GT(live, 0);
  ASSERT_TRUE(test::wait_for_text(dir / "live.out", "Ctrl-C ends")) << read_text(dir / "live.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // a second without skeletons
  const pid_t player = test::spawn_process({"lcm-logplayer", "--lcm-url=" + url, kSession}, dir / "p.out", dir / "p.err");
  ASSERT_EQ(test::wait_process(live), 0) << read_text(dir / "live.err");
  ::kill(player, SIGINT);
  test::wait_process(player);
  const std::string out = read_text(dir / "live.out");
  const nlohmann::json events = nlohmann::json::parse(read_text(dir / "out/events.json"));
  ASSERT_GE(events.size(), 2u) << out;
  EXPECT_EQ(events[0]["kind"], "stale_input") << out;
  EXPECT_EQ(events[0]["text"], "no human data: human unknown");
  EXPECT_EQ(events[0]["t_s"].get<double>(), 0.0);
  bool restarted = false, late = false;
  for (const auto& e : events) {
    restarted |= e["kind"] == "restart" && e["t_s"].get<double>() > 1.0;
    late |= e["text"].get<std::string>().rfind("deadline missed", 0) == 0;
  }
#ifdef DYNZONE_SANITIZE
  // The sanitizer build runs slower than the 1 kHz real-time loop: its cycles are late beyond the
  // allowance, and a robot whose cycles are late must not restart. That much is checked there.
  if (!restarted) {
    EXPECT_TRUE(late) << "stayed stopped without a missed deadline:\n" << out;
  }
#else
  EXPECT_TRUE(restarted) << out;
  (void)late;
#endif
  EXPECT_NE(out.find("skeletons: "), std::string::npos) << out;
  EXPECT_EQ(out.find("skeletons: 0 received"), std::string::npos) << out;
}

TEST(Live, BadMessagesAreCountedAndKeepTheRobotStopped) {
  const std::string url = multicast_url(7683);
  if (url.empty()) GTEST_SKIP() << "no UDP multicast on loopback on this host (docs/sessions.md: ip route add 224.0.0.0/4 dev lo)";
  TempDir dir("dynzone_live_bad");
  // Two seconds of a "tracker" that sends only bad messages: NaN keypoints, a person 25 m away,
  // unknown fingerprints, truncated messages, a camera frame without a calibration.
  std::vector<std::uint8_t> log;
  const std::int64_t t0 = 1'700'000'000'000'000;
  const perception::SkeletonList good = test::one_valid_list();
  for (int i = 0; i < 60; ++i) {
    perception::SkeletonList l = good;
    l.utime_us = l.capture_utime_us = t0 + i * 33'333;
    std::vector<std::uint8_t> bytes;
    switch (i % 5) {
      case 0:
        l.bodies[0].p_m[4].x() = NAN;
        bytes = perception::encode_skeleton_list(l);
        break;
      case 1:
        l.bodies[0].p_m[4].x() = 25.0;
        bytes = perception::encode_skeleton_list(l);
        break;
      case 2:
        bytes = perception::encode_skeleton_list(l);
        bytes[0] ^= 0xff;
        break;
      case 3:
        bytes = perception::encode_skeleton_list(l);
        bytes.resize(bytes.size() / 2);
        break;
      case 4:
        l.frame_id = "camera";
        bytes = perception::encode_skeleton_list(l);
        break;
    }
    perception::append_log_event(log, i, l.utime_us, "HUMAN_SKELETONS", bytes);
  }
  test::write_text(dir / "bad.lcmlog", std::string(log.begin(), log.end()));
  const pid_t live = test::spawn_process(
      {test::dynzone_binary(), "live", "--lcm-url", url, "--telemetry", "off", "--duration", "3.5", "--out", dir / "out", "--no-plots"},
      dir / "live.out", dir / "live.err");
  ASSERT_TRUE(test::wait_for_text(dir / "live.out", "Ctrl-C ends")) << read_text(dir / "live.err");
  const pid_t player = test::spawn_process({"lcm-logplayer", "--lcm-url=" + url, dir / "bad.lcmlog"}, dir / "p.out", dir / "p.err");
  ASSERT_EQ(test::wait_process(live), 0) << read_text(dir / "live.err");
  test::wait_process(player);
  const std::string out = read_text(dir / "live.out");
  const nlohmann::json events = nlohmann::json::parse(read_text(dir / "out/events.json"));
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0]["kind"], "stale_input");
  for (const auto& e : events) EXPECT_NE(e["kind"], "restart") << out;  // never a valid skeleton: never moves
  // 60 sent: 12 with NaN and 12 too far are rejected, 24 do not decode, 12 are in an unknown frame.
  EXPECT_NE(out.find("skeletons: 60 received, 0 used, 24 did not decode, 24 rejected, 12 in an unknown frame"), std::string::npos) << out;
}

TEST(Live, RejectsBadOptions) {
  EXPECT_EQ(run_cli({"live", "--robot", "real"}).code, 1);
  EXPECT_EQ(run_cli({"live", "--human", "camera"}).code, 1);
  const test::CliResult r = run_cli({"live", "--lcm-url", "nonsense://x", "--out", "/tmp/dynzone_live_bad"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nonsense://x"), std::string::npos) << r.err;
  const test::CliResult channel = run_cli({"live", "--lcm-url", "memq://", "--channel", "HUMAN_*", "--out", "/tmp/dynzone_live_bad"});
  EXPECT_EQ(channel.code, 1);
  EXPECT_NE(channel.err.find("the skeleton channel 'HUMAN_*' is not a literal channel name: '*' at position 7"), std::string::npos)
      << channel.err;
}

TEST(Replay, RealtimeEndsCleanlyOnSigint) {
  TempDir dir("dynzone_replay_sigint");
  const pid_t replay = test::spawn_process(
      {test::dynzone_binary(), "replay", kSession, "--realtime", "--telemetry", "off", "--out", dir / "out", "--no-plots"}, dir / "r.out",
      dir / "r.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ::kill(replay, SIGINT);
  EXPECT_EQ(test::wait_process(replay), 0) << read_text(dir / "r.err");
  const std::string out = read_text(dir / "r.out");
  EXPECT_NE(out.find("interrupted"), std::string::npos) << out;
  EXPECT_TRUE(std::filesystem::exists(dir / "out/metrics.json"));
}

TEST(Replay, ASimulatedClockReplayInterruptedKeepsWhatRanAndAFullDiskLosesNoSmallFile) {
  TempDir dir("dynzone_replay_interrupted");
  // A long random task (200 way points, 400 s of task) runs for many seconds of wall time.
  const pid_t replay = test::spawn_process({test::dynzone_binary(), "replay", kSession, "--seed", "1", "--waypoints", "200", "--max-time",
                                            "1000", "--out", dir / "out", "--no-plots"},
                                           dir / "r.out", dir / "r.err");
  ASSERT_TRUE(test::wait_for_text(dir / "r.out", "restart after"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(replay, SIGTERM);
  EXPECT_EQ(test::wait_process(replay), 0) << read_text(dir / "r.err");
  EXPECT_NE(read_text(dir / "r.out").find("interrupted"), std::string::npos) << read_text(dir / "r.out");
  const nlohmann::json metrics = nlohmann::json::parse(read_text(dir / "out/metrics.json"));
  EXPECT_FALSE(metrics["finished"].get<bool>());
  EXPECT_GT(count_lines(read_text(dir / "out/cycles.csv")), 10);
  // /dev/full as every output: each file is tried, and the error names them with the reason.
  if (std::filesystem::exists("/dev/full")) {
    std::filesystem::create_directories(dir / "full");
    for (const char* f : {"metrics.json", "events.json", "cycles.csv", "control.csv"})
      std::filesystem::create_symlink("/dev/full", std::filesystem::path(dir / "full") / f);
    const test::CliResult r = run_cli({"replay", kSession, "--seed", "1", "--waypoints", "1", "--out", dir / "full", "--no-plots"});
    EXPECT_EQ(r.code, 1);
    for (const char* f : {"metrics.json", "events.json", "cycles.csv", "control.csv"}) EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    // In real time the series streams while the session runs: the full disk under control.csv is
    // named in a warning, an event and the error, the other files are written, exit 1.
    std::filesystem::create_directories(dir / "full_rt");
    std::filesystem::create_symlink("/dev/full", dir / "full_rt/control.csv");
    const test::CliResult rt = run_cli({"replay", kSession, "--seed", "1", "--waypoints", "1", "--max-time", "2", "--realtime",
                                        "--telemetry", "off", "--out", dir / "full_rt", "--no-plots"});
    EXPECT_EQ(rt.code, 1);
    EXPECT_NE(rt.err.find("dynzone: error: cannot write '" + (dir / "full_rt/control.csv") + "': No space left on device"),
              std::string::npos)
        << rt.err;
    EXPECT_TRUE(nlohmann::json::parse(read_text(dir / "full_rt/metrics.json")).contains("t_time_s"));
    const nlohmann::json events = nlohmann::json::parse(read_text(dir / "full_rt/events.json"));
    ASSERT_FALSE(events.empty());
    EXPECT_NE(events.back()["text"].get<std::string>().find("control steps not written to cycles.csv and control.csv"), std::string::npos)
        << events.back();
    EXPECT_GT(count_lines(read_text(dir / "full_rt/cycles.csv")), 100);
  }
}

}  // namespace
}  // namespace dynzone::app
