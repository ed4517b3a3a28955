// `dynzone render demo`, driven in-process through app::run: it writes what it says it writes,
// and a video that cannot be written is reported while the rest goes on.
#include "app/cli.hpp"
#include "tests/support/cli.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace dynzone::app {
namespace {

using Result = test::CliResult;
using test::run_cli;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(RenderCommand, DemoWritesSnapshotsDepthLabelsAndAVideo) {
  const auto dir = fresh_dir("dynzone_render_demo");
  const Result r = run_cli({"render", "demo", "--out", dir.string(), "--seconds", "0.5", "--snapshots", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  int snapshots = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().filename().string().rfind("frame_", 0) == 0) ++snapshots;
  EXPECT_EQ(snapshots, 2) << r.out;
  const cv::Mat depth = cv::imread((dir / "depth_mm.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.cols, 640);
  EXPECT_EQ(depth.rows, 480);
  EXPECT_EQ(cv::imread((dir / "labels.png").string(), cv::IMREAD_UNCHANGED).type(), CV_8UC1);
  EXPECT_EQ(cv::imread((dir / "distorted.png").string()).cols, 640);
  cv::VideoCapture video((dir / "demo.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_COUNT), 15);
}

TEST(RenderCommand, AMissingCodecDisablesTheVideoAndSaysSo) {
  const auto dir = fresh_dir("dynzone_render_demo_codec");
  const Result r = run_cli({"render", "demo", "--out", dir.string(), "--seconds", "0.2", "--codec", "ZZZZ"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("event: video disabled: cannot write video"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("codec 'ZZZZ'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "demo.mp4"));
  EXPECT_TRUE(std::filesystem::exists(dir / "depth_mm.png"));
}

TEST(RenderCommand, AnUncreatableOutputDirectoryIsAnError) {
  const Result r = run_cli({"render", "demo", "--out", "/proc/dynzone-cannot-create"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot create --out directory '/proc/dynzone-cannot-create'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dynzone::app
