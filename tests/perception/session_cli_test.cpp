// `dynzone session from-bvh` and `dynzone session info` (app/cmd_session.cpp), driven in-process
// through app::run on the real CMU walk and on bad input.
#include "app/cli.hpp"
#include "tests/support/cli.hpp"
#include "perception/event_log.hpp"
#include "perception/skeleton_session.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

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
    dir_ = fs::temp_directory_path() / ("dynzone_session_cli_" + std::to_string(::getpid()) + "_" +
                                        testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

const std::string kWalk = std::string(DYNZONE_SHARED_DATA_DIR) + "/mocap/cmu-131/scaled_131_02.bvh";

TEST_F(SessionCli, FromBvhWritesASessionThatInfoReads) {
  const std::string out = path("walk.lcmlog");
  Result r = run_cli({"session", "from-bvh", kWalk, "--place", "2.5,0.3,3.14159265", "--rate", "30", "--latency-ms", "50",
                      "--noise-m", "0.005", "--out", out});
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
  EXPECT_NE(r.err.find("short.bvh:1435: 'Frames: 1249' (line 186) but the motion data ends after 1248 frames"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(path("x.lcmlog")));
}

TEST_F(SessionCli, InfoReportsACorruptLog) {
  const std::string out = path("walk.lcmlog");
  ASSERT_EQ(run_cli({"session", "from-bvh", kWalk, "--out", out}).code, 0);
  std::vector<std::uint8_t> bytes = perception::read_file_bytes(out);
  bytes[0] = 0;              // bad sync word on the first event
  bytes.resize(bytes.size() - 7);  // and a truncated last event
  const std::string bad = path("bad.lcmlog");
  std::ofstream(bad, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const Result r = run_cli({"session", "info", bad});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("310 valid lists"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 corrupt regions"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truncated at the end"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("bad.lcmlog: the session has problems; first: bad sync word 0x00a1da01 at byte 0"), std::string::npos)
      << r.err;
}

TEST_F(SessionCli, ShippedSessionsAreReproducible) {
  // The commands of data/sessions/README.md regenerate the shipped files byte for byte.
  const std::string data = DYNZONE_DATA_DIR;
  const std::vector<std::vector<std::string>> commands = {
      {"scaled_131_01.bvh", "3.0,0.9,3.14159265", "walk_131_01.lcmlog"},
      {"scaled_131_02.bvh", "2.5,0.7,3.14159265", "walk_131_02.lcmlog"},
      {"scaled_131_01.bvh", "3.0,0.9,3.14159265", "walk_131_01_tracker.lcmlog", "--latency-ms", "60", "--noise-m", "0.01",
       "--seed", "1"}};
  for (const auto& c : commands) {
    std::vector<std::string> args = {"session", "from-bvh", data + "/mocap/cmu-131/" + c[0], "--place", c[1], "--out",
                                     path(c[2])};
    args.insert(args.end(), c.begin() + 3, c.end());
    ASSERT_EQ(run_cli(args).code, 0) << c[2];
    EXPECT_EQ(perception::read_file_bytes(path(c[2])), perception::read_file_bytes(data + "/sessions/" + c[2])) << c[2];
    const Result info = run_cli({"session", "info", data + "/sessions/" + c[2]});
    EXPECT_EQ(info.code, 0) << info.err;
  }
}

}  // namespace
}  // namespace dynzone::app
