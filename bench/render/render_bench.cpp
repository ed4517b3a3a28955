// Overlay rendering benchmarks: frames per second of the OSMesa renderer on one core at 640x480
// and 1280x720 (colour, colour through a distorted lens, colour over a camera frame, depth +
// labels) and the cost of encoding a frame to MP4, on the demo scene (Panda on the Table 1 task,
// 4 capsules, 4 zones, a 6-capsule human); and the latency of OverlaySink::offer() while its
// worker renders and encodes, for a 1 kHz caller (paced) and for back-to-back calls.
//
// "One core": main() pins the process to the CPU it starts on and, unless LP_NUM_THREADS is set,
// sets LP_NUM_THREADS=0 so llvmpipe rasterises in the calling thread. Run with LP_NUM_THREADS=2
// to see what llvmpipe's worker threads add. Times are wall clock (UseRealTime). Results and
// command: bench/README.md.
#include "app/cli.hpp"
#include "render/demo_scene.hpp"
#include "render/osmesa_renderer.hpp"
#include "render/overlay_sink.hpp"
#include "render/video.hpp"
#include "app/scenario.hpp"
#include "bench/support/latency.hpp"
#include "robot/model.hpp"

#include <benchmark/benchmark.h>
#include <sched.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <chrono>
#include <memory>
#include <thread>

namespace dynzone::render {
namespace {

struct Fixture {
  robot::Model model = robot::load_model(app::default_urdf_path(), app::default_params_path());
  RenderScene scene;
  OsmesaRenderer renderer{demo_style()};
  Fixture() {
    const app::Scenario table1 = app::load_scenario(app::data_dir() + "/scenarios/table1.yaml", model);
    DemoScene demo(model, table1.waypoints_rad, table1.t_wp_s);
    for (int k = 0; k < 90; ++k) demo.advance(1.0 / 30);  // 3 s in: the human is close, arms raised
    scene = demo.scene();
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

CameraModel camera_for(const benchmark::State& state, bool distorted) {
  CameraModel camera = demo_camera(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (distorted) {  // OpenCV's sample calibration (left01..14): strong barrel distortion
    camera.k1 = -0.266;
    camera.k2 = -0.0386;
    camera.p1 = 0.00178;
    camera.p2 = -0.00028;
    camera.k3 = 0.238;
  }
  return camera;
}

void report_fps(benchmark::State& state) {
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Colour(benchmark::State& state) {
  Fixture& f = fixture();
  const CameraModel camera = camera_for(state, false);
  ImageBgr8 out;
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([&] { f.renderer.render_colour(f.scene, camera, out); });
  report_fps(state);
}

void BM_ColourDistorted(benchmark::State& state) {
  Fixture& f = fixture();
  const CameraModel camera = camera_for(state, true);
  ImageBgr8 out;
  f.renderer.render_colour(f.scene, camera, out);  // builds the remap outside the timed loop
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([&] { f.renderer.render_colour(f.scene, camera, out); });
  report_fps(state);
}

void BM_ColourOverCameraFrame(benchmark::State& state) {
  Fixture& f = fixture();
  const CameraModel camera = camera_for(state, false);
  ImageBgr8 background(camera.width_px, camera.height_px, 128);
  ImageBgr8 out;
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([&] { f.renderer.render_colour(f.scene, camera, out, &background); });
  report_fps(state);
}

void BM_DepthLabel(benchmark::State& state) {
  Fixture& f = fixture();
  const CameraModel camera = camera_for(state, false);
  ImageDepthMm depth;
  ImageLabel label;
  bench::LatencyRecorder latency(state);
  for (auto _ : state) latency.time([&] { f.renderer.render_depth_label(f.scene, camera, depth, label); });
  report_fps(state);
}

void BM_Mp4Encode(benchmark::State& state) {
  Fixture& f = fixture();
  const CameraModel camera = camera_for(state, false);
  ImageBgr8 frame;
  f.renderer.render_colour(f.scene, camera, frame);
  const std::string path = (std::filesystem::temp_directory_path() / "dynzone_render_bench.mp4").string();
  {
    Mp4Writer writer(path, VideoParams{camera.width_px, camera.height_px, 30.0, "avc1"});
    bench::LatencyRecorder latency(state);
    for (auto _ : state) latency.time([&] { writer.write(frame); });
  }
  std::filesystem::remove(path);
  report_fps(state);
}

// OverlaySink::offer() latency (p50, p99, p99.9 of the call alone) while the worker renders and
// encodes an avc1 video at 30 fps of session time; each scene is 1 ms of session time after the
// previous one. range(2) = 1: a 1 kHz caller (1 ms sleep between offers, not timed; session time
// about wall time, the live case); 0: back-to-back calls (the worst case for the shared atomic).
// Counters: the share of scenes dropped and the worker's rendered frames per second of wall time.
// Unlike the others this benchmark runs on every CPU (caller and worker are separate threads, as
// in a session); the one-core pinning of main() is restored afterwards.
void BM_SinkOffer(benchmark::State& state) {
  Fixture& f = fixture();
  cpu_set_t pinned, all;
  sched_getaffinity(0, sizeof pinned, &pinned);
  CPU_ZERO(&all);
  for (unsigned cpu = 0; cpu < std::thread::hardware_concurrency(); ++cpu) CPU_SET(cpu, &all);
  sched_setaffinity(0, sizeof all, &all);
  const bool paced = state.range(2) != 0;
  OverlaySinkParams params;
  params.camera = camera_for(state, false);
  params.style = demo_style();
  params.video_path = (std::filesystem::temp_directory_path() / "dynzone_render_bench_sink.mp4").string();
  params.video = VideoParams{params.camera.width_px, params.camera.height_px, 30.0, "avc1"};
  OverlaySinkStats stats;
  const auto start = std::chrono::steady_clock::now();
  {
    OverlaySink sink(params);
    RenderScene scene = f.scene;
    double t_s = 0.0;
    bench::LatencyRecorder latency(state);
    for (auto _ : state) {
      scene.time_s = t_s;
      t_s += 1e-3;
      latency.time([&] { benchmark::DoNotOptimize(sink.offer(scene)); });
      if (paced) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    stats = sink.finish();
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove(params.video_path);
  state.counters["dropped_pct"] = 100.0 * static_cast<double>(stats.dropped) / static_cast<double>(stats.offered);
  state.counters["rendered_fps"] = static_cast<double>(stats.rendered) / wall_s;
  sched_setaffinity(0, sizeof pinned, &pinned);
}

#define DYNZONE_RENDER_SIZES Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_Colour)->DYNZONE_RENDER_SIZES;
BENCHMARK(BM_ColourDistorted)->DYNZONE_RENDER_SIZES;
BENCHMARK(BM_ColourOverCameraFrame)->DYNZONE_RENDER_SIZES;
BENCHMARK(BM_DepthLabel)->DYNZONE_RENDER_SIZES;
BENCHMARK(BM_Mp4Encode)->DYNZONE_RENDER_SIZES;
BENCHMARK(BM_SinkOffer)
    ->ArgsProduct({{640}, {480}, {1, 0}})
    ->Args({1280, 720, 1})
    ->Iterations(3000)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
}  // namespace dynzone::render

int main(int argc, char** argv) {
  cpu_set_t one_cpu;
  CPU_ZERO(&one_cpu);
  CPU_SET(sched_getcpu(), &one_cpu);
  if (sched_setaffinity(0, sizeof one_cpu, &one_cpu) != 0) std::perror("render_bench: sched_setaffinity");
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
