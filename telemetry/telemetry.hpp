#pragma once
// Telemetry: what the supervisor sees and decides, published on LCM for viewers (lcm-spy with
// dynzone_lcmtypes.jar, docs/sessions.md), loggers (lcm-logger, `dynzone record`) and dashboards.
//
// Channels and messages (lcmtypes/):
//   ROBOT_STATE      hrc.robot_state_t         every supervisor cycle: measured and reference joint state, supervisor state
//   SAFETY_ZONES     hrc.zones_t               every cycle: the four zones with their terms, t_s, solver outcome
//   HUMAN_CAPSULES   hrc.human_capsules_list_t every cycle: the human capsules the supervisor checked
//   SAFETY_EVENTS    hrc.event_t               on events: stop, restart, fallback, stale input, error
//   SESSION_METRICS  hrc.metrics_t             about once a second and at the end
//
// The publisher never blocks its caller (the session loop): publish_*() copy a fixed-size
// snapshot into a bounded single-producer ring and return; a worker thread encodes and publishes.
// When the ring is full the snapshot is dropped and counted (stats().dropped, also sent in
// hrc.metrics_t.telemetry_drops). publish_*() do not allocate.
//
// Thread contract: one producer thread calls publish_*() and close(); stats() from any thread.

#include "robot/model.hpp"
#include "safety/supervisor.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace dynzone::telemetry {

inline constexpr const char* kRobotStateChannel = "ROBOT_STATE";
inline constexpr const char* kZonesChannel = "SAFETY_ZONES";
inline constexpr const char* kHumanCapsulesChannel = "HUMAN_CAPSULES";
inline constexpr const char* kEventsChannel = "SAFETY_EVENTS";
inline constexpr const char* kMetricsChannel = "SESSION_METRICS";
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

struct TelemetryParams {
  std::string lcm_url = kDefaultLcmUrl;  ///< "memq://" in tests.
  int queue_capacity = 512;              ///< Snapshots the ring holds (>= 2); at 200 cycles/s, 2.5 s.

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// One supervisor cycle, as published on ROBOT_STATE, SAFETY_ZONES and HUMAN_CAPSULES.
struct CycleSnapshot {
  std::int64_t utime_us = 0;  ///< Session clock.
  robot::Vector7d q_rad = robot::Vector7d::Zero(), qd_radps = robot::Vector7d::Zero(), tau_Nm = robot::Vector7d::Zero();
  robot::JointState reference;
  safety::SupervisorState state = safety::SupervisorState::kTracking;
  bool fault = false;  ///< The cycle's status forces a stop (published as STATE_FAULT).
  safety::Approach approach = safety::Approach::kOptimized;
  double t_stop_s = 0.0;
  safety::StopTimeStatus solver_status = safety::StopTimeStatus::kOptimal;
  bool solver_fallback = false;
  int solver_iterations = 0;
  double compute_time_s = 0.0;
  safety::Zones zones{};
  HumanCapsules human;
};

/// Running session figures, as published on SESSION_METRICS.
struct MetricsSnapshot {
  std::int64_t utime_us = 0;
  double t_task_s = 0.0, r_idle_pct = 0.0, c_act_ws_pct = 0.0;
  int num_stops = 0;
  double t_stop_rms_s = 0.0;
  std::array<double, robot::kNumCapsules> r_sz_rms_m{};
  std::int64_t cycles = 0, deadline_misses = 0, inputs_rejected = 0;
  double cycle_lateness_max_s = 0.0;
};

struct TelemetryStats {
  std::int64_t queued = 0;     ///< Snapshots accepted.
  std::int64_t published = 0;  ///< LCM messages published.
  std::int64_t dropped = 0;    ///< Snapshots dropped because the ring was full.
  std::int64_t errors = 0;     ///< Publishes LCM refused.
};

class TelemetryPublisher {
 public:
  /// Opens the bus; throws std::runtime_error naming the URL if LCM cannot open it.
  explicit TelemetryPublisher(const TelemetryParams& params);
  ~TelemetryPublisher();
  TelemetryPublisher(const TelemetryPublisher&) = delete;
  TelemetryPublisher& operator=(const TelemetryPublisher&) = delete;

  /// Each returns false when the snapshot was dropped (ring full).
  bool publish_cycle(const CycleSnapshot& cycle) noexcept;
  /// `kind` takes hrc.event_t's KIND_* values (1..5); text longer than 255 bytes is cut.
  bool publish_event(std::int64_t utime_us, int kind, std::string_view text) noexcept;
  /// The drops so far are filled in as telemetry_drops.
  bool publish_metrics(const MetricsSnapshot& metrics) noexcept;

  /// Publishes everything queued, then stops the worker. Idempotent; the destructor calls it.
  void close();

  [[nodiscard]] TelemetryStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::telemetry
