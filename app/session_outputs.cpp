#include "app/session_outputs.hpp"

#include "sim/plots.hpp"

#include <cstdio>
#include <stdexcept>
#include <utility>

namespace dynzone::app {
namespace {

void add_error(std::string& to, const std::string& what) {
  if (what.empty()) return;
  to += (to.empty() ? "" : "; ") + what;
}

/// metrics.json first (the smallest file and the one people read), then events.json and, unless
/// streamed, the series; adds every failure to `error`.
void write_session_files(const std::string& dir, const session::SessionResult& result, const session::RunInfo& info, bool streamed,
                         std::string& error) {
  add_error(error, session::write_text_file(dir + "/metrics.json", session::metrics_to_json(info, result.metrics)));
  if (streamed) {
    add_error(error, session::write_text_file(dir + "/events.json", session::events_to_json(result.series.events)));
    return;
  }
  try {
    session::write_time_series_csv(result.series, dir);
  } catch (const std::runtime_error& e) {
    add_error(error, e.what());
  }
}

}  // namespace

SessionOutputs::SessionOutputs(const robot::Model& model, SessionOutputPlan plan) : model_(model), plan_(std::move(plan)) {
  session::ensure_writable_dir(plan_.dir);
}

void SessionOutputs::start() {
  if (!plan_.realtime || recorder_) return;
  recorder_ = std::make_unique<session::SeriesRecorder>(plan_.dir);
  if (plan_.video.any()) live_video_ = std::make_unique<SessionVideo>(model_, plan_.video, plan_.dir, true, plan_.approach_label);
}

SessionOutputs::~SessionOutputs() = default;

void SessionOutputs::on_cycle(const Cycle& cycle) {
  if (recorder_) recorder_->add_cycle(cycle.sample);
  if (live_video_) live_video_->offer(cycle);
}

void SessionOutputs::on_sample(const session::ControlSample& sample) {
  if (recorder_) recorder_->add_sample(sample);
}

SessionOutputReport SessionOutputs::finish(session::SessionResult& result, const session::RunInfo& info) {
  SessionOutputReport report;
  session::TimeSeries& series = result.series;
  session::SeriesOutline outline;
  std::string series_error;
  if (recorder_) {
    outline = recorder_->finish(series.t_end_s);
    const session::SeriesRecorderStats st = recorder_->stats();
    if (st.cycles_lost > 0 || st.samples_lost > 0 || !st.error.empty()) {
      const std::string note = "series: " + std::to_string(st.cycles_lost) + " cycles and " + std::to_string(st.samples_lost) +
                               " control steps not written to cycles.csv and control.csv" +
                               (st.error.empty() ? std::string(" (the disk fell behind)") : " (" + st.error + ")");
      std::fprintf(stderr, "dynzone: warning: %s\n", note.c_str());
      series.events.push_back({series.t_end_s, session::EventKind::kError, note});
    }
    series_error = st.error;
  } else {
    outline = session::outline_of(series);
  }
  if (plan_.video.any()) {
    std::unique_ptr<SessionVideo> after;
    SessionVideo* video = live_video_.get();
    if (!video) {
      after = std::make_unique<SessionVideo>(model_, plan_.video, plan_.dir, false, plan_.approach_label);
      if (!series.control.empty()) after->render_recorded(series);
      video = after.get();
    }
    for (const std::string& note : video->notes()) series.events.push_back({series.t_end_s, session::EventKind::kError, note});
    report.video_lines = video->finish();
  }
  write_session_files(plan_.dir, result, info, recorder_ != nullptr, report.error);
  if (plan_.plots) {
    const std::string warning = sim::write_sim_plots(plan_.dir, outline, result.metrics, model_.limits.tau_max_Nm, plan_.r_ws_m);
    if (!warning.empty()) std::fprintf(stderr, "dynzone: warning: %s\n", warning.c_str());
    report.plots_written = warning.empty();
  }
  add_error(report.error, series_error);
  return report;
}

}  // namespace dynzone::app
