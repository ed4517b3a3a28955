// `dynzone session from-bvh` and `dynzone session info` (app/cmd_session.cpp), driven in-process
// through app::run on the real CMU walk and on bad input.
#include "app/cli.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/skeletons.hpp"
#include "perception/event_log.hpp"
#include "perception/skeleton_lcm.hpp"
#include "perception/skeleton_session.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace dynzone::app {
namespace {

namespace fs = std::filesystem;

using Result = test::CliResult;
using test::run_cli;

class SessionCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dynzone_session_cli_" + std::to_string(::getpid()) + "_" + testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

const std::string kWalk = std::string(DYNZONE_THIRD_PARTY_DIR) + "/mocap/cmu-131/scaled_131_02.bvh";

TEST_F(SessionCli, FromBvhWritesASessionThatInfoReads) {
  const std::string out = path("walk.lcmlog");
  Result r = run_cli({"session", "from-bvh", kWalk, "--place", "2.5,0.3,3.14159265", "--rate", "30", "--latency-ms", "50", "--noise-m",
                      "0.005", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("31 joints + 7 End Sites, 1248 frames at 120 Hz (10.391 s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 trailing duplicate frame trimmed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("312 skeleton lists at 30 Hz on HUMAN_SKELETONS, latency 50 ms"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out + ".partial"));
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(out);
  const perception::SkeletonSession s = perception::load_skeleton_session(bytes, "HUMAN_SKELETONS", {});
  ASSERT_EQ(s.skeletons.size(), 312u);
  EXPECT_TRUE(s.stats.clean());
  // The log's timestamps are the publish times: capture + latency.
  EXPECT_EQ(s.skeletons[0].log_utime_us, 50'000);
  EXPECT_EQ(s.skeletons[0].list.capture_utime_us, 0);
  // It starts at the placement and walks toward -x (yaw = pi), i.e. toward the robot.
  const auto hip = [](const perception::Skeleton& b) {
    return 0.5 * (b.at(perception::Coco18::kRightHip) + b.at(perception::Coco18::kLeftHip));
  };
  EXPECT_NEAR(hip(s.skeletons.front().list.bodies[0]).x(), 2.5, 0.1);
  EXPECT_LT(hip(s.skeletons.back().list.bodies[0]).x(), 1.0);

  r = run_cli({"session", "info", out});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("312 valid lists on HUMAN_SKELETONS over 10.367 s"), std::string::npos) << r.out;
}

TEST_F(SessionCli, BadOptionsAreErrors) {
  Result r = run_cli({"session", "from-bvh", kWalk, "--place", "1,2", "--out", path("x.lcmlog")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--place needs 3 numbers x_m,y_m,yaw_rad, got '1,2'"), std::string::npos) << r.err;
  r = run_cli({"session", "from-bvh", kWalk, "--place", "1,a,0", "--out", path("x.lcmlog")});
  EXPECT_NE(r.err.find("--place: 'a' is not a number"), std::string::npos) << r.err;
  r = run_cli({"session", "from-bvh", kWalk, "--rate", "0", "--out", path("x.lcmlog")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("rate_hz = 0.000000 must be in (0"), std::string::npos) << r.err;
  r = run_cli({"session", "from-bvh", kWalk, "--noise-m", "-1", "--out", path("x.lcmlog")});
  EXPECT_NE(r.err.find("noise_sigma_m = -1.000000"), std::string::npos) << r.err;
  r = run_cli({"session", "from-bvh", kWalk});
  EXPECT_NE(r.code, 0);  // usage error (CLI11's exit code)
  EXPECT_NE(r.err.find("--out is required"), std::string::npos) << r.err;
  r = run_cli({"session", "from-bvh", path("missing.bvh"), "--out", path("x.lcmlog")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.bvh: cannot open"), std::string::npos) << r.err;
  r = run_cli({"session", "from-bvh", kWalk, "--out", path("no/such/dir/x.lcmlog")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot create log"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("x.lcmlog")));
}

TEST_F(SessionCli, BadBvhNamesFileAndLine) {
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(kWalk);
  std::string text(bytes.begin(), bytes.end());
  text.replace(text.find("Frames: 1248"), 12, "Frames: 1249");
  const std::string bvh = path("short.bvh");
  std::ofstream(bvh) << text;
  const Result r = run_cli({"session", "from-bvh", bvh, "--out", path("x.lcmlog")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("short.bvh:1435: 'Frames: 1249' (line 186) but the motion data ends after 1248 frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("x.lcmlog")));
}

TEST_F(SessionCli, InfoReportsACorruptLog) {
  const std::string out = path("walk.lcmlog");
  ASSERT_EQ(run_cli({"session", "from-bvh", kWalk, "--out", out}).code, 0);
  std::vector<std::uint8_t> bytes = perception::read_file_bytes(out);
  bytes[0] = 0;                    // bad sync word on the first event
  bytes.resize(bytes.size() - 7);  // and a truncated last event
  const std::string bad = path("bad.lcmlog");
  std::ofstream(bad, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const Result r = run_cli({"session", "info", bad});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("310 valid lists"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 corrupt regions"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truncated at the end"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("bad.lcmlog: the session has problems; first: bad sync word 0x00a1da01 at byte 0"), std::string::npos) << r.err;
}

// Issue #15: from-bvh wrote sessions its own checker rejects (keypoints at +-inf with confidence 1),
// ran out of memory on `Frame Time: 1000`, and left `*.partial` files when it failed.
TEST_F(SessionCli, FromBvhRefusesImplausibleInputAndLeavesNothing) {
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(kWalk);
  const std::string walk(bytes.begin(), bytes.end());
  const auto edited = [&](const std::string& from, const std::string& to) {
    std::string text = walk;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  struct Case {
    std::string bvh_text;
    std::vector<std::string> args;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {edited("OFFSET 0.070429 -0.092715 0.040477", "OFFSET 1e300 -0.092715 0.040477"),
       {},
       ".bvh:12: OFFSET of 'LeftHip' (1e+300 -0.092715 0.040477) is longer than the plausible 10000 units"},
      {edited("0.271524 0.965040", "1e300 0.965040"), {}, ".bvh:188: value 1 of frame 1 '1e300' exceeds the plausible 1000000"},
      {edited("Frame Time: 0.008333", "Frame Time: 1e300"), {}, ".bvh:187: Frame Time: 1e+300 s must lie in (0, 1] s"},
      {edited("Frame Time: 0.008333", "Frame Time: 1000"), {}, ".bvh:187: Frame Time: 1000 s must lie in (0, 1] s"},
      {walk, {"--place", "1e300,0,0"}, "placement (1e+300, 0, 0) must have |x_m|, |y_m| <= 20 m"},
      {walk, {"--unit-m", "100"}, "skeleton list 0 (t = 0 s) would be refused by the session reader: "},
  };
  for (const Case& c : cases) {
    const std::string bvh = path("bad.bvh"), out = path("out.lcmlog");
    std::ofstream(bvh) << c.bvh_text;
    std::vector<std::string> args = {"session", "from-bvh", bvh, "--out", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result r = run_cli(args);
    EXPECT_EQ(r.code, 1) << c.fragment;
    EXPECT_NE(r.err.find("dynzone: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.fragment;
    EXPECT_FALSE(fs::exists(out + ".partial")) << c.fragment;
  }
}

TEST_F(SessionCli, FromBvhRemovesItsPartialFileWhenWritingFails) {
  // /dev/full accepts the open and fails the writes: the partial file is a symlink to it.
  const std::string out = path("full.lcmlog");
  fs::create_symlink("/dev/full", out + ".partial");
  const Result r = run_cli({"session", "from-bvh", kWalk, "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(out + ".partial: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(fs::symlink_status(out + ".partial")));
  EXPECT_FALSE(fs::exists(out));
}

std::vector<std::uint8_t> one_list(std::int64_t utime_us) { return perception::encode_skeleton_list(test::one_valid_list(utime_us)); }

// Issue #15: session info exited 0 on logs replay refuses.
TEST_F(SessionCli, InfoRefusesWhatReplayRefuses) {
  const auto write_log = [&](const std::string& name, const std::vector<std::int64_t>& times, const std::string& channel) {
    std::vector<std::uint8_t> log;
    for (std::size_t i = 0; i < times.size(); ++i)
      perception::append_log_event(log, static_cast<std::int64_t>(i), times[i], channel,
                                   one_list(1'000'000 + static_cast<std::int64_t>(i)));
    std::ofstream(path(name), std::ios::binary).write(reinterpret_cast<const char*>(log.data()), static_cast<std::streamsize>(log.size()));
    return path(name);
  };
  const std::string ok = write_log("ok.lcmlog", {1'000'000, 1'033'333, 1'066'666}, "HUMAN_SKELETONS");
  EXPECT_EQ(run_cli({"session", "info", ok}).code, 0);
  const struct {
    std::string file;
    std::string fragment;
  } cases[] = {
      {write_log("back.lcmlog", {1'000'000, 2'000'000, 1'500'000}, "HUMAN_SKELETONS"), "skeleton list 2: log time goes back by 0.500000 s"},
      {write_log("min.lcmlog", {INT64_MIN, 1'000'000}, "HUMAN_SKELETONS"),
       "skeleton list 0 has log time -9223372036854775808 us, outside [0, "},
      {write_log("empty.lcmlog", {}, "HUMAN_SKELETONS"), "no valid skeleton list on channel HUMAN_SKELETONS (the file is empty)"},
      {write_log("other.lcmlog", {1'000'000}, "OTHER"), "no valid skeleton list on channel HUMAN_SKELETONS"},
  };
  for (const auto& c : cases) {
    const Result r = run_cli({"session", "info", c.file});
    EXPECT_EQ(r.code, 1) << c.file;
    EXPECT_NE(r.err.find("dynzone: error: " + c.file + ": replay would refuse this session: " + c.fragment), std::string::npos) << r.err;
  }
  // Channel names are printed with NUL and 0xff escaped.
  const std::string odd = write_log("odd.lcmlog", {1'000'000}, std::string("HUMAN_SKELETONS\0\xff", 17));
  const Result r = run_cli({"session", "info", odd});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("HUMAN_SKELETONS\\x00\\xff"), std::string::npos) << r.out;
}

TEST_F(SessionCli, ADeviceOrADirectoryAsASessionIsNamed) {
  Result r = run_cli({"session", "info", "/dev/zero"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dynzone: error: /dev/zero: is not a regular file"), std::string::npos) << r.err;
  r = run_cli({"session", "info", dir_.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dynzone: error: " + dir_.string() + ": is a directory, not a log file"), std::string::npos) << r.err;
  r = run_cli({"session", "from-bvh", "/dev/zero", "--out", path("x.lcmlog")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/dev/zero: is not a regular file"), std::string::npos) << r.err;
}

TEST_F(SessionCli, ShippedSessionsAreReproducible) {
  // The commands of data/sessions/README.md regenerate the shipped files byte for byte.
  const std::string data = DYNZONE_DATA_DIR;
  const std::vector<std::vector<std::string>> commands = {
      {"scaled_131_01.bvh", "3.0,0.9,3.14159265", "walk_131_01.lcmlog"},
      {"scaled_131_02.bvh", "2.5,0.7,3.14159265", "walk_131_02.lcmlog"},
      {"scaled_131_01.bvh", "3.0,0.9,3.14159265", "walk_131_01_tracker.lcmlog", "--latency-ms", "60", "--noise-m", "0.01", "--seed", "1"}};
  for (const auto& c : commands) {
    std::vector<std::string> args = {"session", "from-bvh", data + "/third_party/mocap/cmu-131/" + c[0], "--place", c[1],
                                     "--out",   path(c[2])};
    args.insert(args.end(), c.begin() + 3, c.end());
    ASSERT_EQ(run_cli(args).code, 0) << c[2];
    EXPECT_EQ(perception::read_file_bytes(path(c[2])), perception::read_file_bytes(data + "/sessions/" + c[2])) << c[2];
    const Result info = run_cli({"session", "info", data + "/sessions/" + c[2]});
    EXPECT_EQ(info.code, 0) << info.err;
  }
}

}  // namespace
}  // namespace dynzone::app
