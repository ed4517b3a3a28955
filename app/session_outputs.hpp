#pragma once
// Every file a session writes, owned by one object from before its first cycle to after its
// last, for `sim`, `replay` and `live` alike (docs/sessions.md "Outputs"):
//   DIR/metrics.json, DIR/events.json   the session's metrics and events;
//   DIR/cycles.csv, DIR/control.csv     the series: streamed by a session::SeriesRecorder while a
//                                       real-time session runs (bounded memory), written from
//                                       memory after a session on the simulated clock;
//   DIR/fig7.png, DIR/fig8.png          the session's figures (sim/plots.hpp), unless --no-plots;
//   DIR/session.mp4, DIR/closest.png    with --video; the JPEG stream with --stream-images
//                                       (SessionVideo: rendered live in real time, from the
//                                       series after a simulated session).
// The folder is checked first, so a session never runs for nothing, and nothing in it is touched
// until start(), right before the session's first cycle: a session that cannot start (no robot
// on the bus, say) leaves an earlier session's files as they were. After the session, every file
// is attempted whatever happened to the others; what was lost (series rows the disk could not
// take, a video that could not be opened) becomes an event in events.json.

#include "app/session_video.hpp"
#include "robot/model.hpp"
#include "session/metrics.hpp"
#include "session/series_files.hpp"
#include "session/session.hpp"

#include <memory>
#include <string>

namespace dynzone::app {

struct SessionOutputPlan {
  std::string dir;
  bool realtime = false;                            ///< Stream the series and render the video while the session runs.
  bool plots = true;                                ///< fig7.png and fig8.png.
  SessionVideoOptions video;                        ///< --video, --stream-images.
  std::string approach_label;                       ///< For the video's caption: "1 (exact)".
  double r_ws_m = session::MetricsParams{}.r_ws_m;  ///< The workspace radius drawn in fig8.
};

/// What finish() wrote, for the summary a recipe prints.
struct SessionOutputReport {
  bool plots_written = false;
  std::string video_lines;  ///< Lines about the video and stream outputs, to print.
  /// Empty, or why a file that must exist (metrics, events, series) could not be written, naming
  /// each; the caller prints its summary and then fails (exit 1).
  std::string error;
};

/// Also the session's observer of the series and the live video: give it to
/// session::SessionOptions::observers, with keep_series = !streams_series().
class SessionOutputs final : public session::SessionObserver {
 public:
  /// Creates and checks the folder (throws std::runtime_error naming it); writes nothing in it.
  SessionOutputs(const robot::Model& model, SessionOutputPlan plan);
  ~SessionOutputs() override;
  SessionOutputs(const SessionOutputs&) = delete;
  SessionOutputs& operator=(const SessionOutputs&) = delete;

  /// Right before the session: in real time opens the series recorder (cycles.csv, control.csv)
  /// and the live video; nothing on the simulated clock. Throws std::runtime_error naming a file
  /// that cannot be opened.
  void start();
  /// True once start() has opened the recorder (real time): the series goes to disk as the
  /// session runs, and is not kept.
  [[nodiscard]] bool streams_series() const { return recorder_ != nullptr; }
  /// In real time: the cycle to the recorder and the live video (neither blocks), the sample to
  /// the recorder. Nothing on the simulated clock: the series is kept and written by finish().
  void on_cycle(const Cycle& cycle) override;
  void on_sample(const session::ControlSample& sample) override;

  /// After the session: finishes the recorder (rows it lost become an event), renders the video
  /// of a simulated session or finishes the live one ("video disabled" notes become events),
  /// then writes metrics.json, events.json, the series unless streamed, and the figures.
  SessionOutputReport finish(session::SessionResult& result, const session::RunInfo& info);

 private:
  const robot::Model& model_;
  SessionOutputPlan plan_;
  std::unique_ptr<session::SeriesRecorder> recorder_;
  std::unique_ptr<SessionVideo> live_video_;
};

}  // namespace dynzone::app
