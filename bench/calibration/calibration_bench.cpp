// Calibration timings: AprilTag detection at 640x480 and 1280x720 (decimate 1 and 2, 1 and 2
// threads) on a rendered noisy board and on a real photo, single-tag pose by the library vs IPPE,
// and the whole hand-eye solve.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <string>

#include "bench/support/latency.hpp"
#include "calibration/extrinsics.hpp"
#include "calibration/pose_estimation.hpp"
#include "calibration/tag_detector.hpp"
#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::calibration {
namespace {

// A 2x2 board of 0.07 m tags at 1 m, tilted: the flange board of the hand-eye scene. The rendered
// sensor noise (3 grey levels on flat areas) makes the thresholding find many small segments, so
// this is a slow case for the detector; BM_DetectPhoto has natural content.
GrayImage scene_image(const CameraIntrinsics& camera) {
  const TagBoard board = TagBoard::grid("tag36h11", 2, 2, 0.07, 0.014, 0);
  Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
  X_CameraBoard.linear() = testing::rpy_deg(20.0, -25.0, 10.0);
  X_CameraBoard.translation() = Eigen::Vector3d(0.05, -0.02, 1.0);
  return testing::render_board_view(board, camera, X_CameraBoard, {}, 1);
}

void BM_Clock(benchmark::State& state) {
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([] {});
}
BENCHMARK(BM_Clock);

// Args: width (640 or 1280), decimate, threads.
void BM_Detect(benchmark::State& state) {
  const CameraIntrinsics camera = state.range(0) == 640 ? testing::vga_camera() : testing::hd_camera();
  const GrayImage image = scene_image(camera);
  TagDetectorParams params;
  params.decimate = static_cast<double>(state.range(1));
  params.threads = static_cast<int>(state.range(2));
  const TagDetector detector(params);
  if (detector.detect(image).size() != 4) state.SkipWithError("the 4 board tags were not all detected");
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([&] { benchmark::DoNotOptimize(detector.detect(image)); });
  state.SetLabel(std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px));
}
BENCHMARK(BM_Detect)
    ->ArgNames({"width", "decimate", "threads"})
    ->Args({640, 2, 2})
    ->Args({640, 2, 1})
    ->Args({640, 1, 1})
    ->Args({1280, 2, 2})
    ->Args({1280, 2, 1})
    ->Args({1280, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The real 799x533 photo with 12 tags (upstream's test image), resized to the benchmark sizes:
// natural image content. Args: width (640, 799 = as taken, 1280), decimate, threads.
GrayImage nasa_photo(int width) {
  const GrayImage photo = load_gray_image(std::string(DYNZONE_THIRD_PARTY_DIR) + "/apriltag/nasa-swarmathon/33369213973_9d9bb4cc96_c.jpg");
  if (width == photo.width_px) return photo;
  const cv::Size size = width == 640 ? cv::Size(640, 480) : cv::Size(1280, 720);
  cv::Mat resized;
  cv::resize(cv::Mat(photo.height_px, photo.width_px, CV_8UC1, const_cast<std::uint8_t*>(photo.pixels.data())), resized, size, 0, 0,
             cv::INTER_LINEAR);
  GrayImage out(resized.cols, resized.rows);
  for (int row = 0; row < resized.rows; ++row) std::copy_n(resized.ptr<std::uint8_t>(row), resized.cols, &out.at(0, row));
  return out;
}

void BM_DetectPhoto(benchmark::State& state) {
  const GrayImage image = nasa_photo(static_cast<int>(state.range(0)));
  TagDetectorParams params;
  params.decimate = static_cast<double>(state.range(1));
  params.threads = static_cast<int>(state.range(2));
  const TagDetector detector(params);
  bench::LatencyRecorder latency(state);
  std::size_t found = 0;
  for (auto _ : state) latency.time([&] { found = detector.detect(image).size(); });
  state.SetLabel(std::to_string(image.width_px) + "x" + std::to_string(image.height_px) + ", " + std::to_string(found) + " tags");
}
BENCHMARK(BM_DetectPhoto)
    ->ArgNames({"width", "decimate", "threads"})
    ->Args({640, 2, 2})
    ->Args({640, 2, 1})
    ->Args({799, 2, 1})
    ->Args({1280, 2, 2})
    ->Args({1280, 2, 1})
    ->Args({1280, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_TagPose(benchmark::State& state) {
  const CameraIntrinsics camera = testing::hd_camera();
  TagDetectorParams params;
  params.decimate = 1.0;
  const TagDetection detection = TagDetector(params).detect(scene_image(camera)).front();
  const auto method = static_cast<TagPoseMethod>(state.range(0));
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([&] { benchmark::DoNotOptimize(estimate_tag_pose(detection, camera, 0.07, method)); });
  state.SetLabel(to_string(method));
}
BENCHMARK(BM_TagPose)
    ->ArgNames({"method"})
    ->Arg(static_cast<int>(TagPoseMethod::kAprilTag))
    ->Arg(static_cast<int>(TagPoseMethod::kIppe))
    ->Unit(benchmark::kMicrosecond);

// 15 views: board poses, the five closed forms, five refinements, the jackknife.
void BM_HandEyeSolve(benchmark::State& state) {
  const testing::HandEyeScene scene = testing::make_hand_eye_scene(15, 2024, true);
  TagDetectorParams params;
  params.decimate = 1.0;
  const TagDetector detector(params);
  std::vector<ExtrinsicsView> views;
  for (std::size_t i = 0; i < scene.images.size(); ++i) {
    views.push_back({"v", observe_tag_board(scene.board, detector.detect(scene.images[i])), scene.X_BaseFlange_measured[i]});
  }
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([&] { benchmark::DoNotOptimize(calibrate_eye_to_hand(views, scene.camera, HandEyeParams{})); });
}
BENCHMARK(BM_HandEyeSolve)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dynzone::calibration

BENCHMARK_MAIN();
