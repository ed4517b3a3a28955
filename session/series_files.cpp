#include "session/series_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace dynzone::session {
namespace {

/// Writes one file through `fill`; returns "" or why it could not, with the system's reason.
template <typename Fill>
std::string write_one(const std::string& path, Fill fill) {
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return "cannot write '" + path + "': " + std::strerror(errno);
  fill(f);
  const bool failed = std::ferror(f) != 0;
  const int error = errno;
  const bool closed = std::fclose(f) == 0;
  if (failed || !closed) return "cannot write '" + path + "': " + std::strerror(error != 0 ? error : errno);
  return "";
}

void header7(std::FILE* f, const char* name, const char* unit) {
  for (int i = 1; i <= robot::kNumJoints; ++i) std::fprintf(f, ",%s%d_%s", name, i, unit);
}
void row7(std::FILE* f, const robot::Vector7d& v) {
  for (int i = 0; i < robot::kNumJoints; ++i) std::fprintf(f, ",%.9g", v[i]);
}

void cycles_header(std::FILE* f) {
  std::fprintf(f,
               "t_s,state,status,stop_engaged,restart_engaged,t_stop_s,r_sz1_m,r_sz2_m,r_sz3_m,r_sz4_m,target_waypoint,"
               "stop_start_s,stop_duration_s,zone_clearance_m,human_age_s,human_gap_s,late_s\n");
}
void cycle_row(std::FILE* f, const CycleSample& c) {
  std::fprintf(f, "%.3f,%s,%s,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", c.t_s, safety::to_string(c.state),
               safety::to_string(c.status), c.stop_engaged ? 1 : 0, c.restart_engaged ? 1 : 0, c.t_stop_s, c.r_sz_m[0], c.r_sz_m[1],
               c.r_sz_m[2], c.r_sz_m[3], c.target_waypoint, c.stop_engaged ? c.stop_start_s : 0.0, c.stop_engaged ? c.stop_duration_s : 0.0,
               c.zone_clearance_m, c.human_age_s, c.human_gap_s, c.late_s);
}

void control_header(std::FILE* f) {
  std::fprintf(f, "t_s");
  header7(f, "q", "rad");
  header7(f, "qd", "radps");
  header7(f, "tau", "Nm");
  header7(f, "q_ref", "rad");
  std::fprintf(f, ",qd_norm_radps,tau_clamped,min_distance_m,human_in_workspace,human_x_m,human_y_m,human_heading_rad\n");
}
void control_row(std::FILE* f, const ControlSample& s) {
  std::fprintf(f, "%.3f", s.t_s);
  row7(f, s.q_rad);
  row7(f, s.qd_radps);
  row7(f, s.tau_Nm);
  row7(f, s.q_ref_rad);
  std::fprintf(f, ",%.9g,%d,%.9g,%d,%.9g,%.9g,%.9g\n", s.qd_radps.norm(), s.tau_clamped ? 1 : 0, s.min_distance_m,
               s.human_in_workspace ? 1 : 0, s.human_p_Base_m.x(), s.human_p_Base_m.y(), s.human_heading_rad);
}

/// One producer, one consumer, fixed capacity: the producer never waits.
template <typename T>
class Ring {
 public:
  explicit Ring(std::size_t capacity) : slots_(capacity) {}
  bool push(const T& value) noexcept {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= slots_.size()) return false;
    slots_[h % slots_.size()] = value;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  /// The oldest value, or null when empty; pop() releases it.
  const T* front() const noexcept {
    const std::uint64_t t = tail_.load(std::memory_order_relaxed);
    return t == head_.load(std::memory_order_acquire) ? nullptr : &slots_[t % slots_.size()];
  }
  void pop() noexcept { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

 private:
  std::vector<T> slots_;
  std::atomic<std::uint64_t> head_{0}, tail_{0};
};

constexpr double kOpenEnd = std::numeric_limits<double>::infinity();

}  // namespace

SeriesOutline outline_of(const TimeSeries& series) {
  SeriesOutline o;
  o.t_end_s = series.t_end_s;
  o.stop_periods = stop_periods(series);
  o.has_heading =
      std::any_of(series.control.begin(), series.control.end(), [](const ControlSample& c) { return std::isfinite(c.human_heading_rad); });
  return o;
}

std::string write_text_file(const std::string& path, const std::string& text) {
  return write_one(path, [&](std::FILE* f) { std::fputs(text.c_str(), f); });
}

void write_time_series_csv(const TimeSeries& series, const std::string& dir) {
  // The small files first, each attempted whatever happened to the others (a full disk).
  std::vector<std::string> errors;
  auto note = [&](std::string e) {
    if (!e.empty()) errors.push_back(std::move(e));
  };
  note(write_text_file(dir + "/events.json", events_to_json(series.events)));
  note(write_one(dir + "/cycles.csv", [&](std::FILE* f) {
    cycles_header(f);
    for (const CycleSample& c : series.cycles) cycle_row(f, c);
  }));
  note(write_one(dir + "/control.csv", [&](std::FILE* f) {
    control_header(f);
    for (const ControlSample& s : series.control) control_row(f, s);
  }));
  if (errors.empty()) return;
  std::string all = errors.front();
  for (size_t i = 1; i < errors.size(); ++i) all += "; " + errors[i];
  throw std::runtime_error(all);
}

struct SeriesRecorder::Impl {
  struct File {
    std::string path;
    std::FILE* f = nullptr;
    bool failed = false;
  };
  Ring<CycleSample> cycles;
  Ring<ControlSample> samples;
  File cycles_file, control_file;
  std::atomic<bool> closing{false};
  std::atomic<std::int64_t> cycles_written{0}, samples_written{0}, cycles_lost{0}, samples_lost{0};
  mutable std::mutex error_mutex;
  std::string error;
  std::thread writer;
  // Writer thread only (read after it has joined).
  std::vector<Interval> stops;
  bool has_heading = false;

  Impl(std::size_t cycle_slots, std::size_t sample_slots) : cycles(cycle_slots), samples(sample_slots) {}

  void fail(File& file, int errnum) {
    file.failed = true;
    std::lock_guard<std::mutex> lock(error_mutex);
    if (error.empty()) error = "cannot write '" + file.path + "': " + std::strerror(errnum != 0 ? errnum : EIO);
  }

  template <typename T, typename Row>
  bool write(File& file, const T& row, Row format, std::atomic<std::int64_t>& written, std::atomic<std::int64_t>& lost) {
    if (file.failed) {
      lost.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    errno = 0;
    format(file.f, row);
    if (std::ferror(file.f)) {
      fail(file, errno);
      lost.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    written.fetch_add(1, std::memory_order_relaxed);
    return true;
  }

  void outline(const CycleSample& c) {
    if (c.stop_engaged) stops.push_back({c.stop_start_s, kOpenEnd});
    if (c.restart_engaged && !stops.empty()) stops.back().end_s = c.t_s;
  }

  void run() {
    for (;;) {
      bool any = false;
      while (const CycleSample* c = cycles.front()) {
        outline(*c);
        write(cycles_file, *c, cycle_row, cycles_written, cycles_lost);
        cycles.pop();
        any = true;
      }
      while (const ControlSample* s = samples.front()) {
        has_heading = has_heading || std::isfinite(s->human_heading_rad);
        write(control_file, *s, control_row, samples_written, samples_lost);
        samples.pop();
        any = true;
      }
      if (any) continue;
      if (closing.load(std::memory_order_acquire)) {
        if (!cycles.front() && !samples.front()) return;
        continue;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  void close(File& file) {
    if (!file.f) return;
    errno = 0;
    const bool failed = std::ferror(file.f) != 0;
    const int errnum = errno;
    if (std::fclose(file.f) != 0 && !file.failed) fail(file, errno);
    if (failed && !file.failed) fail(file, errnum);
    file.f = nullptr;
  }
};

SeriesRecorder::SeriesRecorder(const std::string& dir, double ring_s) {
  if (!(ring_s >= 0.1 && ring_s <= 60.0))
    throw std::invalid_argument("series recorder: ring_s = " + std::to_string(ring_s) + " must lie in [0.1, 60] s");
  // 1 ms control steps, 5 ms cycles; the cycle ring holds whole cycles (about 3.7 kB each).
  impl_ = std::make_unique<Impl>(static_cast<std::size_t>(std::ceil(ring_s / 0.005)), static_cast<std::size_t>(std::ceil(ring_s / 0.001)));
  for (auto [file, name] : {std::pair{&impl_->cycles_file, "/cycles.csv"}, std::pair{&impl_->control_file, "/control.csv"}}) {
    file->path = dir + name;
    errno = 0;
    file->f = std::fopen(file->path.c_str(), "w");
    if (!file->f) {
      const std::string why = std::strerror(errno);
      impl_->close(impl_->cycles_file);
      throw std::runtime_error("cannot write '" + file->path + "': " + why);
    }
  }
  cycles_header(impl_->cycles_file.f);
  control_header(impl_->control_file.f);
  impl_->writer = std::thread([impl = impl_.get()] { impl->run(); });
}

SeriesRecorder::~SeriesRecorder() { finish(0.0); }

bool SeriesRecorder::add_cycle(const CycleSample& cycle) noexcept {
  if (impl_->cycles.push(cycle)) return true;
  impl_->cycles_lost.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool SeriesRecorder::add_sample(const ControlSample& sample) noexcept {
  if (impl_->samples.push(sample)) return true;
  impl_->samples_lost.fetch_add(1, std::memory_order_relaxed);
  return false;
}

SeriesOutline SeriesRecorder::finish(double t_end_s) {
  Impl& m = *impl_;
  if (m.writer.joinable()) {
    m.closing.store(true, std::memory_order_release);
    m.writer.join();
    m.close(m.cycles_file);
    m.close(m.control_file);
  }
  SeriesOutline o;
  o.t_end_s = t_end_s;
  o.has_heading = m.has_heading;
  o.stop_periods = m.stops;
  for (Interval& i : o.stop_periods)
    if (i.end_s == kOpenEnd) i.end_s = std::max(i.begin_s, t_end_s);
  return o;
}

SeriesRecorderStats SeriesRecorder::stats() const {
  const Impl& m = *impl_;
  SeriesRecorderStats s;
  s.cycles_written = m.cycles_written.load(std::memory_order_relaxed);
  s.samples_written = m.samples_written.load(std::memory_order_relaxed);
  s.cycles_lost = m.cycles_lost.load(std::memory_order_relaxed);
  s.samples_lost = m.samples_lost.load(std::memory_order_relaxed);
  std::lock_guard<std::mutex> lock(m.error_mutex);
  s.error = m.error;
  return s;
}

void ensure_writable_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output folder '" + dir + "': " + ec.message());
  if (!fs::is_directory(dir)) throw std::runtime_error("the output folder '" + dir + "' is not a folder");
  const std::string probe = dir + "/.dynzone_write_test." + std::to_string(::getpid());
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f) throw std::runtime_error("the output folder '" + dir + "' is not writable: " + std::strerror(errno));
  std::fclose(f);
  fs::remove(probe, ec);
}

}  // namespace dynzone::session
