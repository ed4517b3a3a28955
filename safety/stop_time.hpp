#pragma once
// Stop-time planners (paper §3, §4.1): the shortest stop trajectory that keeps every joint torque
// within its limit.
//
// The stop trajectory is the quintic robot::stop_trajectory from the state the robot will have
// after the reaction time (t0 + t_r) to rest in t_s. Constraint (7), |tau_i(q_s(t), qd_s(t),
// qdd_s(t))| <= (1 - torque_margin) tau_max,i, is checked at K sample times t_k = t_s k / (K - 1), k = 0..K-1, with
// the total torque of eq. (8) (rigid body, gravity and friction).
//
// Approach 1 minimises w0 t_s + w1 |t_s - t_s,prev| (6) subject to (7) over
// [t_stop_min_s, t_stop_wc_s]. For w0 > w1 the optimum is the smallest feasible t_s; for w1 >= w0 it
// is t_s,prev whenever that is feasible and not below the smallest feasible t_s. solve_exact()
// exploits the problem's structure — one variable, and infeasible points are cheap to reject —
// in three steps:
//  1. a coarse scan of the interval from below; an infeasible point is rejected at its first
//     violated sample, starting from the sample that violated last (usually one RNEA call);
//  2. Newton steps from below: at an infeasible point, the violated torque ratio r and its exact
//     derivative dr/dt_s (forward-mode AD at that one sample) predict where r = 1; the point
//     tolerance_s/2 above the prediction is checked (infeasible: a new start for Newton, cheaply
//     rejected; feasible: the upper end of the bracket, all K samples checked once);
//  3. one check tolerance_s below that upper end, which after a good Newton step is infeasible and
//     rejected at its first violated sample, then bisection of whatever bracket remains.
// Every feasible verdict checks all K samples, so the answer is feasible by construction (the
// certificate) and lies within tolerance_s above the first feasibility boundary. A feasible
// island narrower than the scan step below that boundary would be missed;
// tests/safety/stop_time_test.cpp compares against a dense scan.
//
// Approach 2 (paper §4.1, after [22]): n tentative stop times linearly spaced up to t_s,wc; the
// first feasible one.
//
// When no feasible stop time exists within [t_stop_min_s, t_stop_wc_s], the paper's rule applies:
// t_s = t_stop_wc_s, with status kInfeasibleFallback.
//
// Real-time contract: no allocation, no exceptions, no I/O; one StopTimePlanner per thread.

#include "robot/model.hpp"
#include "robot/trajectory.hpp"

namespace dynzone::safety {

struct StopTimeParams {
  int num_samples = 50;        ///< K, sample times of constraint (7); >= 2.
  double t_stop_wc_s = 0.40;   ///< Worst-case stop time t_s,wc (paper §4.3); also the first t_s,prev.
  double t_stop_min_s = 0.01;  ///< Lower bound of the search, > 0.
  double w0 = 1.0;             ///< Weight of t_s in (6); > 0.
  double w1 = 0.1;             ///< Weight of |t_s - t_s,prev| in (6); >= 0.
  double tolerance_s = 1e-4;   ///< Bracket width at which the exact solver stops.
  int num_scan_points = 16;    ///< Coarse scan of the exact solver; >= 2.
  int num_tentative = 10;      ///< n of Approach 2; >= 1.
  robot::StopEnd stop_end = robot::StopEnd::kMinimumJerk;
  /// Stops are planned against (1 - torque_margin) tau_max, leaving the tracking controller's
  /// feedback room on top of the planned torque: the controller's PD term was measured asking up
  /// to 1.05 tau_max on stops planned exactly at the limit (docs/safety.md). In [0, 0.5].
  double torque_margin = 0.1;

  /// The torque limits stops are planned against: (1 - torque_margin) tau_max.
  robot::Vector7d planning_tau_max_Nm(const robot::Model& model) const { return (1.0 - torque_margin) * model.limits.tau_max_Nm; }

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

enum class StopTimeStatus {
  kOptimal,             ///< Approach 1: the optimum of (6)-(7) to tolerance_s.
  kFirstFeasible,       ///< Approach 2: the first feasible tentative stop time.
  kInfeasibleFallback,  ///< No feasible stop time in the search interval: t_s = t_stop_wc_s.
  kInvalidInput,        ///< Non-finite state: t_s = t_stop_wc_s (and the supervisor stops).
};
const char* to_string(StopTimeStatus status);

struct StopTimeResult {
  double t_stop_s = 0.0;
  StopTimeStatus status = StopTimeStatus::kInvalidInput;
  double max_torque_ratio = 0.0;  ///< max_k,i |tau_i| / tau_max,i at t_stop_s (<= 1 unless a fallback).
  int torque_evaluations = 0;     ///< RNEA calls spent.
};

class StopTimePlanner {
 public:
  /// Validates params (throws std::invalid_argument). The model must outlive the planner.
  StopTimePlanner(const robot::Model& model, const StopTimeParams& params);

  /// Approach 1. `start` is the state at t0 + t_r; t_prev_s the previous cycle's stop time.
  StopTimeResult solve_exact(const robot::JointState& start, double t_prev_s);
  /// Approach 2.
  StopTimeResult solve_tentative(const robot::JointState& start);

  /// max_k,i |tau_i(t_k)| / tau_max,i of the stop trajectory of duration t_stop_s (all K samples).
  double max_torque_ratio(const robot::JointState& start, double t_stop_s, int num_samples);
  /// True when every one of the K samples is within limits; stops at the first violation.
  bool feasible(const robot::JointState& start, double t_stop_s);

  const StopTimeParams& params() const { return params_; }
  int evaluations() const { return evaluations_; }

 private:
  /// Largest torque ratio over the K samples, which sample and joint attain it, when feasible.
  struct Verdict {
    bool feasible = false;
    double ratio = 0.0;
    int sample = 0;
    int joint = 0;
  };
  Verdict check(const robot::JointState& start, double t_stop_s);
  /// d/dt_s of |tau_joint| / tau_max at a fixed sample (fraction k / (K - 1) of the stop).
  double ratio_slope(const robot::JointState& start, double t_stop_s, int sample, int joint);

  const robot::Model& model_;
  StopTimeParams params_;
  robot::Vector7d tau_max_Nm_;  // the planning limits
  int hint_sample_ = 0;         // the sample that violated last: checked first
  int evaluations_ = 0;
};

}  // namespace dynzone::safety
