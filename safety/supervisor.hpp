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
// Fail closed: a non-finite or out-of-range robot state, human data that is invalid or older than
// max_human_age_s, a stop-time solver error or a missed deadline each have a named CycleStatus and
// stop the robot (or keep it stopped). No feasible stop time is not an error: the paper's rule uses
// t_s,wc, and the status says kSolverFallback.
//
// Real-time contract: step() does not allocate, throw or do I/O with the `exact` solver (Approaches
// 1 and 2) and with Approach 3; the `ipopt` solver allocates inside Ipopt. One instance per thread.

#include "robot/model.hpp"
#include "robot/trajectory.hpp"
#include "safety/ipopt_stop_time.hpp"
#include "safety/separation.hpp"
#include "safety/static_zones.hpp"
#include "safety/stop_time.hpp"

#include <memory>

namespace dynzone::safety {

enum class Approach { kOptimized = 1, kTentative = 2, kStaticIso = 3 };

/// The reaction horizon in supervisor periods: a cycle at t0 sizes its zones for a stop that
/// starts at t0 + kReactionHorizonPeriods t_r (see the top and docs/safety.md); Approach 3's static
/// zones use the same horizon in place of t_r.
inline constexpr double kReactionHorizonPeriods = 2.0;
enum class StopSolver { kExact, kIpopt };
const char* to_string(Approach approach);
const char* to_string(StopSolver solver);

enum class SupervisorState { kTracking, kStopping, kStopped, kRestarting, kFinished };
const char* to_string(SupervisorState state);

enum class CycleStatus {
  kOk,
  kSolverFallback,   ///< No feasible stop time: t_s,wc used (paper's rule); not a stop by itself.
  kRobotInvalid,     ///< Measured robot state non-finite or outside the joint limits → stop.
  kHumanInvalid,     ///< Human capsules non-finite, negative radius or a bad count → stop.
  kHumanStale,       ///< Newest human data older than max_human_age_s (or none yet) → stop.
  kSolverError,      ///< The stop-time solver could not evaluate the problem → stop.
  kDeadlineMissed,   ///< The cycle took longer than deadline_s (when enforced) → stop.
};
const char* to_string(CycleStatus status);
/// True for the statuses that force a stop.
bool forces_stop(CycleStatus status);

struct SupervisorParams {
  Approach approach = Approach::kOptimized;
  StopSolver solver = StopSolver::kExact;
  SeparationParams separation;
  StopTimeParams stop_time;
  IpoptOptions ipopt;
  double max_human_age_s = 0.1;        ///< Older human data means "human unknown": stop.
  double q_limit_tolerance_rad = 1e-3; ///< Measured positions may exceed the limits by this much.
  bool enforce_deadline = false;       ///< Live: a cycle slower than deadline_s is a missed deadline.
  double deadline_s = 0.005;           ///< Usually t_r.

  /// Throws std::invalid_argument naming the first field out of range (all sub-structs too).
  void validate() const;
};

/// The human as the supervisor sees it this cycle.
struct HumanInput {
  HumanCapsules capsules;
  double age_s = 0.0;      ///< Age of the newest data; its reach grows by v_h * age.
  bool known = false;      ///< False until a source has delivered anything.
};

/// Everything one cycle decided and measured; telemetry and metrics read it.
struct CycleOutput {
  double t_s = 0.0;                     ///< Cycle time t0.
  SupervisorState state = SupervisorState::kTracking;
  CycleStatus status = CycleStatus::kOk;
  bool stop_engaged = false;            ///< This cycle engaged a stop (β = 0 from t0 + t_r).
  bool restart_engaged = false;         ///< This cycle engaged a restart.
  double t_stop_s = 0.0;                ///< Stop time of the zones.
  StopTimeStatus solver_status = StopTimeStatus::kOptimal;
  int solver_iterations = 0;            ///< Ipopt iterations, or torque evaluations of `exact`.
  double compute_time_s = 0.0;          ///< Wall-clock time of step() (not deterministic).
  double late_s = 0.0;                  ///< How late the cycle started (step()'s argument).
  Zones zones{};
  ZoneCheck check;
  int target_waypoint = 1;              ///< The way point the robot is heading for.
};

class Supervisor {
 public:
  /// The model and task must outlive the supervisor. Throws std::invalid_argument for bad params.
  Supervisor(const robot::Model& model, const robot::WaypointTrajectory& task, const SupervisorParams& params);
  ~Supervisor();

  /// One supervisor cycle at time t0_s (multiples of t_r), given the measured robot state and the
  /// human. Returns the cycle's output (valid until the next call). `late_s` is how late the cycle
  /// started on the wall clock (live only): with enforce_deadline, late_s + the cycle's own
  /// compute time beyond deadline_s is a missed deadline, so a late cycle stops like a slow one.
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
  void size_zones(double t0_s, const Ref& reference, const HumanInput& human);
  void engage_stop(double t0_s);

  const robot::Model& model_;
  const robot::WaypointTrajectory& task_;
  SupervisorParams params_;
  StopTimePlanner planner_;
  std::unique_ptr<IpoptStopTimeSolver> ipopt_;
  std::array<StaticZoneTerms, robot::kNumCapsules> static_zones_{};

  Ref current_, previous_;
  double switch_time_s_ = 0.0;    // reference() uses previous_ before this time
  robot::Quintic stop_, restart_, candidate_stop_, previous_candidate_stop_;
  Candidate candidate_, previous_candidate_;
  double t_prev_stop_s_ = 0.0;
  int target_waypoint_ = 1;
  CycleOutput out_;
};

}  // namespace dynzone::safety
