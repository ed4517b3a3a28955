#include "safety/supervisor.hpp"

#include "safety/task_generator.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dynzone::safety {
namespace {

bool finite(const robot::JointState& s) { return s.q_rad.allFinite() && s.qd_radps.allFinite() && s.qdd_radps2.allFinite(); }

CycleStatus check_inputs(const robot::Model& model, const SupervisorParams& p, const robot::JointState& measured, const HumanInput& human) {
  const robot::JointLimits& L = model.limits;
  const double tol = p.q_limit_tolerance_rad;
  if (!measured.q_rad.allFinite() || !measured.qd_radps.allFinite() || (measured.q_rad.array() < L.q_min_rad.array() - tol).any() ||
      (measured.q_rad.array() > L.q_max_rad.array() + tol).any() ||
      (measured.qd_radps.cwiseAbs().array() > 1.5 * L.qd_max_radps.array()).any())
    return CycleStatus::kRobotInvalid;
  if (human.known && human.fault != HumanFault::kNone) return CycleStatus::kHumanInvalid;
  if (!human.known || !(human.age_s <= p.max_human_age_s) || !(human.gap_s <= p.max_human_gap_s)) return CycleStatus::kHumanStale;
  if (human.capsules.count < 0 || human.capsules.count > kMaxHumanCapsules) return CycleStatus::kHumanInvalid;
  for (int h = 0; h < human.capsules.count; ++h)
    if (!human.capsules.capsules[h].valid()) return CycleStatus::kHumanInvalid;
  if (!(human.age_s >= 0.0) || !(human.gap_s >= 0.0)) return CycleStatus::kHumanInvalid;
  return CycleStatus::kOk;
}

}  // namespace

const char* to_string(Approach approach) {
  switch (approach) {
    case Approach::kOptimized:
      return "1";
    case Approach::kTentative:
      return "2";
    case Approach::kStaticIso:
      return "3";
  }
  return "?";
}

DirectedSpeed default_directed_speed(Approach approach) {
  return approach == Approach::kTentative ? DirectedSpeed::kUndirected : DirectedSpeed::kEndCaps;
}

const char* to_string(StopSolver solver) { return solver == StopSolver::kExact ? "exact" : "ipopt"; }

const char* to_string(SupervisorState state) {
  switch (state) {
    case SupervisorState::kTracking:
      return "tracking";
    case SupervisorState::kStopping:
      return "stopping";
    case SupervisorState::kStopped:
      return "stopped";
    case SupervisorState::kRestarting:
      return "restarting";
    case SupervisorState::kFinished:
      return "finished";
  }
  return "unknown";
}

const char* to_string(CycleStatus status) {
  switch (status) {
    case CycleStatus::kOk:
      return "ok";
    case CycleStatus::kSolverFallback:
      return "solver_fallback";
    case CycleStatus::kRobotInvalid:
      return "robot_invalid";
    case CycleStatus::kHumanInvalid:
      return "human_invalid";
    case CycleStatus::kHumanStale:
      return "human_stale";
    case CycleStatus::kSolverError:
      return "solver_error";
    case CycleStatus::kDeadlineMissed:
      return "deadline_missed";
  }
  return "unknown";
}

bool forces_stop(CycleStatus status) { return status != CycleStatus::kOk && status != CycleStatus::kSolverFallback; }

void SupervisorParams::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (approach != Approach::kOptimized && approach != Approach::kTentative && approach != Approach::kStaticIso)
    fail("approach must be 1, 2 or 3");
  separation.validate();
  stop_time.validate();
  if (ipopt.max_iterations < 1) fail("ipopt.max_iterations = " + std::to_string(ipopt.max_iterations) + " must be >= 1");
  if (!(max_human_age_s > 0.0) || !std::isfinite(max_human_age_s))
    fail("max_human_age_s = " + std::to_string(max_human_age_s) + " must be > 0");
  if (!(max_human_gap_s > 0.0) || !std::isfinite(max_human_gap_s))
    fail("max_human_gap_s = " + std::to_string(max_human_gap_s) + " must be > 0");
  if (!(late_allowance_s >= 0.0) || !(late_allowance_s <= 1.0))
    fail("late_allowance_s = " + std::to_string(late_allowance_s) + " must be in [0, 1]");
  if (!(standstill_qd_radps > 0.0) || !std::isfinite(standstill_qd_radps))
    fail("standstill_qd_radps = " + std::to_string(standstill_qd_radps) + " must be > 0");
  if (!(restart_dwell_s >= 0.0) || !std::isfinite(restart_dwell_s))
    fail("restart_dwell_s = " + std::to_string(restart_dwell_s) + " must be >= 0");
  if (!(restart_margin_m >= 0.0) || !std::isfinite(restart_margin_m))
    fail("restart_margin_m = " + std::to_string(restart_margin_m) + " must be >= 0");
  if (!(tracking_error_m >= 0.0) || !(tracking_error_m <= 0.1))
    fail("tracking_error_m = " + std::to_string(tracking_error_m) + " must be in [0, 0.1]");
  if (restart_lookahead_samples < 1) fail("restart_lookahead_samples = " + std::to_string(restart_lookahead_samples) + " must be >= 1");
  if (!(q_limit_tolerance_rad >= 0.0)) fail("q_limit_tolerance_rad = " + std::to_string(q_limit_tolerance_rad) + " must be >= 0");
  if (!(deadline_s > 0.0)) fail("deadline_s = " + std::to_string(deadline_s) + " must be > 0");
}

Supervisor::Supervisor(const robot::Model& model, const robot::WaypointTrajectory& task, const SupervisorParams& params)
    : model_(model), task_(task), params_(params), planner_(model, params.stop_time), initial_end_planner_(model, [&] {
        StopTimeParams p = params.stop_time;
        p.stop_end = robot::StopEnd::kInitial;
        return p;
      }()) {
  params_.validate();
  if (params_.approach == Approach::kOptimized && params_.solver == StopSolver::kIpopt)
    ipopt_ = std::make_unique<IpoptStopTimeSolver>(model, params_.stop_time, params_.ipopt);
  if (params_.approach == Approach::kStaticIso) {
    SeparationParams sep = params_.separation;
    sep.t_reaction_s = horizon_s();
    static_zones_ = static_zones(model, sep, params_.stop_time.t_stop_wc_s, 20000, 1, params_.static_zones);
  }
  t_prev_stop_s_ = params_.stop_time.t_stop_wc_s;
  // Until the first cycle the reference is the nominal task from its start.
  out_.target_waypoint = 1;
}

Supervisor::~Supervisor() = default;

SeparationParams Supervisor::zone_params(const HumanInput& human) const {
  SeparationParams sep = params_.separation;
  sep.t_reaction_s = horizon_s();
  sep.xi_m += params_.tracking_error_m;
  // The human may have moved since its data was taken: its reach grows by v_h * age.
  if (std::isfinite(human.age_s) && human.age_s > 0.0) sep.xi_m += sep.v_human_mps * human.age_s;
  return sep;
}

double Supervisor::horizon_s() const { return kReactionHorizonPeriods * params_.separation.t_reaction_s + params_.late_allowance_s; }

TrajectoryView Supervisor::view(const Ref& ref) const {
  switch (ref.kind) {
    case RefKind::kStop:
      return TrajectoryView{&stop_, nullptr, ref.t_start_s};
    case RefKind::kRestart:
      return TrajectoryView{&restart_, nullptr, ref.t_start_s};
    case RefKind::kNominal:
      break;
  }
  return TrajectoryView{nullptr, &task_, ref.t_start_s};
}

robot::JointState Supervisor::reference(double t_s) const { return view(t_s < switch_time_s_ ? previous_ : current_).at(t_s); }

StopTimeResult Supervisor::plan_stop(const robot::JointState& start) {
  StopTimeResult r;
  out_.solver_iterations = 0;
  switch (params_.approach) {
    case Approach::kOptimized:
      if (ipopt_) {
        r = ipopt_->solve(start, t_prev_stop_s_, &out_.solver_iterations);
        // Before the paper's worst case: the previous cycle's stop time, if it still passes the check.
        if (r.status == StopTimeStatus::kInfeasibleFallback && t_prev_stop_s_ < r.t_stop_s && planner_.feasible(start, t_prev_stop_s_)) {
          r.t_stop_s = t_prev_stop_s_;
          r.status = StopTimeStatus::kOptimal;
        }
        // Ipopt not finding a feasible point does not mean there is none: the exact solver's
        // certified answer, where it has one, before the worst case.
        if (r.status == StopTimeStatus::kInfeasibleFallback) {
          const StopTimeResult certified = planner_.solve_exact(start, t_prev_stop_s_);
          if (certified.status == StopTimeStatus::kOptimal)
            r = StopTimeResult{certified.t_stop_s, StopTimeStatus::kFirstFeasible, certified.max_torque_ratio,
                               certified.torque_evaluations};
        }
      } else {
        r = planner_.solve_exact(start, t_prev_stop_s_);
        out_.solver_iterations = r.torque_evaluations;
      }
      break;
    case Approach::kTentative:
      r = planner_.solve_tentative(start);
      out_.solver_iterations = r.torque_evaluations;
      break;
    case Approach::kStaticIso:
      r.t_stop_s = params_.stop_time.t_stop_wc_s;
      r.status = StopTimeStatus::kOptimal;
      break;
  }
  if (r.status != StopTimeStatus::kInvalidInput) t_prev_stop_s_ = r.t_stop_s;
  return r;
}

bool Supervisor::admissible(const robot::Quintic& q) const {
  constexpr int kChecks = 8;
  const robot::JointLimits& L = model_.limits;
  const double tol = params_.q_limit_tolerance_rad;
  for (int k = 0; k <= kChecks; ++k) {
    const robot::Vector7d p = q.at(q.duration_s() * k / kChecks).q_rad;
    if ((p.array() < L.q_min_rad.array() - tol).any() || (p.array() > L.q_max_rad.array() + tol).any()) return false;
    if (!self_collision_free(model_, p)) return false;
  }
  return true;
}

robot::Quintic Supervisor::admissible_stop(const robot::JointState& start, StopTimeResult& r) {
  const robot::JointState s = finite(start) ? start : robot::JointState{};
  robot::Quintic stop = robot::stop_trajectory(s, r.t_stop_s, params_.stop_time.stop_end);
  // Only a stop that can do better is worth changing: from a start that itself collides nothing can.
  if (params_.stop_time.stop_end == robot::StopEnd::kInitial || !finite(start) || admissible(stop) ||
      !self_collision_free(model_, start.q_rad))
    return stop;
  StopTimeResult alt;
  switch (params_.approach) {
    case Approach::kOptimized:
      alt = initial_end_planner_.solve_exact(start, params_.stop_time.t_stop_wc_s);
      break;
    case Approach::kTentative:
      alt = initial_end_planner_.solve_tentative(start);
      break;
    case Approach::kStaticIso:
      alt = r;
      break;
  }
  robot::Quintic other = robot::stop_trajectory(s, alt.t_stop_s, robot::StopEnd::kInitial);
  if (!admissible(other)) return stop;
  alt.torque_evaluations += r.torque_evaluations;
  r = alt;
  out_.stop_end_changed = true;
  return other;
}

void Supervisor::size_zones(double t0_s, const Ref& reference, const HumanInput& human) {
  const TrajectoryView ref = view(reference);
  const double horizon_s = this->horizon_s();
  const robot::JointState start = ref.at(t0_s + horizon_s);
  StopTimeResult stop = plan_stop(start);
  candidate_stop_ = admissible_stop(start, stop);
  out_.t_stop_s = stop.t_stop_s;
  out_.solver_status = stop.status;
  if (stop.status == StopTimeStatus::kInvalidInput && out_.status == CycleStatus::kOk) out_.status = CycleStatus::kSolverError;
  if (stop.status == StopTimeStatus::kInfeasibleFallback && out_.status == CycleStatus::kOk) out_.status = CycleStatus::kSolverFallback;
  candidate_ = Candidate{true, reference, t0_s + horizon_s};

  const SeparationParams sep = zone_params(human);
  if (params_.approach == Approach::kStaticIso) {
    const robot::RobotCapsules caps = robot::robot_capsules(model_, robot::forward_kinematics(model_, ref.at(t0_s).q_rad));
    for (int k = 0; k < robot::kNumCapsules; ++k) {
      const StaticZoneTerms& s = static_zones_[k];
      ZoneTerms& z = out_.zones[k];
      z = ZoneTerms{Capsule{caps[k].axis, 0.0}, s.r_v_m, s.S_r_m, s.S_s_m, s.S_h_m, 0.0};
      z.r_sz_m = s.r_sz_m + (sep.xi_m - params_.separation.xi_m);
      z.zone.radius_m = z.r_sz_m;
    }
  } else {
    out_.zones = compute_zones(model_, sep, ref, t0_s, candidate_stop_, stop.t_stop_s, params_.stop_time.num_samples, human.capsules);
  }
  out_.check = check_zones(out_.zones, human.capsules);
}

void Supervisor::engage_stop(double t0_s) {
  // The stop the previous cycle's zones were sized for starts at t0 + t_r + late allowance on this
  // very reference; engage it. Without one (a reference that changed) plan a stop from there.
  const double t_begin = t0_s + params_.separation.t_reaction_s + params_.late_allowance_s;
  const bool covered = previous_candidate_.valid && previous_candidate_.reference.kind == current_.kind &&
                       previous_candidate_.reference.t_start_s == current_.t_start_s &&
                       std::abs(previous_candidate_.t_start_s - t_begin) < 1e-9;
  if (covered) {
    stop_ = previous_candidate_stop_;
  } else {
    const robot::JointState start = view(current_).at(t_begin);
    StopTimeResult r = planner_.solve_exact(start, params_.stop_time.t_stop_wc_s);
    stop_ = admissible_stop(start, r);
  }
  begin_stop(t_begin, SupervisorState::kStopping, stop_.duration_s());
}

void Supervisor::begin_stop(double t_begin_s, SupervisorState state, double duration_s) {
  previous_ = current_;
  current_ = Ref{RefKind::kStop, t_begin_s};
  switch_time_s_ = t_begin_s;
  out_.state = state;
  out_.stop_engaged = true;
  out_.stop_start_s = t_begin_s;
  out_.stop_duration_s = duration_s;
  clear_ = false;
}

void Supervisor::hold(double t0_s, const robot::Vector7d& q_rad) {
  robot::JointState rest;
  rest.q_rad = q_rad;
  stop_ = robot::stop_trajectory(rest, params_.stop_time.t_stop_min_s, robot::StopEnd::kInitial);
  begin_stop(t0_s, SupervisorState::kStopped, 0.0);
}

bool Supervisor::lookahead_clear(double t0_s, const HumanInput& human, ZoneCheck& tightest) {
  // Predictions: the exact planner (or Approach 2's tentative times, or 3's static zones) at each
  // sample, without touching the previous cycle's stop time.
  const TrajectoryView ref = view(Ref{RefKind::kRestart, t0_s});
  const int n = params_.restart_lookahead_samples;
  const SeparationParams sep = zone_params(human);
  tightest = ZoneCheck{};
  tightest.zone_clearance_m = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    const double t = n > 1 ? t0_s + 0.5 * restart_.duration_s() * j / (n - 1) : t0_s;
    ZoneCheck check;
    if (params_.approach == Approach::kStaticIso) {
      const robot::RobotCapsules caps = robot::robot_capsules(model_, robot::forward_kinematics(model_, ref.at(t).q_rad));
      Zones zones;
      for (int k = 0; k < robot::kNumCapsules; ++k) {
        const StaticZoneTerms& z = static_zones_[k];
        const double r = z.r_sz_m + (sep.xi_m - params_.separation.xi_m);
        zones[k] = ZoneTerms{Capsule{caps[k].axis, r}, z.r_v_m, z.S_r_m, z.S_s_m, z.S_h_m, r};
      }
      check = check_zones(zones, human.capsules);
    } else {
      const robot::JointState start = ref.at(t + sep.t_reaction_s);
      StopTimeResult stop = params_.approach == Approach::kTentative ? planner_.solve_tentative(start)
                                                                     : planner_.solve_exact(start, params_.stop_time.t_stop_wc_s);
      const bool changed = out_.stop_end_changed;  // a prediction's choice is not this cycle's
      lookahead_stop_ = admissible_stop(start, stop);
      out_.stop_end_changed = changed;
      const Zones zones = compute_zones(model_, sep, ref, t, lookahead_stop_, stop.t_stop_s, params_.stop_time.num_samples, human.capsules);
      check = check_zones(zones, human.capsules);
    }
    if (check.intersect || !(check.zone_clearance_m >= tightest.zone_clearance_m)) tightest = check;
    if (check.intersect || !(check.zone_clearance_m > params_.restart_margin_m)) return false;
  }
  return true;
}

const CycleOutput& Supervisor::step(double t0_s, const robot::JointState& measured, const HumanInput& human, double late_s) {
  const auto t_begin = std::chrono::steady_clock::now();
  const SupervisorState before = out_.state;
  out_.zones = Zones{};
  out_.check = ZoneCheck{};
  out_.t_s = t0_s;
  out_.state = before;
  out_.status = check_inputs(model_, params_, measured, human);
  out_.stop_engaged = out_.restart_engaged = false;
  out_.stop_start_s = out_.stop_duration_s = 0.0;
  out_.t_stop_s = 0.0;
  out_.stop_end_changed = out_.restart_self_collision = false;
  out_.solver_status = StopTimeStatus::kOptimal;
  out_.solver_iterations = 0;
  const double t_wp = task_.t_wp_s();
  const int n_waypoints = static_cast<int>(task_.waypoints().size()) - 1;

  // Transitions whose time has come.
  if (out_.state == SupervisorState::kStopping && t0_s >= current_.t_start_s + stop_.duration_s() &&
      measured.qd_radps.norm() < params_.standstill_qd_radps)
    out_.state = SupervisorState::kStopped;
  if (out_.state == SupervisorState::kRestarting && t0_s >= current_.t_start_s + restart_.duration_s()) {
    // Arrived at the way point: the nominal task continues from it.
    const double t_arrival = current_.t_start_s + restart_.duration_s();
    previous_ = current_;
    current_ = Ref{RefKind::kNominal, t_arrival - target_waypoint_ * t_wp};
    nominal_start_s_ = current_.t_start_s;
    switch_time_s_ = t_arrival;
    out_.state = SupervisorState::kTracking;
  }
  if (out_.state == SupervisorState::kTracking) {
    const double task_time = t0_s - current_.t_start_s;
    if (task_time >= task_.duration_s())
      out_.state = SupervisorState::kFinished;
    else
      target_waypoint_ = task_.target_waypoint(task_time);
  }

  const bool forced = forces_stop(out_.status);
  previous_candidate_ = candidate_;
  previous_candidate_stop_ = candidate_stop_;
  candidate_.valid = false;
  switch (out_.state) {
    case SupervisorState::kTracking:
    case SupervisorState::kRestarting:
      size_zones(t0_s, current_, human);
      if (forced || forces_stop(out_.status) || out_.check.intersect) {
        // At the first cycle the robot is still at its start: hold it there instead of braking
        // from a motion it has not begun.
        if (first_cycle_)
          hold(t0_s, view(current_).at(t0_s).q_rad);
        else
          engage_stop(t0_s);
      }
      break;
    case SupervisorState::kStopping:
    case SupervisorState::kFinished:
      size_zones(t0_s, current_, human);
      break;
    case SupervisorState::kStopped: {
      // Would the restart be safe over its look-ahead, for long enough? Engage it then.
      const robot::Vector7d q_here = view(current_).at(t0_s).q_rad;
      const int target = std::min(target_waypoint_, n_waypoints);
      // Never arrive before the interrupted nominal schedule would have.
      const double not_before_s = nominal_start_s_ + target * t_wp - t0_s;
      const robot::Quintic fastest = robot::restart_trajectory(model_, q_here, task_.waypoints()[target], std::max(0.01, not_before_s));
      // The fastest restart whose look-ahead is clear: a slower one has smaller zones, so the robot
      // can creep past a person standing near its path instead of restarting and stopping again.
      // The zones at the same point of the path shrink with the speed, so the slowest restart is
      // tried first: if it is not clear, none is (one look-ahead while a person blocks the arm).
      auto try_restart = [&](double slowdown, ZoneCheck& check) {
        restart_ = robot::restart_trajectory(model_, q_here, task_.waypoints()[target], slowdown * fastest.duration_s());
        return lookahead_clear(t0_s, human, check);
      };
      ZoneCheck tightest;
      bool clear = try_restart(kRestartSlowdowns.back(), tightest);
      if (clear) {
        ZoneCheck unused;
        for (size_t k = 0; k + 1 < kRestartSlowdowns.size(); ++k)
          if (try_restart(kRestartSlowdowns[k], unused))
            break;
          else if (k + 2 == kRestartSlowdowns.size())
            try_restart(kRestartSlowdowns.back(), unused);
      }
      // A restart that would make the arm collide with itself is refused (the arm stays stopped).
      if (clear && !admissible(restart_)) {
        clear = false;
        out_.restart_self_collision = true;
      }
      // This cycle's own zones for the restart chosen (the configured solver), with the margin.
      size_zones(t0_s, Ref{RefKind::kRestart, t0_s}, human);
      clear =
          clear && !out_.check.intersect && out_.check.zone_clearance_m > params_.restart_margin_m && !forced && !forces_stop(out_.status);
      if (!clear && !out_.check.intersect && tightest.robot_capsule >= 0) {
        // Say what holds the robot: the tightest pair of the look-ahead.
        out_.check.robot_capsule = tightest.robot_capsule;
        out_.check.human_capsule = tightest.human_capsule;
        out_.check.zone_clearance_m = std::min(out_.check.zone_clearance_m, tightest.zone_clearance_m);
      }
      if (clear && !clear_) clear_since_s_ = t0_s;
      clear_ = clear;
      if (clear && t0_s - clear_since_s_ >= params_.restart_dwell_s - 1e-9) {
        previous_ = current_;
        current_ = Ref{RefKind::kRestart, t0_s};
        switch_time_s_ = t0_s;
        out_.state = SupervisorState::kRestarting;
        out_.restart_engaged = true;
      }
      break;
    }
  }
  out_.target_waypoint = target_waypoint_;

  out_.compute_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  out_.late_s = late_s;
  const double used_s = late_s + (params_.deadline == DeadlineRule::kLatenessAndCompute ? out_.compute_time_s : 0.0);
  if (params_.deadline != DeadlineRule::kOff && !(used_s <= params_.deadline_s + params_.late_allowance_s)) {
    // A late decision is no decision: stop, or undo a restart this cycle engaged.
    if (out_.status == CycleStatus::kOk || out_.status == CycleStatus::kSolverFallback) out_.status = CycleStatus::kDeadlineMissed;
    if (out_.restart_engaged) {
      current_ = previous_;
      switch_time_s_ = t0_s;
      out_.state = SupervisorState::kStopped;
      out_.restart_engaged = false;
      clear_ = false;
    } else if (out_.state == SupervisorState::kTracking || out_.state == SupervisorState::kRestarting) {
      if (first_cycle_)
        hold(t0_s, view(current_).at(t0_s).q_rad);
      else
        engage_stop(t0_s);
    }
  }
  first_cycle_ = false;
  return out_;
}

}  // namespace dynzone::safety
