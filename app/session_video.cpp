#include "app/session_video.hpp"

#include "render/demo_scene.hpp"
#include "render/image_io.hpp"
#include "render/osmesa_renderer.hpp"
#include "robot/kinematics.hpp"

#include <cmath>
#include <cstdio>

namespace dynzone::app {
namespace {

render::SafetyState safety_state(safety::SupervisorState s) {
  switch (s) {
    case safety::SupervisorState::kStopping:
      return render::SafetyState::kStopping;
    case safety::SupervisorState::kStopped:
      return render::SafetyState::kStopped;
    default:
      return render::SafetyState::kClear;
  }
}

/// An overview from behind the robot's right (−y), high enough to see the robot, its zones and a
/// person anywhere around it (recorded sessions come from +x, the simulated human walks around).
render::CameraModel session_camera(int width_px, int height_px) {
  render::CameraModel camera = render::demo_camera(width_px, height_px);
  camera.fx_px = camera.fy_px = 0.6 * width_px;
  camera.X_BaseCamera = render::X_BaseCamera_looking_at({0.9, -3.0, 2.4}, {0.8, 0.3, 0.5});
  return camera;
}

}  // namespace

render::RenderScene cycle_scene(const robot::Model& model, const session::CycleSample& c, const robot::Vector7d& q_rad,
                                const std::string& approach) {
  render::RenderScene s;
  s.time_s = c.t_s;
  s.approach = approach;
  s.t_stop_s = c.t_stop_s;
  s.min_distance_m = c.human.count > 0 ? c.min_distance_m : std::nan("");
  s.state = safety_state(c.state);
  s.robot_capsules = robot::robot_capsules(model, robot::forward_kinematics(model, q_rad));
  for (int z = 0; z < robot::kNumCapsules; ++z) s.zone_capsules[z] = {c.zones[z].axis.a_m, c.zones[z].axis.b_m, c.zones[z].radius_m};
  s.human_capsules.assign(c.human.capsules.begin(), c.human.capsules.begin() + std::max(c.human.count, 0));
  return s;
}

SessionVideo::SessionVideo(const robot::Model& model, const SessionVideoOptions& o, const std::string& out_dir, bool drop_frames,
                           const std::string& approach)
    : model_(model), approach_(approach), out_dir_(out_dir), camera_(session_camera(o.width_px, o.height_px)) {
  render::OverlaySinkParams p;
  p.camera = camera_;
  p.style = render::demo_style();
  if (o.video) {
    video_path_ = out_dir + "/session.mp4";
    p.video_path = video_path_;
    p.video = render::VideoParams{o.width_px, o.height_px, o.fps, "avc1"};
  }
  p.lcm_url = o.stream_url;
  p.stream_rate_hz = o.stream_rate_hz;
  p.drop_frames = drop_frames;
  sink_ = std::make_unique<render::OverlaySink>(p);
  if (sink_->video_disabled_reason()) notes_.push_back("video disabled: " + *sink_->video_disabled_reason());
  if (sink_->stream_disabled_reason()) notes_.push_back("image stream disabled: " + *sink_->stream_disabled_reason());
  for (const std::string& n : notes_) std::fprintf(stderr, "dynzone: event: %s\n", n.c_str());
  scene_.human_capsules.reserve(kMaxHumanCapsules);
  scene_.approach = approach_;
}

void SessionVideo::offer(const session::SessionObserver::Cycle& c) {
  sample_.t_s = c.out.t_s;
  sample_.state = c.out.state;
  sample_.t_stop_s = c.out.t_stop_s;
  for (int z = 0; z < robot::kNumCapsules; ++z) sample_.zones[z] = c.out.zones[z].zone;
  sample_.human = c.human.input.capsules;
  sample_.min_distance_m = c.out.check.min_distance_m;
  scene_.time_s = sample_.t_s;
  scene_.t_stop_s = sample_.t_stop_s;
  scene_.min_distance_m = sample_.human.count > 0 ? sample_.min_distance_m : std::nan("");
  scene_.state = safety_state(sample_.state);
  scene_.robot_capsules = robot::robot_capsules(model_, robot::forward_kinematics(model_, c.measured.q_rad));
  for (int z = 0; z < robot::kNumCapsules; ++z)
    scene_.zone_capsules[z] = {sample_.zones[z].axis.a_m, sample_.zones[z].axis.b_m, sample_.zones[z].radius_m};
  scene_.human_capsules.assign(sample_.human.capsules.begin(), sample_.human.capsules.begin() + std::max(sample_.human.count, 0));
  sink_->offer(scene_);
}

void SessionVideo::render_recorded(const session::TimeSeries& series) {
  if (series.control.empty()) return;
  const session::CycleSample* closest = nullptr;
  const auto q_at = [&](const session::CycleSample& c) -> const robot::Vector7d& {
    return series.control[std::min(static_cast<size_t>(std::llround(c.t_s / series.dt_s)), series.control.size() - 1)].q_rad;
  };
  for (const session::CycleSample& c : series.cycles) {
    sink_->offer(cycle_scene(model_, c, q_at(c), approach_));
    if (c.human.count > 0 && (!closest || c.min_distance_m < closest->min_distance_m)) closest = &c;
  }
  if (!closest || out_dir_.empty()) return;
  // A still of the closest approach, for reports.
  try {
    render::OsmesaRenderer renderer(render::demo_style());
    render::ImageBgr8 image;
    renderer.render_colour(cycle_scene(model_, *closest, q_at(*closest), approach_), camera_, image);
    snapshot_path_ = out_dir_ + "/closest.png";
    render::write_png(snapshot_path_, image);
  } catch (const std::exception& e) {
    notes_.push_back(std::string("snapshot disabled: ") + e.what());
    snapshot_path_.clear();
  }
}

std::string SessionVideo::finish() {
  const render::OverlaySinkStats s = sink_->finish();
  char buf[400];
  std::string lines;
  if (sink_->video_enabled()) {
    std::snprintf(buf, sizeof buf, "video    %s (%lld frames; %lld scenes rendered, %lld dropped, render p50 %.1f ms)\n",
                  video_path_.c_str(), static_cast<long long>(s.video_frames), static_cast<long long>(s.rendered),
                  static_cast<long long>(s.dropped), s.render_ms_p50);
    lines += buf;
  }
  if (s.images_published > 0) {
    std::snprintf(buf, sizeof buf, "images   %lld JPEG bot_core.image_t on OVERLAY_IMAGE\n", static_cast<long long>(s.images_published));
    lines += buf;
  }
  if (!snapshot_path_.empty()) lines += "still    " + snapshot_path_ + " (the closest approach)\n";
  if (!s.first_error.empty()) lines += "video errors: " + s.first_error + "\n";
  return lines;
}

}  // namespace dynzone::app
