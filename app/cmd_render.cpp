// `dynzone render demo`: renders the pretend demo scene (render/demo_scene.hpp) to PNG
// snapshots, a depth and a label image and a short MP4, so a person can look at the overlay
// renderer before the session runner feeds it.
#include "app/cli.hpp"
#include "render/demo_scene.hpp"
#include "render/image_io.hpp"
#include "render/osmesa_renderer.hpp"
#include "render/video.hpp"
#include "app/scenario.hpp"
#include "robot/model.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

namespace dynzone::app {
namespace {

struct DemoOptions {
  std::string out_dir;
  std::string scenario = data_dir() + "/scenarios/table1.yaml";
  double duration_s = 8.0;
  double fps = 30.0;
  int width_px = 640;
  int height_px = 480;
  int snapshots = 4;
  std::string fourcc = "avc1";
};

void run_demo(const DemoOptions& opt) {
  if (!(opt.duration_s > 0 && opt.duration_s <= 600)) throw std::runtime_error("--seconds must lie in (0, 600]");
  if (!(opt.fps > 0 && opt.fps <= 240)) throw std::runtime_error("--fps must lie in (0, 240]");
  if (opt.snapshots < 0) throw std::runtime_error("--snapshots must be >= 0");
  std::error_code error;
  std::filesystem::create_directories(opt.out_dir, error);
  if (error) throw std::runtime_error("cannot create --out directory '" + opt.out_dir + "': " + error.message());

  const robot::Model model = robot::load_model(default_urdf_path(), default_params_path());
  const Scenario scenario = load_scenario(opt.scenario, model);
  render::DemoScene demo(model, scenario.waypoints_rad, scenario.t_wp_s);
  render::CameraModel camera = render::demo_camera(opt.width_px, opt.height_px);
  camera.validate();
  render::OsmesaRenderer renderer(render::demo_style());

  const std::string video_path = opt.out_dir + "/demo.mp4";
  std::optional<render::Mp4Writer> video;
  try {
    video.emplace(video_path, render::VideoParams{opt.width_px, opt.height_px, opt.fps, opt.fourcc});
  } catch (const std::exception& e) {
    // As in a session: carry on without video and say so.
    std::fprintf(stderr, "dynzone: event: video disabled: %s\n", e.what());
  }

  const int frames = std::max(1, static_cast<int>(std::lround(opt.duration_s * opt.fps)));
  const int snapshot_every = opt.snapshots > 0 ? std::max(1, frames / opt.snapshots) : frames + 1;
  render::ImageBgr8 frame;
  double render_s = 0;
  std::printf("dynzone render demo: scenario '%s', %d frames of %dx%d at %.0f fps, renderer %s\n", scenario.name.c_str(), frames,
              opt.width_px, opt.height_px, opt.fps, renderer.gl_renderer().c_str());
  for (int k = 0; k < frames; ++k) {
    const render::RenderScene& scene = demo.advance(k == 0 ? 0.0 : 1.0 / opt.fps);
    const auto start = std::chrono::steady_clock::now();
    renderer.render_colour(scene, camera, frame);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (video) video->write(frame);
    if (k % snapshot_every == 0 && k / snapshot_every < opt.snapshots) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%05.2fs.png", scene.time_s);
      render::write_png(opt.out_dir + name, frame);
      std::printf("  %s  t = %.2f s, %s, d_min = %.3f m\n", (opt.out_dir + name).c_str(), scene.time_s, render::to_string(scene.state),
                  scene.min_distance_m);
    }
  }
  if (video) {
    video->close();
    std::printf("  %s  %d frames, codec %s\n", video_path.c_str(), video->frames_written(), opt.fourcc.c_str());
  }
  std::printf("  colour rendering: %.1f ms per frame (%.0f fps)\n", 1000 * render_s / frames, frames / render_s);

  // The last frame's scene through a depth camera at the same pose, and through a lens with strong
  // barrel distortion (OpenCV's sample calibration left01..14: k1 = -0.266, k3 = 0.238).
  render::ImageDepthMm depth_mm;
  render::ImageLabel label;
  renderer.render_depth_label(demo.scene(), camera, depth_mm, label);
  render::write_png(opt.out_dir + "/depth_mm.png", depth_mm);
  render::write_png(opt.out_dir + "/labels.png", label);
  std::printf("  %s (16-bit, mm)  %s (0 none, 1 floor, 10+ robot, 100+ human)\n", (opt.out_dir + "/depth_mm.png").c_str(),
              (opt.out_dir + "/labels.png").c_str());
  render::CameraModel distorted = camera;
  distorted.k1 = -0.266;
  distorted.k2 = -0.0386;
  distorted.p1 = 0.00178;
  distorted.p2 = -0.00028;
  distorted.k3 = 0.238;
  renderer.render_colour(demo.scene(), distorted, frame);
  render::write_png(opt.out_dir + "/distorted.png", frame);
  std::printf("  %s  the same frame through a distorted lens\n", (opt.out_dir + "/distorted.png").c_str());
}

}  // namespace

void add_render_commands(CLI::App& app) {
  CLI::App* render = app.add_subcommand("render", "Offscreen overlays of robot, human and safety zones (OSMesa)");
  render->require_subcommand(1);
  auto opt = std::make_shared<DemoOptions>();
  CLI::App* demo =
      render->add_subcommand("demo",
                             "Render PNG snapshots, a depth and label image and a short MP4 of a pretend session (Table 1 task, "
                             "a walking human, zones r_v + 0.3 m)");
  demo->add_option("--out", opt->out_dir, "output directory (created if missing)")->required();
  demo->add_option("--scenario", opt->scenario, "way-point task the robot follows")->capture_default_str();
  demo->add_option("--seconds", opt->duration_s, "length of the video [s]")->capture_default_str();
  demo->add_option("--fps", opt->fps, "frames per second")->capture_default_str();
  demo->add_option("--width", opt->width_px, "image width [px]")->capture_default_str();
  demo->add_option("--height", opt->height_px, "image height [px]")->capture_default_str();
  demo->add_option("--snapshots", opt->snapshots, "number of PNG snapshots")->capture_default_str();
  demo->add_option("--codec", opt->fourcc, "video fourcc: avc1 (H.264) or mp4v")->capture_default_str();
  demo->callback([opt] { run_demo(*opt); });
}

}  // namespace dynzone::app
