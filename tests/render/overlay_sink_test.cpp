// OverlaySink: the hand-over never blocks the caller and counts what it drops; the video follows
// session time (frames = duration x fps, frame k shows the scene at k / fps, checked against
// CameraModel::project_px of the moving capsule); the LCM stream's JPEG bot_core.image_t messages,
// received by a real subscriber and decoded with decode_checked and cv::imdecode, match an
// independent rendering of the same scene and come at the configured rate; outputs that cannot
// be opened are disabled with a reason while the sink carries on; invalid params throw.
#include "render/overlay_sink.hpp"

#include "render/osmesa_renderer.hpp"
#include "bot_core/image_t.hpp"
#include "lcmtypes/checked_decode.hpp"
#include "perception/lcm_datagram.hpp"
#include "tests/support/counting_allocator.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace dynzone::render {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "dynzone_overlay_sink_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A pinhole camera 3 m in front of the plane y = 0, looking along +y at height 1 m: base x is
// image right, base z image up.
CameraModel test_camera(int width, int height) {
  CameraModel camera;
  camera.width_px = width;
  camera.height_px = height;
  camera.fx_px = camera.fy_px = 0.47 * width;
  camera.cx_px = width / 2.0;
  camera.cy_px = height / 2.0;
  camera.X_BaseCamera = X_BaseCamera_looking_at({0, -3, 1}, {0, 0, 1});
  return camera;
}

// The human's one capsule moves along base x: x(t) = -1.6 + 1.6 t [m], a vertical capsule
// 0.6 m .. 1.4 m high, radius 0.08 m.
Eigen::Vector3d human_centre(double t) { return {-1.6 + 1.6 * t, 0.0, 1.0}; }

// A scene at session time t: the moving human and, optionally, a robot arm of four capsules with
// its zones, so that JPEG has edges, translucency and text to get wrong.
RenderScene scene_at(double t, bool with_robot) {
  RenderScene scene;
  scene.time_s = t;
  scene.approach = "1 (exact)";
  scene.t_stop_s = 0.21;
  scene.min_distance_m = 0.5;
  scene.state = t < 1.0 ? SafetyState::kClear : SafetyState::kStopping;
  for (int i = 0; i < robot::kNumCapsules; ++i) {  // all of them out of sight unless with_robot
    const Eigen::Vector3d far(0, -10, 0);
    scene.robot_capsules[i] = {far, far, 0.0};
    scene.zone_capsules[i] = {far, far, 0.0};
  }
  if (with_robot) {
    const Eigen::Vector3d p[5] = {{0.6, 0.5, 0.0}, {0.6, 0.5, 0.35}, {0.6, 0.5, 0.7}, {0.9, 0.4, 0.9}, {1.1, 0.3, 0.8}};
    for (int i = 0; i < robot::kNumCapsules && i < 4; ++i) {
      scene.robot_capsules[i] = {p[i], p[i + 1], 0.07};
      scene.zone_capsules[i] = {p[i], p[i + 1], 0.25};
    }
  }
  const Eigen::Vector3d c = human_centre(t);
  scene.human_capsules.push_back({{c - Eigen::Vector3d(0, 0, 0.4), c + Eigen::Vector3d(0, 0, 0.4)}, 0.08});
  return scene;
}

RenderStyle plain_style() {
  RenderStyle style;
  style.floor_half_extent_m = 0;  // no floor grid, no text: the human is the only thing drawn
  style.show_text = false;
  return style;
}

// Mean column of the human's (blue) pixels; NaN if there are none.
double human_centroid_u(const cv::Mat& bgr) {
  double sum = 0;
  long count = 0;
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
      if (p[0] > p[2] + 30 && p[0] > p[1] + 10) {  // blue, lit or in shade; the background is (40, 34, 30)
        sum += u;
        ++count;
      }
    }
  return count > 0 ? sum / static_cast<double>(count) : std::nan("");
}

std::vector<cv::Mat> read_video(const std::string& path) {
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  std::vector<cv::Mat> frames;
  if (!capture.isOpened()) return frames;
  cv::Mat frame;
  while (capture.read(frame)) frames.push_back(frame.clone());
  return frames;
}

void expect_invalid(const OverlaySinkParams& params, const std::string& part) {
  try {
    OverlaySink sink(params);
    ADD_FAILURE() << "no error; expected std::invalid_argument containing '" << part << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

OverlaySinkParams video_params(const std::string& path, int width, int height, double fps) {
  OverlaySinkParams params;
  params.camera = test_camera(width, height);
  params.style = plain_style();
  params.video_path = path;
  params.video = VideoParams{width, height, fps, "mp4v"};
  return params;
}

TEST(OverlaySink, OfferNeverWaitsAndCountsWhatItDrops) {
  // A 1 kHz caller: one offer per millisecond of wall time. Session time runs 33x faster
  // (1/30 s per scene) so that every scene the worker takes is due for a video frame and the
  // worker renders and encodes flat out; it cannot keep up, so most scenes are dropped.
  const std::string path = temp_path("dropping.mp4");
  OverlaySinkParams params = video_params(path, 320, 240, 30.0);
  params.style = RenderStyle{};  // floor grid and text: a few ms per frame
  OverlaySink sink(params);
  ASSERT_TRUE(sink.video_enabled()) << sink.video_disabled_reason().value_or("");
  constexpr int kOffers = 1000;
  int over_1ms = 0;
  double worst_us = 0;
  std::vector<RenderScene> scenes;
  for (int i = 0; i < kOffers; ++i) scenes.push_back(scene_at(i / 30.0, true));
  for (int i = 0; i < kOffers; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool accepted = sink.offer(scenes[i]);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(accepted);
    worst_us = std::max(worst_us, us);
    if (us > 1000) ++over_1ms;
    if (i == 0) {
      // The video starts at the first scene the worker takes (t0, overlay_sink.hpp): wait until it
      // has this one. A loaded machine can leave the worker unscheduled for several offers, and
      // then the file is rightly shorter.
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
      while (sink.stats().taken == 0 && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ASSERT_EQ(sink.stats().taken, 1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const OverlaySinkStats s = sink.finish();
  std::printf("offers: %d of %d over 1 ms, worst %.1f us; taken %lld, rendered %lld, dropped %lld, render p50 %.2f ms max %.2f ms\n",
              over_1ms, kOffers, worst_us, static_cast<long long>(s.taken), static_cast<long long>(s.rendered),
              static_cast<long long>(s.dropped), s.render_ms_p50, s.render_ms_max);
  EXPECT_LE(over_1ms, kOffers / 100) << "offer() must stay well under 1 ms at p99";
  EXPECT_EQ(s.offered, kOffers);
  EXPECT_EQ(s.rejected, 0);
  EXPECT_GT(s.dropped, kOffers / 10);
  EXPECT_EQ(s.offered, s.rejected + s.dropped + s.taken);
  EXPECT_EQ(s.taken, s.rendered + s.skipped + s.render_errors);
  EXPECT_EQ(s.render_errors, 0);
  EXPECT_EQ(s.skipped, 0);  // every taken scene starts a new frame period
  // The video still spans the session from the first scene: frames at k / 30 s for every k with
  // k / 30 <= 999 / 30.
  EXPECT_EQ(s.video_frames, kOffers);
  EXPECT_EQ(static_cast<int>(read_video(path).size()), kOffers);
}

TEST(OverlaySink, BlockingModeWritesOneFramePerPeriodOfSessionTime) {
  // A simulated 1 kHz session of 2 s, video at 25 fps: 50 frames, frame k showing the scene at
  // k / 25 s, whatever the render speed.
  const std::string path = temp_path("blocking.mp4");
  constexpr double kFps = 25.0;
  constexpr int kScenes = 2000;
  OverlaySinkParams params = video_params(path, 640, 480, kFps);
  params.drop_frames = false;
  OverlaySink sink(params);
  ASSERT_TRUE(sink.video_enabled()) << sink.video_disabled_reason().value_or("");
  for (int i = 0; i < kScenes; ++i) ASSERT_TRUE(sink.offer(scene_at(i * 1e-3, false)));
  const OverlaySinkStats s = sink.finish();
  EXPECT_EQ(s.dropped, 0);
  EXPECT_EQ(s.taken, kScenes);
  EXPECT_EQ(s.rendered, 50);  // only the scenes that start a frame period are rendered
  EXPECT_EQ(s.skipped, kScenes - 50);
  EXPECT_EQ(s.video_frames, 50);

  const std::vector<cv::Mat> frames = read_video(path);
  ASSERT_EQ(frames.size(), 50u);
  double worst_px = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const double u_expected = params.camera.project_px(human_centre(static_cast<double>(k) / kFps))->x();
    const double u = human_centroid_u(frames[k]);
    ASSERT_FALSE(std::isnan(u)) << "frame " << k << " shows no human";
    worst_px = std::max(worst_px, std::abs(u - u_expected));
    // Consecutive frames are 6.4 px apart, so 2 px pins the frame to its scene.
    EXPECT_NEAR(u, u_expected, 2.0) << "frame " << k;
  }
  std::printf("frame k vs the scene at k / fps: worst centroid error %.2f px (frames 6.4 px apart)\n", worst_px);
}

TEST(OverlaySink, OfferDoesNotAllocate) {
  {  // the counter sees an allocation
    test::AllocationCounter counter;
    auto probe = std::make_unique<std::vector<int>>(10);
    counter.stop();
    ASSERT_GE(counter.allocations(), 2);
  }
  for (const bool drop_frames : {true, false}) {
    OverlaySinkParams params = video_params(temp_path("no_allocation.mp4"), 320, 240, 30.0);
    params.drop_frames = drop_frames;
    OverlaySink sink(params);
    std::vector<RenderScene> scenes;
    for (int i = 0; i < 100; ++i) {
      scenes.push_back(scene_at(i / 30.0, true));
      scenes.back().human_capsules.resize(1 + i % kMaxHumanCapsules, scenes.back().human_capsules.front());
      scenes.back().approach.assign(static_cast<size_t>(i) * 3, 'a');  // up to 297 characters: truncated
    }
    long during_offers = 0;
    for (const RenderScene& scene : scenes) {
      test::AllocationCounter counter;
      const bool accepted = sink.offer(scene);
      counter.stop();
      during_offers += counter.allocations();
      EXPECT_TRUE(accepted);
    }
    EXPECT_EQ(during_offers, 0) << (drop_frames ? "dropping" : "blocking");
    EXPECT_EQ(sink.finish().render_errors, 0);
  }
}

TEST(OverlaySink, ScenesGoingBackInTimeAreSkipped) {
  const std::string path = temp_path("back_in_time.mp4");
  OverlaySinkParams params = video_params(path, 320, 240, 1.0);
  params.drop_frames = false;
  OverlaySink sink(params);
  for (double t : {0.0, 1.0, 0.5, std::nan(""), 2.0}) ASSERT_TRUE(sink.offer(scene_at(t, false)));
  const OverlaySinkStats s = sink.finish();
  EXPECT_EQ(s.rendered, 3);
  EXPECT_EQ(s.skipped, 2);
  EXPECT_EQ(s.video_frames, 3);
}

// Raw bytes of every message on one channel; a malformed datagram (a size liblcm cannot have
// received, perception/lcm_datagram.hpp) is counted instead of read. Subscribed through liblcm's
// C API: UBSan's vptr check rejects the C++ wrapper's untyped member-function subscription
// (lcm-cpp-impl.hpp:108, LCM 1.3.1) in the sanitizer build.
struct Collector {
  std::mutex mutex;
  std::vector<std::vector<std::uint8_t>> messages;
  int malformed = 0;
  static void on_message(const lcm_recv_buf_t* buffer, const char* /*channel*/, void* self) {
    auto& collector = *static_cast<Collector*>(self);
    const auto bytes = perception::lcm_message_bytes(buffer->data, buffer->data_size);
    const std::lock_guard lock(collector.mutex);
    if (bytes)
      collector.messages.emplace_back(bytes->begin(), bytes->end());
    else
      ++collector.malformed;
  }
  lcm_subscription_t* subscribe(lcm::LCM& lcm, const std::string& channel) {
    return lcm_subscribe(lcm.getUnderlyingLCM(), channel.c_str(), &Collector::on_message, this);
  }
  size_t size() {
    const std::lock_guard lock(mutex);
    return messages.size();
  }
};

// memq:// delivers only within one lcm_t, and the sink's is private, so the stream is tested over
// UDP multicast on loopback (ttl=0), on a port of its own.
constexpr const char* kStreamUrl = "udpm://239.255.76.67:7675?ttl=0";

// Whether multicast on loopback delivers here; empty if it does, else why not.
std::string multicast_probe(lcm::LCM& subscriber, const std::string& channel) {
  if (!subscriber.good()) return std::string("cannot open ") + kStreamUrl;
  Collector probe;
  lcm_subscription_t* subscription = probe.subscribe(subscriber, channel);
  lcm::LCM publisher(kStreamUrl);
  const std::uint8_t bytes[4] = {1, 2, 3, 4};
  for (int attempt = 0; attempt < 10 && probe.size() == 0; ++attempt) {
    publisher.publish(channel, bytes, sizeof bytes);
    subscriber.handleTimeout(100);
  }
  lcm_unsubscribe(subscriber.getUnderlyingLCM(), subscription);
  return probe.size() > 0 ? "" : std::string("no multicast delivery on loopback for ") + kStreamUrl;
}

TEST(OverlaySink, StreamImagesDecodeToTheRenderedFrameAtTheConfiguredRate) {
  const std::string channel = "OVERLAY_SINK_TEST_" + std::to_string(getpid());
  lcm::LCM subscriber(kStreamUrl);
  const std::string no_multicast = multicast_probe(subscriber, channel + "_PROBE");
  if (!no_multicast.empty()) GTEST_SKIP() << no_multicast;

  Collector received;
  received.subscribe(subscriber, channel);
  std::atomic<bool> stop{false};
  std::thread receiver([&] {
    while (!stop.load()) subscriber.handleTimeout(20);
  });

  // 2 s of session time in scenes 10 ms apart, stream at 10 Hz: 20 images, at 0, 0.1, ... 1.9 s.
  OverlaySinkParams params;
  params.camera = test_camera(320, 240);
  params.lcm_url = kStreamUrl;
  params.image_channel = channel;
  params.stream_rate_hz = 10.0;
  params.drop_frames = false;
  OverlaySinkStats s;
  {
    OverlaySink sink(params);
    ASSERT_TRUE(sink.stream_enabled()) << sink.stream_disabled_reason().value_or("");
    for (int i = 0; i < 200; ++i) sink.offer(scene_at(i * 0.01, true));
    s = sink.finish();
  }
  for (int wait = 0; wait < 50 && received.size() < static_cast<size_t>(s.images_published); ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  stop = true;
  receiver.join();

  EXPECT_EQ(s.images_published, 20);
  EXPECT_EQ(s.publish_errors, 0);
  EXPECT_EQ(received.malformed, 0);
  ASSERT_NEAR(static_cast<double>(received.messages.size()), 20.0, 1.0);

  // Oracle: an independent renderer draws the scene of the message's utime (renders are
  // deterministic, Renderer.EveryFrameIsIndependent), OpenCV encodes it at the same quality and
  // decodes it: the received image must equal that bit for bit, and differ from the raw frame by
  // no more than JPEG's loss.
  OsmesaRenderer reference(params.style);
  ImageBgr8 expected;
  auto jpeg_round_trip = [&](const ImageBgr8& image) {
    const cv::Mat mat(image.height_px, image.width_px, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
    std::vector<std::uint8_t> bytes;
    cv::imencode(".jpg", mat, bytes, {cv::IMWRITE_JPEG_QUALITY, params.jpeg_quality});
    return cv::imdecode(bytes, cv::IMREAD_COLOR);
  };
  double worst_mean_abs = 0, least_other_max = 1e9;
  std::vector<std::int64_t> utimes;
  for (size_t j = 0; j < received.messages.size(); ++j) {
    bot_core::image_t image;
    const std::string error = lcmtypes::decode_checked(received.messages[j], image);
    ASSERT_EQ(error, "") << "message " << j;
    EXPECT_EQ(image.pixelformat, bot_core::image_t::PIXEL_FORMAT_MJPEG);
    EXPECT_EQ(image.width, 320);
    EXPECT_EQ(image.height, 240);
    EXPECT_EQ(image.row_stride, 3 * 320);
    EXPECT_EQ(image.size, static_cast<std::int32_t>(image.data.size()));
    EXPECT_EQ(image.nmetadata, 0);
    utimes.push_back(image.utime);
    const cv::Mat decoded = cv::imdecode(image.data, cv::IMREAD_COLOR);
    ASSERT_FALSE(decoded.empty()) << "message " << j << " is not a JPEG";
    ASSERT_EQ(decoded.cols, 320);
    ASSERT_EQ(decoded.rows, 240);

    const double t = static_cast<double>(image.utime) * 1e-6;
    reference.render_colour(scene_at(t, true), params.camera, expected);
    const cv::Mat expected_mat(expected.height_px, expected.width_px, CV_8UC3, expected.data.data());
    const double mean_abs = cv::norm(decoded, expected_mat, cv::NORM_L1) / static_cast<double>(decoded.total() * 3);
    worst_mean_abs = std::max(worst_mean_abs, mean_abs);
    EXPECT_LT(mean_abs, 4.0) << "message " << j << " (t = " << t << " s): mean abs difference to the frame";
    EXPECT_EQ(cv::norm(decoded, jpeg_round_trip(expected), cv::NORM_INF), 0.0) << "message " << j << " (t = " << t << " s)";
    // The check tells scenes apart: the scene 0.1 s later (the human 5 px to the right) differs.
    reference.render_colour(scene_at(t + 0.1, true), params.camera, expected);
    least_other_max = std::min(least_other_max, cv::norm(decoded, jpeg_round_trip(expected), cv::NORM_INF));
  }
  std::printf(
      "stream: %zu images; JPEG (quality %d) vs the rendered frame: worst mean abs diff %.2f of 255; "
      "vs the next scene's JPEG: max diff >= %.0f\n",
      received.messages.size(), params.jpeg_quality, worst_mean_abs, least_other_max);
  EXPECT_GT(least_other_max, 50.0);
  // The images are the 10 Hz ticks of session time, in order: utime = j * 0.1 s.
  for (size_t j = 0; j < utimes.size(); ++j) EXPECT_EQ(utimes[j] % 100000, 0) << "utime " << utimes[j];
  EXPECT_TRUE(std::is_sorted(utimes.begin(), utimes.end()));
}

TEST(OverlaySink, AnUnwritableVideoPathDisablesTheVideoAndTheSinkCarriesOn) {
  const std::string path = "/nonexistent_dynzone_dir/run.mp4";
  OverlaySink sink(video_params(path, 320, 240, 30.0));
  ASSERT_TRUE(sink.video_disabled_reason().has_value());
  EXPECT_NE(sink.video_disabled_reason()->find(path), std::string::npos) << *sink.video_disabled_reason();
  EXPECT_FALSE(sink.video_enabled());
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(sink.offer(scene_at(i / 30.0, false)));
  const OverlaySinkStats s = sink.finish();
  EXPECT_EQ(s.offered, 10);
  EXPECT_EQ(s.video_frames, 0);
  EXPECT_EQ(s.rendered, 0);  // nothing to render for
}

TEST(OverlaySink, AMissingCodecDisablesTheVideoAndLeavesNoFile) {
  const std::string path = temp_path("no_codec.mp4");
  OverlaySinkParams params = video_params(path, 320, 240, 30.0);
  params.video.fourcc = "zzzz";
  OverlaySink sink(params);
  ASSERT_TRUE(sink.video_disabled_reason().has_value());
  EXPECT_NE(sink.video_disabled_reason()->find("zzzz"), std::string::npos) << *sink.video_disabled_reason();
  EXPECT_NE(sink.video_disabled_reason()->find(path), std::string::npos) << *sink.video_disabled_reason();
  EXPECT_TRUE(sink.offer(scene_at(0, false)));
  sink.finish();
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(OverlaySink, ABadLcmUrlDisablesTheStreamAndTheVideoCarriesOn) {
  const std::string path = temp_path("bad_lcm.mp4");
  OverlaySinkParams params = video_params(path, 320, 240, 10.0);
  params.lcm_url = "bogus://nowhere";
  params.drop_frames = false;
  OverlaySink sink(params);
  ASSERT_TRUE(sink.stream_disabled_reason().has_value());
  EXPECT_NE(sink.stream_disabled_reason()->find("bogus://nowhere"), std::string::npos) << *sink.stream_disabled_reason();
  EXPECT_FALSE(sink.stream_enabled());
  EXPECT_TRUE(sink.video_enabled());
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(sink.offer(scene_at(i * 0.1, false)));
  const OverlaySinkStats s = sink.finish();
  EXPECT_EQ(s.video_frames, 10);
  EXPECT_EQ(s.images_published, 0);
  EXPECT_EQ(static_cast<int>(read_video(path).size()), 10);
}

TEST(OverlaySink, InvalidParamsThrowNamingTheField) {
  const OverlaySinkParams good = video_params(temp_path("never.mp4"), 320, 240, 30.0);
  OverlaySinkParams p = good;
  p.camera.fx_px = 0;
  expect_invalid(p, "fx_px");
  p = good;
  p.camera.fy_px = -300;
  expect_invalid(p, "fy_px");
  p = good;
  p.video.width_px = 640;
  expect_invalid(p, "video.width_px = 640 must equal camera.width_px = 320");
  p = good;
  p.video.fps = 0;
  expect_invalid(p, "fps");
  p = good;
  p.lcm_url = "udpm://239.255.76.67:7675?ttl=0";
  p.stream_rate_hz = 0;
  expect_invalid(p, "stream_rate_hz = 0");
  p.stream_rate_hz = 10;
  p.jpeg_quality = 101;
  expect_invalid(p, "jpeg_quality = 101");
  p.jpeg_quality = 85;
  p.image_channel = "";
  expect_invalid(p, "image_channel");
  p = good;
  p.style.grid_spacing_m = 0;
  expect_invalid(p, "grid_spacing_m");
}

TEST(OverlaySink, RejectsTooManyHumanCapsulesAndOffersAfterFinish) {
  OverlaySinkParams params;
  params.camera = test_camera(320, 240);
  OverlaySink sink(params);
  RenderScene crowd = scene_at(0, false);
  crowd.human_capsules.resize(kMaxHumanCapsules + 1, crowd.human_capsules.front());
  EXPECT_FALSE(sink.offer(crowd));
  crowd.human_capsules.resize(kMaxHumanCapsules);
  EXPECT_TRUE(sink.offer(crowd));
  sink.finish();
  EXPECT_FALSE(sink.offer(scene_at(1, false)));
  const OverlaySinkStats s = sink.finish();  // idempotent
  EXPECT_EQ(s.offered, 3);
  EXPECT_EQ(s.rejected, 2);
  EXPECT_EQ(s.taken, 1);
}

}  // namespace
}  // namespace dynzone::render
