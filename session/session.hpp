#pragma once
// The spine of every session (paper §4.3, Fig. 5): one loop over a plant (robot/plant.hpp: the
// robot's measured state in, the reference out, with its controller — the tracking controller on
// the Bullet Panda in process, drake-franka-driver's on a Panda over LCM), a human source
// (perception/human_source.hpp), the supervisor, and the session's observers. The plant and the
// human source step every control step dt (1 ms), the supervisor every t_r (5 ms), until the
// supervisor finds the task finished. `sim` feeds it the simulated human (sim/simulation.hpp),
// `replay` a recorded session, `live` skeletons arriving over LCM; nothing else differs. The loop
// owns the two parts every session has: the event tracker (a stop or restart engaged, a change of
// status, what the person tracker noticed) and the metrics accumulator (session/metrics.hpp), so
// that metrics.json, the summary and telemetry read one computation; everything else it hands to
// its observers (SessionObserver: telemetry, live video) and its recorder (SeriesRecorder).
//
// One step k, t = k dt:
//   0. the plant (robot/plant.hpp: the Bullet Panda in process, or a Panda over LCM) reports the
//      measured state at t;
//   1. the human source reports the human at t (capsules, age; the simulated human is exact and
//      fresh: age 0);
//   2. if t is a multiple of t_r: supervisor.step(t, measured q and qd, the human); the cycle's
//      events (a stop or restart engaged, a change of status) are recorded and, with the cycle,
//      handed to the observer;
//   3. the plant follows supervisor.reference(t) over the next dt (in process: the tracking
//      controller's torque, Bullet advances by dt);
//   4. the sample at t is recorded: state, reference, torque, the robot–human distance at the
//      measured configuration and whether the human is in the workspace.
// The session ends at the first cycle in SupervisorState::kFinished (T-TIME), at max_time_s, when
// the human source has nothing more to deliver (a recording that ended), when interrupted, or at a
// plant fault that ends the session (robot::ends_session).
//
// Clocks. By default the clock is simulated: the session runs as fast as it can and is
// deterministic (the same model, task, configuration and human give the same series bit for bit;
// the supervisor's wall-clock compute_time_s is not recorded). With SessionOptions::realtime each
// step waits for its time on the steady clock; how late each cycle starts is measured, reported
// to the observer and passed to the supervisor, which treats a late cycle as a missed deadline
// when its params enforce deadlines (live). On the simulated clock, late cycles can be injected
// (SessionOptions::cycle_lateness_s: the encounter campaign). In real time the series' storage for
// the whole session (max_time_s) is reserved before the first step, so the loop never copies it
// (about 1 MB per second of session, resident only as it is written), or, without keep_series, it
// goes to the observers only (a SeriesRecorder streams it to disk); only events, which are rare,
// allocate their text.
// Not thread-safe with the Ipopt solver (MUMPS); run simulations in separate processes
// (sim/campaign.hpp).

#include "robot/model.hpp"
#include "robot/plant.hpp"
#include "robot/tracking_controller.hpp"
#include "robot/trajectory.hpp"
#include "safety/supervisor.hpp"
#include "perception/human_source.hpp"
#include "session/metrics.hpp"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace dynzone::session {

struct SessionConfig {
  safety::SupervisorParams supervisor;
  robot::TrackingControllerParams controller;
  MetricsParams metrics;
  double dt_s = 1e-3;         ///< Plant and controller step (paper §4.3); t_r must be a whole multiple.
  double max_time_s = 300.0;  ///< The run gives up (finished = false) after this simulated time.

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

struct SessionResult {
  TimeSeries series;
  SessionMetrics metrics;
  double wall_time_s = 0.0;  ///< Wall-clock time of the run (not deterministic).
};

/// Watches a running session: telemetry, live video, the series recorder (session/series_files.hpp).
/// Called on the loop's thread between control steps, so an observer must be quick and must never
/// block or allocate (queue, don't publish).
class SessionObserver {
 public:
  struct Cycle {
    const CycleSample& sample;  ///< What the series records of the cycle.
    const safety::CycleOutput& out;
    const robot::JointState& measured;
    const robot::JointState& reference;  ///< The reference at the cycle time.
    const robot::Vector7d& tau_Nm;       ///< The joint torque of the last control step (commanded in process, measured over LCM).
    const perception::HumanObservation& human;
    const MetricsAccumulator& metrics;  ///< The session's running metrics, this cycle included.
  };
  virtual ~SessionObserver() = default;
  /// Every supervisor cycle, before the events it made.
  virtual void on_cycle(const Cycle& /*cycle*/) {}
  /// Every control step, once the plant has been commanded; cycle n's samples come after it.
  virtual void on_sample(const ControlSample& /*sample*/) {}
  /// Every event (a stop, a restart, a change of status, a robot fault).
  virtual void on_event(const SessionEvent& /*event*/) {}
};

struct SessionOptions {
  /// Called in this order; they outlive the run. Telemetry, video, the series recorder.
  std::vector<SessionObserver*> observers;
  bool realtime = false;                         ///< Pace the session to the steady clock (see the top).
  const std::atomic<bool>* interrupt = nullptr;  ///< When it becomes true the session ends at the next cycle.
  /// The robot (robot/plant.hpp), started at the task's first way point and outliving the run;
  /// null: the Bullet Panda in this process (robot/bullet_plant.hpp). A plant of its own runs in
  /// real time only. A fault that ends the session (robot::ends_session) ends it at that step,
  /// with EndReason::kRobotFault and an event naming the fault.
  robot::Plant* plant = nullptr;
  /// Keep the cycles and samples in SessionResult::series. False: they go to the observers only
  /// (a SeriesRecorder among them streams them to DIR/cycles.csv and DIR/control.csv), so a
  /// session's memory stays bounded however long it runs; the series then holds the events and
  /// the end.
  bool keep_series = true;
  /// Simulated clock only (late cycles of a real-time thread, injected): how late cycle n = 0, 1, …
  /// starts [s], rounded to whole control steps, >= 0. A late cycle runs at its due time plus
  /// that, on the measured state and the human of then, and the supervisor is told how late it
  /// is; the robot follows the previous reference meanwhile. Cycles that fall due in between run
  /// right after it, each as late as it then is (a thread catching up). Empty: every cycle on time.
  std::function<double(long cycle)> cycle_lateness_s;
};

/// Runs one session with `human` as the human source. The task's first way point is the start
/// configuration (at rest). Throws std::invalid_argument for a bad configuration or a way point
/// outside the joint limits.
SessionResult run_session(const robot::Model& model, const robot::WaypointTrajectory& task, const SessionConfig& config,
                          perception::HumanSource& human, const SessionOptions& options = {});

}  // namespace dynzone::session
