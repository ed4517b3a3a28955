#pragma once
// --video and --stream-images for `sim`, `replay` and `live`: the overlay renderer
// (render/overlay_sink.hpp) fed with the session's cycles through a virtual camera (the
// demo camera, docs/rendering.md) or, with a calibration, the calibrated camera.
//
// On a simulated clock (sim, replay) the video is rendered after the session from its recorded
// cycles, every frame (deterministic). In real time (replay --realtime, live) the sink renders
// off the session thread while it runs and drops frames rather than slowing the session. Either
// way a video or stream that cannot be opened does not end the session: the reason is printed
// as "dynzone: event: video disabled: <reason>" and kept in the session's events.json.

#include "render/overlay_sink.hpp"
#include "robot/model.hpp"
#include "session/session.hpp"

#include <memory>
#include <optional>
#include <string>

namespace dynzone::app {

struct SessionVideoOptions {
  bool video = false;      ///< Write DIR/session.mp4.
  std::string stream_url;  ///< Publish JPEG bot_core.image_t on OVERLAY_IMAGE here; empty: no stream.
  double stream_rate_hz = 10.0;
  int width_px = 640, height_px = 480;
  double fps = 30.0;

  [[nodiscard]] bool any() const { return video || !stream_url.empty(); }
};

/// The scene of one supervisor cycle: robot capsules at `q_rad`, the zones and the human.
render::RenderScene cycle_scene(const robot::Model& model, const session::CycleSample& cycle, const robot::Vector7d& q_rad,
                                const std::string& approach);

class SessionVideo {
 public:
  /// Opens the outputs; the reasons for disabled ones are in notes().
  SessionVideo(const robot::Model& model, const SessionVideoOptions& options, const std::string& out_dir, bool drop_frames,
               const std::string& approach);

  /// Real time: offer the cycle (never blocks).
  void offer(const session::SessionObserver::Cycle& cycle);
  /// After the fact: render the whole recorded session, and a still of its closest approach
  /// (OUT/closest.png) when the session saw a person.
  void render_recorded(const session::TimeSeries& series);
  /// Finishes the outputs; returns the lines to print about them.
  std::string finish();

  /// "video disabled: ..." notes, to record as events.
  [[nodiscard]] const std::vector<std::string>& notes() const { return notes_; }
  [[nodiscard]] std::string video_path() const { return video_path_; }

 private:
  const robot::Model& model_;
  std::string approach_;
  std::string out_dir_;
  render::CameraModel camera_;
  std::string video_path_;
  std::string snapshot_path_;
  std::unique_ptr<render::OverlaySink> sink_;
  render::RenderScene scene_;
  session::CycleSample sample_;
  std::vector<std::string> notes_;
};

}  // namespace dynzone::app
