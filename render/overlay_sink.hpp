#pragma once
// Renders a session's RenderScene snapshots off the caller's thread, into an MP4 video and/or a
// live LCM stream of JPEG bot_core.image_t messages. The caller is the session loop (`sim`,
// `replay`, `live`), which hands over one snapshot per supervisor cycle and must never wait on
// rendering.
//
// Threads. The constructor starts one worker thread that owns the OsmesaRenderer (its OSMesa
// context is created, made current, used and destroyed on that thread only), encodes the video and
// publishes the images. The caller hands scenes over through a mailbox of three preallocated
// slots (a triple buffer: the caller writes one, the worker reads one, the third is the newest
// complete scene in between), exchanged by one atomic; no lock is shared with the worker.
//  - drop_frames = true (live, real time): offer() copies the scene and returns; if the worker has
//    not taken the previous scene yet, that scene is replaced and counted as dropped. offer() never
//    waits, never allocates, never throws and does no I/O.
//  - drop_frames = false (sim / replay on a simulated clock, after the fact): offer() waits until
//    the worker has taken the previous scene, so every scene reaches the worker and the output
//    depends only on the scenes, not on timing. It may block for one frame's render and encode.
// offer() and finish() are called from one thread (the session's); stats() from any thread.
//
// Timing. Outputs follow session time (RenderScene::time_s), not wall time. Let t0 be the time of
// the first scene the worker takes.
//  - Video, fixed rate F = video.fps: frame k (k = 0, 1, ...) is due at T_k = t0 + k / F and shows
//    the first scene taken with time_s >= T_k. A taken scene at time t is rendered if some frame is
//    due (T_next <= t) and is then written once for every due frame T_next .. T_m <= t: when
//    scenes come slower than F (or were dropped) the frame is repeated, when they come faster the
//    scenes in between are not rendered at all. The file therefore has
//    floor((t_last - t0) F) + 1 frames, t_last the last scene's time: its duration at F fps is
//    the session's duration, whatever the render speed.
//  - Stream, at most stream_rate_hz: image j is due at S_j = t0 + j / stream_rate_hz; a taken scene
//    at time t >= S_next is published (once) and the next due tick becomes the first S_j > t. Ticks
//    that no scene reached are skipped, not made up.
//  - Scenes whose time_s is not finite or goes backwards are taken but produce no output.
//  A scene is rendered at most once and only when the video or the stream needs it.
//
// Stream message: bot_core.image_t (lcmtypes/bot_core_image_t.lcm, libbot's layout) with
// pixelformat PIXEL_FORMAT_MJPEG, data = one JPEG (baseline, quality jpeg_quality) of the BGR
// frame, width and height of the camera, row_stride = 3 * width (the decoded BGR image's row),
// size = the JPEG's bytes, no metadata, utime = round(time_s * 1e6): session time in µs.
//
// Errors. The constructor throws std::invalid_argument for invalid params (OverlaySinkParams::
// validate). It does not throw when an output cannot be opened: an unwritable video path, a codec
// the build lacks, a bad LCM URL or an OSMesa context that cannot be created disable the output
// and leave the reason in video_disabled_reason() / stream_disabled_reason(), for the session to
// log as an event ("video disabled: <reason>") before carrying on. Errors while running (a frame
// that fails to render or encode, a failed publish) are counted in the stats with the first
// message; the session is never stopped by them.

#include "render/camera_model.hpp"
#include "render/osmesa_renderer.hpp"
#include "render/render_scene.hpp"
#include "render/video.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace dynzone::render {

struct OverlaySinkParams {
  CameraModel camera;      ///< What the frames are rendered through; its size is the frames' size.
  RenderStyle style;       ///< How the scene is drawn.
  std::string video_path;  ///< MP4 file to write; empty: no video.
  VideoParams video;       ///< Video size (must equal the camera's), fps and codec; used when video_path is set.
  std::string lcm_url;     ///< LCM URL to publish the stream on (e.g. "udpm://239.255.76.67:7667?ttl=0"); empty: no stream.
  std::string image_channel = "OVERLAY_IMAGE";  ///< LCM channel of the bot_core.image_t messages; not empty.
  double stream_rate_hz = 10.0;                 ///< Highest image rate of the stream in session time [Hz]; in (0, 1000].
  int jpeg_quality = 85;                        ///< JPEG quality of the stream images, in [1, 100].
  bool drop_frames = true;                      ///< true: offer() never waits (live); false: it waits for the worker (sim, replay).

  /// Throws std::invalid_argument naming the field and its value ("overlay sink: stream_rate_hz =
  /// 0 must lie in (0, 1000]"; camera and video fields through CameraModel::validate and
  /// VideoParams::validate, the latter only when video_path is set).
  void validate() const;
};

/// Counters of an OverlaySink. After finish(): offered = rejected + dropped + taken, and
/// taken = rendered + skipped + render_errors.
struct OverlaySinkStats {
  std::int64_t offered = 0;           ///< offer() calls.
  std::int64_t rejected = 0;          ///< Scenes not accepted: after finish(), no renderer, too many human capsules.
  std::int64_t dropped = 0;           ///< Scenes replaced in the mailbox before the worker took them.
  std::int64_t taken = 0;             ///< Scenes the worker took.
  std::int64_t rendered = 0;          ///< Taken scenes rendered (a video frame or a stream image was due).
  std::int64_t skipped = 0;           ///< Taken scenes not rendered: nothing was due, or time_s not finite or going back.
  std::int64_t render_errors = 0;     ///< Taken scenes whose rendering threw (message in first_error).
  std::int64_t video_frames = 0;      ///< Frames written to the video (repeats included).
  std::int64_t video_errors = 0;      ///< Frames the video writer refused.
  std::int64_t images_published = 0;  ///< bot_core.image_t messages published.
  std::int64_t publish_errors = 0;    ///< JPEG encodings or publishes that failed.
  double render_ms_p50 = 0.0;         ///< Median wall time of one render_colour call [ms]; 0 before the first.
  double render_ms_max = 0.0;         ///< Longest render_colour call [ms].
  std::string first_error;            ///< The first error while running; empty if none.
};

class OverlaySink {
 public:
  /// Longest approach name kept; longer ones are truncated so that offer() never allocates.
  static constexpr std::size_t kMaxApproachChars = 127;

  /// Validates params (throws std::invalid_argument), opens the video and the LCM stream (failures
  /// disable them, see the top of this file) and starts the worker, returning once the worker has
  /// created its renderer.
  explicit OverlaySink(const OverlaySinkParams& params);
  /// Calls finish().
  ~OverlaySink();
  OverlaySink(const OverlaySink&) = delete;
  OverlaySink& operator=(const OverlaySink&) = delete;

  /// Hands a copy of the scene to the worker. Returns false (and counts it as rejected) after
  /// finish(), when no renderer could be created, or when the scene has more than
  /// kMaxHumanCapsules human capsules; true otherwise. With drop_frames it never waits: an untaken
  /// previous scene is replaced and counted as dropped. Without, it waits until the worker has
  /// taken the previous scene. Never allocates; call from one thread only.
  bool offer(const RenderScene& scene) noexcept;

  /// Lets the worker take and process the last offered scene, closes the video, stops the worker
  /// and returns the final stats. Idempotent; later offers are rejected.
  OverlaySinkStats finish();

  /// Why the video is off although video_path was set (e.g. "cannot write video '/x/run.mp4': No
  /// such file or directory"); empty if it is on or was not asked for. Fixed after construction.
  [[nodiscard]] const std::optional<std::string>& video_disabled_reason() const { return video_disabled_; }
  /// Why the stream is off although lcm_url was set (e.g. "cannot open LCM 'bogus://x'"); empty
  /// if it is on or was not asked for. Fixed after construction.
  [[nodiscard]] const std::optional<std::string>& stream_disabled_reason() const { return stream_disabled_; }
  /// The video / the stream is being written: asked for and not disabled.
  [[nodiscard]] bool video_enabled() const { return !params_.video_path.empty() && !video_disabled_; }
  [[nodiscard]] bool stream_enabled() const { return !params_.lcm_url.empty() && !stream_disabled_; }

  /// A snapshot of the counters; safe from any thread, while running too.
  [[nodiscard]] OverlaySinkStats stats() const;

  [[nodiscard]] const OverlaySinkParams& params() const { return params_; }

 private:
  struct Worker;  // the worker thread's state: renderer, video, LCM, stats

  void run_worker();
  bool take_scene();  // worker: swaps the newest scene into slots_[front_]; false when stopping

  OverlaySinkParams params_;
  std::optional<std::string> video_disabled_;
  std::optional<std::string> stream_disabled_;

  // The triple buffer. mailbox_ holds the index of the middle slot (bits 0-1), kFresh when it
  // holds a scene the worker has not taken, kStop once finish() was called.
  static constexpr std::uint32_t kIndexMask = 3, kFresh = 4, kStop = 8;
  std::array<RenderScene, 3> slots_;
  std::atomic<std::uint32_t> mailbox_{1};
  std::uint32_t back_ = 0;   // caller's slot
  std::uint32_t front_ = 2;  // worker's slot

  std::atomic<bool> accepting_{false};
  std::atomic<std::int64_t> offered_{0}, rejected_{0}, dropped_{0};
  std::unique_ptr<Worker> worker_;
  std::thread thread_;
  bool finished_ = false;
};

}  // namespace dynzone::render
