#include "render/overlay_sink.hpp"

#include "bot_core/image_t.hpp"

#include <lcm/lcm-cpp.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace dynzone::render {
namespace {

// Tolerance, in periods, of "a frame is due at T_k <= t": scene times like k / 1000 s multiplied
// by a rate land a few ulps either side of an integer.
constexpr double kDueTolerance_periods = 1e-6;

// Render times kept for the median: the first 2^20 renders (over 9 hours at 30 fps, 8 MiB).
constexpr std::size_t kMaxRenderSamples = std::size_t{1} << 20;

// The index of the last tick at or before session time t, ticks every 1 / rate_hz from t0.
std::int64_t last_tick(double t, double t0, double rate_hz) {
  return static_cast<std::int64_t>(std::floor((t - t0) * rate_hz + kDueTolerance_periods));
}

// Copies within the slot's reserved capacity: no allocation (the caller checked the capsule count).
void copy_scene(const RenderScene& from, RenderScene& to) noexcept {
  to.time_s = from.time_s;
  to.approach.assign(from.approach.data(), std::min(from.approach.size(), OverlaySink::kMaxApproachChars));
  to.t_stop_s = from.t_stop_s;
  to.min_distance_m = from.min_distance_m;
  to.state = from.state;
  to.robot_capsules = from.robot_capsules;
  to.zone_capsules = from.zone_capsules;
  to.human_capsules.assign(from.human_capsules.begin(), from.human_capsules.end());
}

std::string to_text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

void OverlaySinkParams::validate() const {
  auto bad = [](const std::string& field, const std::string& value, const char* rule) {
    throw std::invalid_argument("overlay sink: " + field + " = " + value + " " + rule);
  };
  camera.validate();
  style.validate();
  if (!video_path.empty()) {
    video.validate();
    if (video.width_px != camera.width_px)
      bad("video.width_px", std::to_string(video.width_px), ("must equal camera.width_px = " + std::to_string(camera.width_px)).c_str());
    if (video.height_px != camera.height_px)
      bad("video.height_px", std::to_string(video.height_px),
          ("must equal camera.height_px = " + std::to_string(camera.height_px)).c_str());
  }
  if (!lcm_url.empty()) {
    if (image_channel.empty()) bad("image_channel", "''", "must not be empty");
    if (!(std::isfinite(stream_rate_hz) && stream_rate_hz > 0 && stream_rate_hz <= 1000))
      bad("stream_rate_hz", to_text(stream_rate_hz), "must lie in (0, 1000]");
    if (jpeg_quality < 1 || jpeg_quality > 100) bad("jpeg_quality", std::to_string(jpeg_quality), "must lie in [1, 100]");
  }
}

struct OverlaySink::Worker {
  const OverlaySinkParams& params;
  std::unique_ptr<Mp4Writer> video;
  std::unique_ptr<lcm::LCM> lcm;

  mutable std::mutex mutex;  // guards stats and render_ms, read by stats() from other threads
  OverlaySinkStats stats;
  std::vector<double> render_ms;

  bool started = false;
  double t0_s = 0.0, t_last_s = 0.0;
  std::int64_t next_frame = 0, next_image = 0;
  ImageBgr8 frame;
  bot_core::image_t message;

  explicit Worker(const OverlaySinkParams& p) : params(p) { render_ms.reserve(4096); }

  void count(std::int64_t OverlaySinkStats::*counter, const char* error = nullptr) {
    const std::lock_guard lock(mutex);
    ++(stats.*counter);
    if (error != nullptr && stats.first_error.empty()) stats.first_error = error;
  }

  void process(const RenderScene& scene, OsmesaRenderer& renderer) {
    count(&OverlaySinkStats::taken);
    const double t = scene.time_s;
    if (!std::isfinite(t) || (started && t < t_last_s)) return count(&OverlaySinkStats::skipped);
    if (!started) {
      started = true;
      t0_s = t;
    }
    t_last_s = t;
    const std::int64_t last_frame = video ? last_tick(t, t0_s, params.video.fps) : -1;
    const std::int64_t last_image = lcm ? last_tick(t, t0_s, params.stream_rate_hz) : -1;
    const bool frame_due = video && last_frame >= next_frame;
    const bool image_due = lcm && last_image >= next_image;
    if (!frame_due && !image_due) return count(&OverlaySinkStats::skipped);

    try {
      const auto start = std::chrono::steady_clock::now();
      renderer.render_colour(scene, params.camera, frame);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      const std::lock_guard lock(mutex);
      ++stats.rendered;
      if (render_ms.size() < kMaxRenderSamples) render_ms.push_back(ms);
      stats.render_ms_max = std::max(stats.render_ms_max, ms);
    } catch (const std::exception& e) {
      // The ticks stay due: a later scene that renders fills them, so the video keeps its length.
      return count(&OverlaySinkStats::render_errors, e.what());
    }

    if (frame_due) {
      for (; next_frame <= last_frame; ++next_frame) {
        try {
          video->write(frame);
          count(&OverlaySinkStats::video_frames);
        } catch (const std::exception& e) {
          count(&OverlaySinkStats::video_errors, e.what());
        }
      }
    }
    if (image_due) {
      next_image = last_image + 1;
      publish(t);
    }
  }

  void publish(double t) {
    try {
      const cv::Mat mat(frame.height_px, frame.width_px, CV_8UC3, frame.data.data());
      if (!cv::imencode(".jpg", mat, message.data, {cv::IMWRITE_JPEG_QUALITY, params.jpeg_quality}))
        return count(&OverlaySinkStats::publish_errors, "JPEG encoding failed");
      message.utime = std::llround(t * 1e6);
      message.width = frame.width_px;
      message.height = frame.height_px;
      message.row_stride = 3 * frame.width_px;
      message.pixelformat = bot_core::image_t::PIXEL_FORMAT_MJPEG;
      message.size = static_cast<std::int32_t>(message.data.size());
      message.nmetadata = 0;
      message.metadata.clear();
      if (lcm->publish(params.image_channel, &message) != 0)
        return count(&OverlaySinkStats::publish_errors, ("LCM publish on " + params.image_channel + " failed").c_str());
      count(&OverlaySinkStats::images_published);
    } catch (const std::exception& e) {
      count(&OverlaySinkStats::publish_errors, e.what());
    }
  }
};

OverlaySink::OverlaySink(const OverlaySinkParams& params) : params_(params) {
  params_.validate();
  worker_ = std::make_unique<Worker>(params_);
  if (!params_.video_path.empty()) {
    try {
      worker_->video = std::make_unique<Mp4Writer>(params_.video_path, params_.video);
    } catch (const std::runtime_error& e) {
      video_disabled_ = e.what();
    }
  }
  if (!params_.lcm_url.empty()) {
    auto lcm = std::make_unique<lcm::LCM>(params_.lcm_url);
    if (lcm->good())
      worker_->lcm = std::move(lcm);
    else
      stream_disabled_ = "cannot open LCM '" + params_.lcm_url + "' (liblcm's lcm_create failed; its reason is on stderr)";
  }
  for (RenderScene& slot : slots_) {
    slot.approach.reserve(kMaxApproachChars);
    slot.human_capsules.reserve(kMaxHumanCapsules);
  }

  std::promise<std::string> started;
  std::future<std::string> renderer_error = started.get_future();
  // The worker owns the promise, so its shared state outlives set_value() however the threads interleave.
  thread_ = std::thread([this, started = std::move(started)]() mutable {
    std::unique_ptr<OsmesaRenderer> renderer;
    try {
      renderer = std::make_unique<OsmesaRenderer>(params_.style);
    } catch (const std::exception& e) {
      started.set_value(e.what());
      return;
    }
    started.set_value({});
    while (take_scene()) worker_->process(slots_[front_], *renderer);
    if (worker_->video) worker_->video->close();
    // The renderer (and its OSMesa context) is destroyed here, on the thread that used it.
  });
  const std::string error = renderer_error.get();
  if (!error.empty()) {
    thread_.join();
    const std::string reason = "no renderer: " + error;
    if (!params_.video_path.empty() && !video_disabled_) {
      worker_->video.reset();
      std::remove(params_.video_path.c_str());  // a video with no frames
      video_disabled_ = reason;
    }
    if (!params_.lcm_url.empty() && !stream_disabled_) stream_disabled_ = reason;
    return;
  }
  accepting_.store(true, std::memory_order_release);
}

OverlaySink::~OverlaySink() { finish(); }

bool OverlaySink::offer(const RenderScene& scene) noexcept {
  offered_.fetch_add(1, std::memory_order_relaxed);
  if (!accepting_.load(std::memory_order_acquire) || scene.human_capsules.size() > kMaxHumanCapsules) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  copy_scene(scene, slots_[back_]);
  std::uint32_t current = mailbox_.load(std::memory_order_acquire);
  if (!params_.drop_frames) {
    // Only this thread sets kFresh, so once the worker has cleared it the exchange below drops nothing.
    while ((current & kFresh) != 0) {
      mailbox_.wait(current, std::memory_order_acquire);
      current = mailbox_.load(std::memory_order_acquire);
    }
  }
  while (
      !mailbox_.compare_exchange_weak(current, back_ | kFresh | (current & kStop), std::memory_order_acq_rel, std::memory_order_acquire)) {
  }
  back_ = current & kIndexMask;
  if ((current & kFresh) != 0) dropped_.fetch_add(1, std::memory_order_relaxed);
  mailbox_.notify_all();
  return true;
}

bool OverlaySink::take_scene() {
  std::uint32_t current = mailbox_.load(std::memory_order_acquire);
  for (;;) {
    if ((current & kFresh) != 0) {
      if (mailbox_.compare_exchange_weak(current, front_ | (current & kStop), std::memory_order_acq_rel, std::memory_order_acquire)) {
        front_ = current & kIndexMask;
        mailbox_.notify_all();  // a blocking offer() waits for the slot to be taken
        return true;
      }
      continue;
    }
    if ((current & kStop) != 0) return false;
    mailbox_.wait(current, std::memory_order_acquire);
    current = mailbox_.load(std::memory_order_acquire);
  }
}

OverlaySinkStats OverlaySink::finish() {
  if (!finished_) {
    finished_ = true;
    accepting_.store(false, std::memory_order_release);
    mailbox_.fetch_or(kStop, std::memory_order_acq_rel);
    mailbox_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  return stats();
}

OverlaySinkStats OverlaySink::stats() const {
  OverlaySinkStats out;
  std::vector<double> samples;
  {
    const std::lock_guard lock(worker_->mutex);
    out = worker_->stats;
    samples = worker_->render_ms;
  }
  out.offered = offered_.load(std::memory_order_relaxed);
  out.rejected = rejected_.load(std::memory_order_relaxed);
  out.dropped = dropped_.load(std::memory_order_relaxed);
  if (!samples.empty()) {
    const auto middle = samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2);
    std::nth_element(samples.begin(), middle, samples.end());
    out.render_ms_p50 = *middle;
  }
  return out;
}

}  // namespace dynzone::render
