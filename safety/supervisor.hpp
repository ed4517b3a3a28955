#pragma once
// The supervisory controller of the paper (§3, Fig. 5). Every t_r it sizes the four safety zones
// for the chosen approach, runs the 4 x n intersection tests against the human capsules and
// decides β: keep tracking the current reference (the nominal way-point task, or a restart), or
// engage the stop trajectory after t_r. While stopping and stopped it keeps checking; once the
// zones are clear it engages the restart trajectory to the next way point, and after the restart
// the nominal task continues from that way point.
//
// The tracking controller follows reference(t), which switches at the times the supervisor
// decides (a stop begins at t0 + t_r, a restart at t0).
//
// Reaction horizon. A cycle at t0 decides for t0 + t_r; if it finds the zones clear, the robot
// keeps moving, and the earliest stop a *later* cycle can engage begins at t0 + 2 t_r. The zones of
// the cycle at t0 therefore cover the motion over [t0, t0 + 2 t_r] (S_r), a stop that starts at
// t0 + 2 t_r (S_s, t_s) and the human's approach over 2 t_r + t_s (S_h); when the next cycle
// detects a danger it engages exactly that stop. Sizing for a stop at t0 + t_r, as the paper's
// text reads, leaves one t_r uncovered: the simulation campaign found a contact that way.
//
// Lateness allowance. With late_allowance_s = a > 0 every stop a cycle at t0 engages begins at
// t0 + t_r + a instead of t0 + t_r, and the zones cover the motion over [t0, t0 + 2 t_r + a]: a cycle
// that starts late by up to a (timer jitter of a real-time thread) still engages exactly the stop
// the previous cycle's zones were sized for, so it need not brake. A cycle later than that (late_s
// + compute time > deadline_s + a, when deadlines are enforced) is a missed deadline: stop.
//
// Freshness. The human input carries two times: its age (capture of the newest data → now; the
// human's reach grows by v_h × age) and its gap (arrival of the newest list → now). A tracker's
// latency only enlarges the zones; the robot stops when the age exceeds max_human_age_s (the data
// is too old to be useful) or the gap exceeds max_human_gap_s (the tracker has gone quiet).
//
// Restart without chatter. Once a stop trajectory has ended the robot is "stopped" only when its
// measured joint speed is below standstill_qd_radps. While stopped, each cycle sizes the zones of
// the restart over its look-ahead: restart_lookahead_samples times from the restart's start to its
// peak speed (half its duration), each with the stop that would start there. The restart is
// engaged when every one of them clears the human by more than restart_margin_m, in every cycle of
// the last restart_dwell_s. The restart is the fastest of kRestartSlowdowns × the limit-based
// restart whose look-ahead is clear (a slower one has smaller zones). A restart never reaches its way point earlier than the interrupted
// nominal schedule would have (so T-TIME is never below the nominal task's duration).
//
// The first cycle. If the zones touch (or the input is bad) at the first cycle, the robot holds its
// start configuration: it starts stopped (a stop of duration 0), and starts through the restart
// rule above.
//
// Fail closed: a non-finite or out-of-range robot state, human data that is invalid, too old or
// gapped, a stop-time solver error or a missed deadline each have a named CycleStatus and stop the
// robot (or keep it stopped). No feasible stop time is not an error: the paper's rule uses t_s,wc,
// and the status says kSolverFallback. When Ipopt ends without a feasible point, the previous
// cycle's stop time is kept if it is still feasible, else the exact solver's certified answer is
// used (status kFirstFeasible); only when neither exists does t_s,wc apply.
//
// Real-time contract: step() does not allocate, throw or do I/O with the `exact` solver (Approaches
// 1 and 2) and with Approach 3; the `ipopt` solver allocates inside Ipopt. One instance per thread.

#include "robot/model.hpp"
#include "robot/trajectory.hpp"
#include "safety/ipopt_stop_time.hpp"
#include "core/human_input.hpp"
#include "safety/separation.hpp"
#include "safety/static_zones.hpp"
#include "safety/stop_time.hpp"

#include <array>
#include <memory>

namespace dynzone::safety {

enum class Approach { kOptimized = 1, kTentative = 2, kStaticIso = 3 };

/// The reaction horizon in supervisor periods: a cycle at t0 sizes its zones for a stop that
/// starts at t0 + kReactionHorizonPeriods t_r + late_allowance_s (see the top and docs/safety.md);
/// Approach 3's static zones use the same horizon in place of t_r.
inline constexpr double kReactionHorizonPeriods = 2.0;
/// Durations tried for a restart, as multiples of the fastest (limit-based) one.
inline constexpr std::array<double, 5> kRestartSlowdowns{1.0, 1.5, 2.0, 3.0, 4.0};
enum class StopSolver { kExact, kIpopt };
const char* to_string(Approach approach);
const char* to_string(StopSolver solver);
/// The speed the zones use by default: the directed speed (9) for Approaches 1 and 3, the
/// undirected end-cap speed for Approach 2 (the paper presents the directed speed as Approach 1's
/// contribution over the tentative stop times of [22]).
DirectedSpeed default_directed_speed(Approach approach);

enum class SupervisorState { kTracking, kStopping, kStopped, kRestarting, kFinished };
const char* to_string(SupervisorState state);

enum class CycleStatus {
  kOk,
  kSolverFallback,  ///< No feasible stop time: t_s,wc used (paper's rule); not a stop by itself.
  kRobotInvalid,    ///< Measured robot state non-finite or outside the joint limits → stop.
  kHumanInvalid,    ///< Human capsules non-finite, negative radius, a bad count, or a source fault → stop.
  kHumanStale,      ///< No human data yet, data older than max_human_age_s or a gap over max_human_gap_s → stop.
  kSolverError,     ///< The stop-time solver could not evaluate the problem → stop.
  kDeadlineMissed,  ///< The cycle took longer than deadline_s (when enforced) → stop.
};
const char* to_string(CycleStatus status);
/// True for the statuses that force a stop.
bool forces_stop(CycleStatus status);

/// Which cycles count as a missed deadline (CycleStatus::kDeadlineMissed, a stop).
enum class DeadlineRule {
  kOff,                 ///< None (the simulated clock waits for every cycle).
  kLateness,            ///< late_s > deadline_s + late_allowance_s: simulated late cycles (deterministic).
  kLatenessAndCompute,  ///< late_s + the cycle's own compute time > deadline_s + late_allowance_s (live).
};

/// The tracking error bound the zones allow for by default (measured, docs/safety.md).
inline constexpr double kTrackingErrorBound_m = 0.002;

struct SupervisorParams {
  Approach approach = Approach::kOptimized;
  StopSolver solver = StopSolver::kExact;
  SeparationParams separation;
  StopTimeParams stop_time;
  IpoptOptions ipopt;
  StaticZoneShape static_zones = StaticZoneShape::kPerCapsule;  ///< Approach 3's zones.
  /// Human data whose capture lies further back means "human unknown": stop. 0.25 s admits a 30 Hz
  /// tracker with up to 150 ms latency and 2 missed frames (docs/safety.md).
  double max_human_age_s = 0.25;
  /// No new list for longer than this means "human unknown": stop (6 periods of a 30 Hz tracker).
  double max_human_gap_s = 0.2;
  double q_limit_tolerance_rad = 1e-3;         ///< Measured positions may exceed the limits by this much.
  DeadlineRule deadline = DeadlineRule::kOff;  ///< See DeadlineRule; live uses kLatenessAndCompute.
  double deadline_s = 0.005;                   ///< Usually t_r.
  double late_allowance_s = 0.0;               ///< Cycle lateness the zones are sized for (see the top); >= 0.
  /// The zones are sized on the reference; the arm is where the tracking controller got it, within
  /// this much (largest capsule end-point error measured in the campaigns, docs/safety.md). Added to ξ.
  double tracking_error_m = kTrackingErrorBound_m;
  double standstill_qd_radps = 0.01;  ///< |qd| below which a robot whose stop has ended is stopped.
  double restart_dwell_s = 0.1;       ///< The restart look-ahead must be clear this long (3 frames of a 30 Hz tracker).
  double restart_margin_m = 0.05;     ///< ... by this clearance (tracker noise + one 30 Hz frame at v_h).
  int restart_lookahead_samples = 5;  ///< Times from the restart's start to its peak speed; >= 1.

  /// Throws std::invalid_argument naming the first field out of range (all sub-structs too).
  void validate() const;
};

/// Everything one cycle decided and measured; telemetry and metrics read it.
struct CycleOutput {
  double t_s = 0.0;  ///< Cycle time t0.
  SupervisorState state = SupervisorState::kTracking;
  CycleStatus status = CycleStatus::kOk;
  bool stop_engaged = false;     ///< This cycle engaged a stop (β = 0 from stop_start_s).
  bool restart_engaged = false;  ///< This cycle engaged a restart.
  double stop_start_s = 0.0;     ///< With stop_engaged: when the engaged stop begins.
  double stop_duration_s = 0.0;  ///< With stop_engaged: its duration (0: held at the start).
  double t_stop_s = 0.0;         ///< Stop time of the zones (the stop a later cycle may engage).
  StopTimeStatus solver_status = StopTimeStatus::kOptimal;
  int solver_iterations = 0;    ///< Ipopt iterations, or torque evaluations of `exact`.
  double compute_time_s = 0.0;  ///< Wall-clock time of step() (not deterministic).
  double late_s = 0.0;          ///< How late the cycle started (step()'s argument).
  Zones zones{};
  ZoneCheck check;
  int target_waypoint = 1;  ///< The way point the robot is heading for.
  /// The stop of this cycle's zones ends where the paper's rule puts it (q_s,f = q_s,i) because the
  /// configured free end would leave a joint limit or make the arm collide with itself.
  bool stop_end_changed = false;
  bool restart_self_collision = false;  ///< Stopped: the restart was refused, it would collide with itself.
};

class Supervisor {
 public:
  /// The model and task must outlive the supervisor. Throws std::invalid_argument for bad params.
  Supervisor(const robot::Model& model, const robot::WaypointTrajectory& task, const SupervisorParams& params);
  ~Supervisor();

  /// One supervisor cycle at time t0_s (multiples of t_r), given the measured robot state and the
  /// human. Returns the cycle's output (valid until the next call). `late_s` is how late the cycle
  /// started (the wall clock live, injected late cycles in simulation): beyond the deadline rule's
  /// limit it is a missed deadline, so a late cycle stops like a slow one.
  const CycleOutput& step(double t0_s, const robot::JointState& measured, const HumanInput& human, double late_s = 0.0);

  /// The reference the tracking controller follows at time t_s.
  robot::JointState reference(double t_s) const;

  SupervisorState state() const { return out_.state; }
  const SupervisorParams& params() const { return params_; }

 private:
  enum class RefKind { kNominal, kStop, kRestart };
  struct Ref {
    RefKind kind = RefKind::kNominal;
    double t_start_s = 0.0;
  };
  TrajectoryView view(const Ref& ref) const;
  /// A stop the zones were sized for: on which reference, starting when.
  struct Candidate {
    bool valid = false;
    Ref reference;
    double t_start_s = 0.0;
  };
  StopTimeResult plan_stop(const robot::JointState& start);
  /// The stop of r.t_stop_s from `start` by the configured end rule, or, where that one would leave
  /// the joint limits or collide with itself, the stop to q_s,i replanned for its own feasible
  /// time (r updated) if that one does not.
  robot::Quintic admissible_stop(const robot::JointState& start, StopTimeResult& r);
  /// Within the joint limits and free of self-collision at num_path_checks samples (the start too).
  bool admissible(const robot::Quintic& q) const;
  void size_zones(double t0_s, const Ref& reference, const HumanInput& human);
  /// Is the restart (restart_ from t0) clear over its look-ahead by restart_margin_m? `tightest`
  /// receives the check of the sample with the least clearance.
  bool lookahead_clear(double t0_s, const HumanInput& human, ZoneCheck& tightest);
  void engage_stop(double t0_s);
  void hold(double t0_s, const robot::Vector7d& q_rad);
  /// Switches the reference to stop_ from t_begin_s and records the stop in the output.
  void begin_stop(double t_begin_s, SupervisorState state, double duration_s);
  double horizon_s() const;
  /// The separation terms of this cycle's zones: the reaction horizon, ξ plus the tracking error
  /// bound plus v_h × the human's age.
  SeparationParams zone_params(const HumanInput& human) const;

  const robot::Model& model_;
  const robot::WaypointTrajectory& task_;
  SupervisorParams params_;
  StopTimePlanner planner_;
  StopTimePlanner initial_end_planner_;  // the stops to q_s,i, where the free end is not admissible
  std::unique_ptr<IpoptStopTimeSolver> ipopt_;
  std::array<StaticZoneTerms, robot::kNumCapsules> static_zones_{};

  Ref current_, previous_;
  double switch_time_s_ = 0.0;  // reference() uses previous_ before this time
  robot::Quintic stop_, restart_, candidate_stop_, previous_candidate_stop_, lookahead_stop_;
  Candidate candidate_, previous_candidate_;
  double t_prev_stop_s_ = 0.0;
  int target_waypoint_ = 1;
  double nominal_start_s_ = 0.0;  // t_start_s of the nominal schedule a restart may not outrun
  double clear_since_s_ = 0.0;    // the restart look-ahead has been clear since then
  bool clear_ = false;
  bool first_cycle_ = true;
  CycleOutput out_;
};

}  // namespace dynzone::safety
