// MP4 and PNG writers: what they write reads back (OpenCV's decoders as the oracle), and every bad
// input is a clear error naming the file or the field.
#include "render/image_io.hpp"
#include "render/video.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace dynzone::render {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "dynzone_render_video_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A frame whose colour ramps with the frame index, over a horizontal gradient.
ImageBgr8 test_frame(int k, int width, int height) {
  ImageBgr8 frame(width, height);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      frame.at(u, v, 0) = static_cast<std::uint8_t>(20 + 10 * k);
      frame.at(u, v, 1) = static_cast<std::uint8_t>(255 * u / width);
      frame.at(u, v, 2) = static_cast<std::uint8_t>(200 - 5 * k);
    }
  return frame;
}

void expect_message(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << part << "'";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

class Mp4Codec : public ::testing::TestWithParam<const char*> {};

TEST_P(Mp4Codec, WritesAVideoThatReadsBack) {
  const std::string path = temp_path(std::string("frames_") + GetParam() + ".mp4");
  constexpr int kFrames = 15, kWidth = 320, kHeight = 240;
  {
    Mp4Writer writer(path, VideoParams{kWidth, kHeight, 30.0, GetParam()});
    for (int k = 0; k < kFrames; ++k) writer.write(test_frame(k, kWidth, kHeight));
    EXPECT_EQ(writer.frames_written(), kFrames);
  }
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened()) << path;
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_WIDTH), kWidth);
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_HEIGHT), kHeight);
  int frames = 0;
  double worst_mean_error = 0;
  for (cv::Mat decoded; capture.read(decoded); ++frames) {
    const ImageBgr8 expected = test_frame(frames, kWidth, kHeight);
    const cv::Mat expected_mat(kHeight, kWidth, CV_8UC3, const_cast<std::uint8_t*>(expected.data.data()));
    worst_mean_error = std::max(worst_mean_error, cv::norm(decoded, expected_mat, cv::NORM_L1) / decoded.total() / 3);
  }
  EXPECT_EQ(frames, kFrames);
  EXPECT_LT(worst_mean_error, 4.0);  // lossy, but the right frames in the right order
  std::printf("%s: %d frames read back, worst mean error %.2f grey levels\n", GetParam(), frames, worst_mean_error);
}

INSTANTIATE_TEST_SUITE_P(Debian12, Mp4Codec, ::testing::Values("avc1", "mp4v"));

TEST(Mp4Writer, UnwritablePathIsAClearError) {
  expect_message([] { Mp4Writer("/nonexistent-dynzone-dir/run.mp4", VideoParams{}); },
                 "cannot write video '/nonexistent-dynzone-dir/run.mp4': No such file or directory");
  expect_message([] { Mp4Writer(temp_path("run.avi"), VideoParams{}); }, "must end in .mp4");
}

TEST(Mp4Writer, MissingCodecIsAClearErrorAndLeavesNoFile) {
  const std::string path = temp_path("no_codec.mp4");
  VideoParams params;
  params.fourcc = "ZZZZ";
  expect_message([&] { Mp4Writer(path, params); }, "codec 'ZZZZ' is not available");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Mp4Writer, BadParametersNameTheField) {
  const std::string path = temp_path("bad.mp4");
  expect_message([&] { Mp4Writer(path, VideoParams{640, 480, 0.0, "avc1"}); }, "fps = 0");
  expect_message([&] { Mp4Writer(path, VideoParams{641, 480, 30.0, "avc1"}); }, "width_px = 641");
  expect_message([&] { Mp4Writer(path, VideoParams{640, 0, 30.0, "avc1"}); }, "height_px = 0");
  expect_message([&] { Mp4Writer(path, VideoParams{640, 480, 30.0, "h264x"}); }, "fourcc = 'h264x'");
  Mp4Writer writer(path, VideoParams{64, 48, 30.0, "mp4v"});
  expect_message([&] { writer.write(ImageBgr8(32, 48)); }, "frame is 32x48, the video is 64x48");
  writer.close();
  EXPECT_THROW(writer.write(ImageBgr8(64, 48)), std::logic_error);
}

TEST(Png, ColourDepthAndLabelsReadBackBitForBit) {
  ImageBgr8 colour = test_frame(3, 64, 48);
  ImageDepthMm depth(64, 48);
  ImageLabel label(64, 48);
  for (size_t i = 0; i < depth.data.size(); ++i) {
    depth.data[i] = static_cast<std::uint16_t>(i * 37 % 65536);
    label.data[i] = static_cast<std::uint8_t>(i % 7 == 0 ? 0 : 100 + i % 5);
  }
  write_png(temp_path("colour.png"), colour);
  write_png(temp_path("depth.png"), depth);
  write_png(temp_path("label.png"), label);
  const cv::Mat c = cv::imread(temp_path("colour.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat d = cv::imread(temp_path("depth.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat l = cv::imread(temp_path("label.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(c.type(), CV_8UC3);
  ASSERT_EQ(d.type(), CV_16UC1);
  ASSERT_EQ(l.type(), CV_8UC1);
  EXPECT_EQ(std::memcmp(c.data, colour.data.data(), colour.data.size()), 0);
  EXPECT_EQ(std::memcmp(d.data, depth.data.data(), depth.data.size() * 2), 0);
  EXPECT_EQ(std::memcmp(l.data, label.data.data(), label.data.size()), 0);
  expect_message([&] { write_png("/nonexistent-dynzone-dir/a.png", colour); },
                 "cannot write PNG '/nonexistent-dynzone-dir/a.png': No such file or directory");
  expect_message([&] { write_png(temp_path("empty.png"), ImageBgr8{}); }, "the image is empty");
}

}  // namespace
}  // namespace dynzone::render
