#include "safety/supervisor.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dynzone::safety {
namespace {

bool finite(const robot::JointState& s) {
  return s.q_rad.allFinite() && s.qd_radps.allFinite() && s.qdd_radps2.allFinite();
}

CycleStatus check_inputs(const robot::Model& model, const SupervisorParams& p, const robot::JointState& measured,
                         const HumanInput& human) {
  const robot::JointLimits& L = model.limits;
  const double tol = p.q_limit_tolerance_rad;
  if (!measured.q_rad.allFinite() || !measured.qd_radps.allFinite() ||
      (measured.q_rad.array() < L.q_min_rad.array() - tol).any() || (measured.q_rad.array() > L.q_max_rad.array() + tol).any() ||
      (measured.qd_radps.cwiseAbs().array() > 1.5 * L.qd_max_radps.array()).any())
    return CycleStatus::kRobotInvalid;
  if (!human.known || !(human.age_s <= p.max_human_age_s)) return CycleStatus::kHumanStale;
  if (human.capsules.count < 0 || human.capsules.count > kMaxHumanCapsules) return CycleStatus::kHumanInvalid;
  for (int h = 0; h < human.capsules.count; ++h)
    if (!human.capsules.capsules[h].valid()) return CycleStatus::kHumanInvalid;
  if (!(human.age_s >= 0.0)) return CycleStatus::kHumanInvalid;
  return CycleStatus::kOk;
}

}  // namespace

const char* to_string(Approach approach) {
  switch (approach) {
    case Approach::kOptimized: return "1";
    case Approach::kTentative: return "2";
    case Approach::kStaticIso: return "3";
  }
  return "?";
}

const char* to_string(StopSolver solver) { return solver == StopSolver::kExact ? "exact" : "ipopt"; }

const char* to_string(SupervisorState state) {
  switch (state) {
    case SupervisorState::kTracking: return "tracking";
    case SupervisorState::kStopping: return "stopping";
    case SupervisorState::kStopped: return "stopped";
    case SupervisorState::kRestarting: return "restarting";
    case SupervisorState::kFinished: return "finished";
  }
  return "unknown";
}

const char* to_string(CycleStatus status) {
  switch (status) {
    case CycleStatus::kOk: return "ok";
    case CycleStatus::kSolverFallback: return "solver_fallback";
    case CycleStatus::kRobotInvalid: return "robot_invalid";
    case CycleStatus::kHumanInvalid: return "human_invalid";
    case CycleStatus::kHumanStale: return "human_stale";
    case CycleStatus::kSolverError: return "solver_error";
    case CycleStatus::kDeadlineMissed: return "deadline_missed";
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
  if (!(max_human_age_s > 0.0)) fail("max_human_age_s = " + std::to_string(max_human_age_s) + " must be > 0");
  if (!(q_limit_tolerance_rad >= 0.0)) fail("q_limit_tolerance_rad = " + std::to_string(q_limit_tolerance_rad) + " must be >= 0");
  if (!(deadline_s > 0.0)) fail("deadline_s = " + std::to_string(deadline_s) + " must be > 0");
}

Supervisor::Supervisor(const robot::Model& model, const robot::WaypointTrajectory& task, const SupervisorParams& params)
    : model_(model), task_(task), params_(params), planner_(model, params.stop_time) {
  params_.validate();
  if (params_.approach == Approach::kOptimized && params_.solver == StopSolver::kIpopt)
    ipopt_ = std::make_unique<IpoptStopTimeSolver>(model, params_.stop_time, params_.ipopt);
  if (params_.approach == Approach::kStaticIso) {
    SeparationParams sep = params_.separation;
    sep.t_reaction_s = kReactionHorizonPeriods * params_.separation.t_reaction_s;
    static_zones_ = static_zones(model, sep, params_.stop_time.t_stop_wc_s);
  }
  t_prev_stop_s_ = params_.stop_time.t_stop_wc_s;
  // Until the first cycle the reference is the nominal task from its start.
  out_.target_waypoint = 1;
}

Supervisor::~Supervisor() = default;

TrajectoryView Supervisor::view(const Ref& ref) const {
  switch (ref.kind) {
    case RefKind::kStop: return TrajectoryView{&stop_, nullptr, ref.t_start_s};
    case RefKind::kRestart: return TrajectoryView{&restart_, nullptr, ref.t_start_s};
    case RefKind::kNominal: break;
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

void Supervisor::size_zones(double t0_s, const Ref& reference, const HumanInput& human) {
  const TrajectoryView ref = view(reference);
  const double horizon_s = kReactionHorizonPeriods * params_.separation.t_reaction_s;
  const robot::JointState start = ref.at(t0_s + horizon_s);
  const StopTimeResult stop = plan_stop(start);
  out_.t_stop_s = stop.t_stop_s;
  out_.solver_status = stop.status;
  if (stop.status == StopTimeStatus::kInvalidInput && out_.status == CycleStatus::kOk) out_.status = CycleStatus::kSolverError;
  if (stop.status == StopTimeStatus::kInfeasibleFallback && out_.status == CycleStatus::kOk) out_.status = CycleStatus::kSolverFallback;
  candidate_stop_ = robot::stop_trajectory(finite(start) ? start : robot::JointState{}, stop.t_stop_s, params_.stop_time.stop_end);
  candidate_ = Candidate{true, reference, t0_s + horizon_s};

  // The human may have moved since its data was taken: its reach grows by v_h * age.
  SeparationParams sep = params_.separation;
  sep.t_reaction_s = horizon_s;
  if (std::isfinite(human.age_s) && human.age_s > 0.0) sep.xi_m += sep.v_human_mps * human.age_s;
  if (params_.approach == Approach::kStaticIso) {
    const robot::RobotCapsules caps = robot::robot_capsules(model_, robot::forward_kinematics(model_, ref.at(t0_s).q_rad));
    for (int k = 0; k < robot::kNumCapsules; ++k) {
      const StaticZoneTerms& s = static_zones_[k];
      ZoneTerms& z = out_.zones[k];
      z = ZoneTerms{Capsule{Segment{caps[k].a_Base_m, caps[k].b_Base_m}, 0.0}, s.r_v_m, s.S_r_m, s.S_s_m, s.S_h_m, 0.0};
      z.r_sz_m = s.r_sz_m + (sep.xi_m - params_.separation.xi_m);
      z.zone.radius_m = z.r_sz_m;
    }
  } else {
    out_.zones = compute_zones(model_, sep, ref, t0_s, candidate_stop_, stop.t_stop_s, params_.stop_time.num_samples,
                               human.capsules);
  }
  out_.check = check_zones(out_.zones, human.capsules);
}

void Supervisor::engage_stop(double t0_s) {
  const double t_r = params_.separation.t_reaction_s;
  // The stop the previous cycle's zones were sized for starts now + t_r on this very reference;
  // engage it. Without one (the first cycle, or a reference that changed) plan a stop from there.
  const bool covered = previous_candidate_.valid && previous_candidate_.reference.kind == current_.kind &&
                       previous_candidate_.reference.t_start_s == current_.t_start_s &&
                       std::abs(previous_candidate_.t_start_s - (t0_s + t_r)) < 1e-9;
  if (covered) {
    stop_ = previous_candidate_stop_;
  } else {
    const robot::JointState start = view(current_).at(t0_s + t_r);
    const StopTimeResult r = planner_.solve_exact(start, params_.stop_time.t_stop_wc_s);
    stop_ = robot::stop_trajectory(finite(start) ? start : robot::JointState{}, r.t_stop_s, params_.stop_time.stop_end);
  }
  previous_ = current_;
  current_ = Ref{RefKind::kStop, t0_s + t_r};
  switch_time_s_ = t0_s + t_r;
  out_.state = SupervisorState::kStopping;
  out_.stop_engaged = true;
}

const CycleOutput& Supervisor::step(double t0_s, const robot::JointState& measured, const HumanInput& human, double late_s) {
  const auto t_begin = std::chrono::steady_clock::now();
  const SupervisorState before = out_.state;
  out_ = CycleOutput{};
  out_.t_s = t0_s;
  out_.state = before;
  out_.status = check_inputs(model_, params_, measured, human);
  const double t_wp = task_.t_wp_s();
  const int n_waypoints = static_cast<int>(task_.waypoints().size()) - 1;

  // Transitions whose time has come.
  if (out_.state == SupervisorState::kStopping && t0_s >= current_.t_start_s + stop_.duration_s())
    out_.state = SupervisorState::kStopped;
  if (out_.state == SupervisorState::kRestarting && t0_s >= current_.t_start_s + restart_.duration_s()) {
    // Arrived at the way point: the nominal task continues from it.
    const double t_arrival = current_.t_start_s + restart_.duration_s();
    previous_ = current_;
    current_ = Ref{RefKind::kNominal, t_arrival - target_waypoint_ * t_wp};
    switch_time_s_ = t_arrival;
    out_.state = SupervisorState::kTracking;
  }
  if (out_.state == SupervisorState::kTracking) {
    const double task_time = t0_s - current_.t_start_s;
    if (task_time >= task_.duration_s()) out_.state = SupervisorState::kFinished;
    else target_waypoint_ = task_.target_waypoint(task_time);
  }

  const bool forced = forces_stop(out_.status);
  previous_candidate_ = candidate_;
  previous_candidate_stop_ = candidate_stop_;
  candidate_.valid = false;
  switch (out_.state) {
    case SupervisorState::kTracking:
    case SupervisorState::kRestarting:
      size_zones(t0_s, current_, human);
      if (forced || forces_stop(out_.status) || out_.check.intersect) engage_stop(t0_s);
      break;
    case SupervisorState::kStopping:
    case SupervisorState::kFinished:
      size_zones(t0_s, current_, human);
      break;
    case SupervisorState::kStopped: {
      // Would the restart be safe? Size the zones of its first cycle; engage it if they are clear.
      const robot::Vector7d q_here = view(current_).at(t0_s).q_rad;
      restart_ = robot::restart_trajectory(model_, q_here, task_.waypoints()[std::min(target_waypoint_, n_waypoints)]);
      const Ref candidate{RefKind::kRestart, t0_s};
      size_zones(t0_s, candidate, human);
      if (!forced && !forces_stop(out_.status) && !out_.check.intersect) {
        previous_ = current_;
        current_ = candidate;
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
  if (params_.enforce_deadline && !(late_s + out_.compute_time_s <= params_.deadline_s)) {
    // A late decision is no decision: stop, or undo a restart this cycle engaged.
    if (out_.status == CycleStatus::kOk || out_.status == CycleStatus::kSolverFallback) out_.status = CycleStatus::kDeadlineMissed;
    if (out_.restart_engaged) {
      current_ = previous_;
      switch_time_s_ = t0_s;
      out_.state = SupervisorState::kStopped;
      out_.restart_engaged = false;
    } else if (out_.state == SupervisorState::kTracking || out_.state == SupervisorState::kRestarting) {
      engage_stop(t0_s);
    }
  }
  return out_;
}

}  // namespace dynzone::safety
