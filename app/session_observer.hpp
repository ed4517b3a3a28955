#pragma once
// The telemetry observer `replay` and `live` attach to the session's loop: every cycle goes to LCM
// telemetry (telemetry/telemetry.hpp); events go to telemetry and, in live sessions, to the
// terminal; running metrics are published about once a second of session time and at the end —
// the session's own running metrics (session::MetricsAccumulator), the figures metrics.json ends
// with. Nothing here blocks the loop: telemetry queues and drops. (The files and the video are
// the other observer, app/session_outputs.hpp.)

#include "session/session.hpp"
#include "telemetry/telemetry.hpp"

#include <functional>

namespace dynzone::app {

class SessionTelemetry final : public session::SessionObserver {
 public:
  /// `publisher` may be null (no telemetry); `print_events` echoes events to stdout.
  SessionTelemetry(safety::Approach approach, telemetry::TelemetryPublisher* publisher, bool print_events);

  void on_cycle(const Cycle& cycle) override;
  void on_event(const session::SessionEvent& event) override;

  /// Input messages rejected so far by the human source, reported in the metrics.
  std::function<std::int64_t()> inputs_rejected;

  /// Publishes the session's final metrics (those of metrics.json) and closes the publisher
  /// (waits for its queue to drain).
  void finish(const session::SessionMetrics& final_metrics);

  [[nodiscard]] const telemetry::MetricsSnapshot& metrics() const { return metrics_; }

 private:
  void publish_metrics();

  safety::Approach approach_;
  telemetry::TelemetryPublisher* publisher_;
  bool print_events_;
  telemetry::CycleSnapshot snapshot_;
  telemetry::MetricsSnapshot metrics_;
  double next_metrics_s_ = 1.0;
};

}  // namespace dynzone::app
