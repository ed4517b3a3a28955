#pragma once
// The files of a session's time series: DIR/cycles.csv (one row per supervisor cycle) and
// DIR/control.csv (one row per control step), the columns named in the first line, units in the
// names; DIR/events.json. Written in one go after a session on the simulated clock
// (write_time_series_csv), or streamed while a real-time session runs (SeriesRecorder), in the
// same format row for row.
//
// SeriesRecorder keeps a real-time session's memory bounded: the session thread copies each cycle
// and sample into a fixed ring (no allocation, no lock, no system call) and a writer thread
// formats and writes the rows. A ring that is full drops the row and counts it (the summary says
// so) rather than ever making the supervisor wait for a disk. While rows pass it also keeps what
// the plots need besides the files (SeriesOutline: stop periods, T-TIME, whether a heading was
// known).

#include "session/metrics.hpp"
#include "session/session.hpp"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace dynzone::session {

/// What sim/plots.hpp draws besides the CSV files: the x range, the shaded safety stops and
/// whether the person's heading is known (a simulated human) or not (a tracked one).
struct SeriesOutline {
  double t_end_s = 0.0;
  std::vector<Interval> stop_periods;
  bool has_heading = false;
};
/// The outline of a series held in memory.
SeriesOutline outline_of(const TimeSeries& series);

/// Writes the series as DIR/events.json, DIR/cycles.csv and DIR/control.csv, in that order, each
/// attempted even when another fails (a full disk keeps what fits). Throws std::runtime_error
/// naming every file that could not be written and why.
void write_time_series_csv(const TimeSeries& series, const std::string& dir);

/// Creates `dir` if needed and checks that a file can be written in it; throws std::runtime_error
/// naming the folder and the system's reason.
void ensure_writable_dir(const std::string& dir);

/// Writes `text` to `path`; returns "" or "cannot write 'PATH': REASON".
std::string write_text_file(const std::string& path, const std::string& text);

struct SeriesRecorderStats {
  std::int64_t cycles_written = 0, samples_written = 0;
  std::int64_t cycles_lost = 0, samples_lost = 0;  ///< Dropped: the ring was full, or the disk failed.
  std::string error;                               ///< The first write error, with the file and the reason; empty if none.
};

/// The series of a running session to disk, as an observer of it (give it to
/// SessionOptions::observers with keep_series = false).
class SeriesRecorder final : public SessionObserver {
 public:
  /// Opens DIR/cycles.csv and DIR/control.csv for writing (their headers written) and starts the
  /// writer. `ring_s`: how much of the session the rings hold before a row is dropped [s] at 1 ms
  /// steps and 5 ms cycles (2 s: 400 cycles and 2,000 samples, about 2 MB). Throws
  /// std::runtime_error naming a file that cannot be opened, std::invalid_argument for ring_s
  /// outside [0.1, 60] s.
  explicit SeriesRecorder(const std::string& dir, double ring_s = 2.0);
  ~SeriesRecorder() override;
  SeriesRecorder(const SeriesRecorder&) = delete;
  SeriesRecorder& operator=(const SeriesRecorder&) = delete;

  /// The session thread's side: copy and return; false when the row was dropped. Not thread-safe
  /// among themselves (one producer).
  bool add_cycle(const CycleSample& cycle) noexcept;
  bool add_sample(const ControlSample& sample) noexcept;
  void on_cycle(const Cycle& cycle) override { add_cycle(cycle.sample); }
  void on_sample(const ControlSample& sample) override { add_sample(sample); }

  /// Writes what is queued, closes both files and stops the writer; idempotent. The outline ends
  /// at T-TIME t_end_s (stops not restarted last until then).
  SeriesOutline finish(double t_end_s);
  /// Counts so far (final after finish()); any thread.
  [[nodiscard]] SeriesRecorderStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::session
