#pragma once
// The session runner (paper §4.3, Fig. 5): the Bullet Panda driven by joint torques, the tracking
// controller and a human source every control step dt (1 ms), the supervisor every t_r (5 ms),
// until the supervisor finds the task finished. `sim` feeds it the simulated human, `replay` a
// recorded session, `live` skeletons arriving over LCM (sim/human_source.hpp); nothing else
// differs.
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
// (about 1 MB per second of session, resident only as it is written), or the series is streamed to
// disk (SessionOptions::recorder) and not kept; only events, which are rare, allocate their text.
// The metrics are accumulated as the session runs (MetricsAccumulator), and observers see them. Not thread-safe with the Ipopt solver
// (MUMPS); run simulations in separate processes (sim/campaign.hpp).

#include "robot/model.hpp"
#include "robot/plant.hpp"
#include "robot/tracking_controller.hpp"
#include "robot/trajectory.hpp"
#include "safety/supervisor.hpp"
#include "sim/human_source.hpp"
#include "sim/metrics.hpp"
#include "sim/simulated_human.hpp"

#include <atomic>
#include <functional>
#include <string>

namespace dynzone::sim {

class SeriesRecorder;

struct SimConfig {
  safety::SupervisorParams supervisor;
  robot::TrackingControllerParams controller;
  HumanParams human;
  MetricsParams metrics;
  double dt_s = 1e-3;         ///< Plant and controller step (paper §4.3); t_r must be a whole multiple.
  double max_time_s = 300.0;  ///< The run gives up (finished = false) after this simulated time.

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

struct SimResult {
  TimeSeries series;
  SimMetrics metrics;
  double wall_time_s = 0.0;  ///< Wall-clock time of the run (not deterministic).
};

/// Watches a running session: telemetry, live video. Called on the runner's thread between
/// control steps, so an observer must be quick and must never block (queue, don't publish).
class SessionObserver {
 public:
  struct Cycle {
    const safety::CycleOutput& out;
    const robot::JointState& measured;
    const robot::JointState& reference;  ///< The reference at the cycle time.
    const robot::Vector7d& tau_Nm;       ///< The joint torque of the last control step (commanded in process, measured over LCM).
    const HumanObservation& human;
    const MetricsAccumulator& metrics;  ///< The session's running metrics, this cycle included.
  };
  virtual ~SessionObserver() = default;
  virtual void on_cycle(const Cycle& cycle) = 0;
  virtual void on_event(const SessionEvent& event) = 0;
};

struct SessionOptions {
  SessionObserver* observer = nullptr;           ///< Optional.
  bool realtime = false;                         ///< Pace the session to the steady clock (see the top).
  const std::atomic<bool>* interrupt = nullptr;  ///< When it becomes true the session ends at the next cycle.
  /// The robot (robot/plant.hpp), started at the task's first way point and outliving the run;
  /// null: the Bullet Panda in this process (robot/bullet_plant.hpp). A plant of its own runs in
  /// real time only. A fault that ends the session (robot::ends_session) ends it at that step,
  /// with EndReason::kRobotFault and an event naming the fault.
  robot::Plant* plant = nullptr;
  /// Real time only: the cycles and samples go to this recorder (sim/series_files.hpp: streamed to
  /// DIR/cycles.csv and DIR/control.csv) as they are made and are not kept, so the session's
  /// memory stays bounded; SimResult::series then holds the events and the end only. The caller
  /// finishes the recorder after the run. Null: the series is kept in memory.
  SeriesRecorder* recorder = nullptr;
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
SimResult run_session(const robot::Model& model, const robot::WaypointTrajectory& task, const SimConfig& config, HumanSource& human,
                      const SessionOptions& options = {});

/// Runs one simulation: run_session() with the simulated human of config.human. Also throws
/// std::invalid_argument for a simulated human with a point faster than the supervisor's v_h.
SimResult run_simulation(const robot::Model& model, const robot::WaypointTrajectory& task, const SimConfig& config);

}  // namespace dynzone::sim
