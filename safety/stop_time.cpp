#include "safety/stop_time.hpp"

#include "robot/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dynzone::safety {
namespace {

bool finite(const robot::JointState& s) { return s.q_rad.allFinite() && s.qd_radps.allFinite() && s.qdd_radps2.allFinite(); }

}  // namespace

void StopTimeParams::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (num_samples < 2) fail("num_samples = " + std::to_string(num_samples) + " must be >= 2");
  if (!(t_stop_wc_s > 0.0) || !std::isfinite(t_stop_wc_s)) fail("t_stop_wc_s = " + std::to_string(t_stop_wc_s) + " must be > 0");
  if (!(t_stop_min_s > 0.0) || !(t_stop_min_s < t_stop_wc_s))
    fail("t_stop_min_s = " + std::to_string(t_stop_min_s) + " must be in (0, t_stop_wc_s)");
  if (!(w0 > 0.0) || !std::isfinite(w0)) fail("w0 = " + std::to_string(w0) + " must be > 0");
  if (!(w1 >= 0.0) || !std::isfinite(w1)) fail("w1 = " + std::to_string(w1) + " must be >= 0");
  if (!(tolerance_s > 0.0)) fail("tolerance_s = " + std::to_string(tolerance_s) + " must be > 0");
  if (num_scan_points < 2) fail("num_scan_points = " + std::to_string(num_scan_points) + " must be >= 2");
  if (num_tentative < 1) fail("num_tentative = " + std::to_string(num_tentative) + " must be >= 1");
  if (!(torque_margin >= 0.0) || !(torque_margin <= 0.5)) fail("torque_margin = " + std::to_string(torque_margin) + " must be in [0, 0.5]");
}

const char* to_string(StopTimeStatus status) {
  switch (status) {
    case StopTimeStatus::kOptimal:
      return "optimal";
    case StopTimeStatus::kFirstFeasible:
      return "first_feasible";
    case StopTimeStatus::kInfeasibleFallback:
      return "infeasible_fallback";
    case StopTimeStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

StopTimePlanner::StopTimePlanner(const robot::Model& model, const StopTimeParams& params) : model_(model), params_(params) {
  params_.validate();
  tau_max_Nm_ = params_.planning_tau_max_Nm(model);
}

double StopTimePlanner::max_torque_ratio(const robot::JointState& start, double t_stop_s, int num_samples) {
  const robot::Quintic stop = robot::stop_trajectory(start, t_stop_s, params_.stop_end);
  double worst = 0.0;
  for (int k = 0; k < num_samples; ++k) {
    const robot::JointState s = stop.at(t_stop_s * k / (num_samples - 1));
    const robot::Vector7d tau = robot::inverse_dynamics<double>(model_, s.q_rad, s.qd_radps, s.qdd_radps2);
    worst = std::max(worst, (tau.cwiseAbs().array() / tau_max_Nm_.array()).maxCoeff());
  }
  evaluations_ += num_samples;
  return worst;
}

StopTimePlanner::Verdict StopTimePlanner::check(const robot::JointState& start, double t_stop_s) {
  const int K = params_.num_samples;
  const robot::Quintic stop = robot::stop_trajectory(start, t_stop_s, params_.stop_end);
  Verdict v;
  v.feasible = true;
  for (int n = 0; n < K; ++n) {
    const int k = (hint_sample_ + n) % K;
    const robot::JointState s = stop.at(t_stop_s * k / (K - 1));
    const robot::Vector7d tau = robot::inverse_dynamics<double>(model_, s.q_rad, s.qd_radps, s.qdd_radps2);
    ++evaluations_;
    int joint = 0;
    const double ratio = (tau.cwiseAbs().array() / tau_max_Nm_.array()).maxCoeff(&joint);
    if (ratio > 1.0) {
      hint_sample_ = k;
      return Verdict{false, ratio, k, joint};
    }
    if (ratio > v.ratio) v = Verdict{true, ratio, k, joint};
  }
  return v;
}

bool StopTimePlanner::feasible(const robot::JointState& start, double t_stop_s) { return check(start, t_stop_s).feasible; }

double StopTimePlanner::ratio_slope(const robot::JointState& start, double t_stop_s, int sample, int joint) {
  robot::Vector7<robot::Dual> q, qd, qdd;
  robot::stop_state_at(start, params_.stop_end, robot::Dual(t_stop_s, Eigen::Matrix<double, 1, 1>(1.0)),
                       static_cast<double>(sample) / (params_.num_samples - 1), q, qd, qdd);
  const robot::Vector7<robot::Dual> tau = robot::inverse_dynamics<robot::Dual>(model_, q, qd, qdd);
  ++evaluations_;
  const double sign = tau[joint].value() < 0.0 ? -1.0 : 1.0;
  return sign * tau[joint].derivatives()[0] / tau_max_Nm_[joint];
}

StopTimeResult StopTimePlanner::solve_exact(const robot::JointState& start, double t_prev_s) {
  const StopTimeParams& p = params_;
  evaluations_ = 0;
  StopTimeResult r;
  r.t_stop_s = p.t_stop_wc_s;
  if (!finite(start) || !std::isfinite(t_prev_s)) return r;  // kInvalidInput

  // 1. Coarse scan from the shortest stop upwards. Between an infeasible grid point and the next,
  // 2. Newton steps from below on the violated constraint (d ratio / d t_s by AD at that sample)
  //    predict the boundary; a prediction is accepted when the point tolerance_s/2 above it is
  //    feasible and the point tolerance_s below that is not.
  const double half_tol = 0.5 * p.tolerance_s;
  const double step = (p.t_stop_wc_s - p.t_stop_min_s) / (p.num_scan_points - 1);
  double lo = p.t_stop_min_s, hi = -1.0;
  Verdict at_lo, at_hi;
  for (int j = 0; j < p.num_scan_points && hi < 0.0; ++j) {
    const double t = p.t_stop_min_s + step * j;
    const Verdict v = check(start, t);
    if (v.feasible) {
      hi = t, at_hi = v;
      break;
    }
    lo = t, at_lo = v;
    const double next = std::min(t + step, p.t_stop_wc_s);
    for (int newton = 0; newton < 4; ++newton) {
      const double slope = ratio_slope(start, lo, at_lo.sample, at_lo.joint);
      if (!(slope < 0.0)) break;  // this torque does not fall with a longer stop: scan on
      const double above = lo + (1.0 - at_lo.ratio) / slope + half_tol;
      if (!(above < next)) break;  // the boundary is beyond the next grid point
      const Verdict va = check(start, above);
      if (!va.feasible) {
        lo = above, at_lo = va;
        continue;
      }
      hi = above, at_hi = va;
      break;
    }
  }
  if (hi < 0.0) {
    r.status = StopTimeStatus::kInfeasibleFallback;
    r.max_torque_ratio = max_torque_ratio(start, r.t_stop_s, p.num_samples);
    r.torque_evaluations = evaluations_;
    return r;
  }
  // 3. Bisection of what remains of the bracket; hi stays feasible throughout. After a good
  //    Newton step one check tolerance_s below hi, rejected at its first violated sample, ends it.
  if (hi > p.t_stop_min_s) {
    if (hi - lo > p.tolerance_s) {
      const double below = std::max(lo, hi - p.tolerance_s);
      const Verdict v = check(start, below);
      if (v.feasible)
        hi = below, at_hi = v;
      else
        lo = below;
    }
    while (hi - lo > p.tolerance_s) {
      const double mid = 0.5 * (lo + hi);
      const Verdict v = check(start, mid);
      if (v.feasible)
        hi = mid, at_hi = v;
      else
        lo = mid;
    }
  }
  r.t_stop_s = hi;
  r.max_torque_ratio = at_hi.ratio;
  // With w1 >= w0 the objective does not increase up to t_prev: keep t_prev when it is feasible.
  if (p.w1 >= p.w0 && t_prev_s > hi && t_prev_s <= p.t_stop_wc_s) {
    const Verdict v = check(start, t_prev_s);
    if (v.feasible) r.t_stop_s = t_prev_s, r.max_torque_ratio = v.ratio;
  }
  r.status = StopTimeStatus::kOptimal;
  r.torque_evaluations = evaluations_;
  return r;
}

StopTimeResult StopTimePlanner::solve_tentative(const robot::JointState& start) {
  const StopTimeParams& p = params_;
  evaluations_ = 0;
  StopTimeResult r;
  r.t_stop_s = p.t_stop_wc_s;
  if (!finite(start)) return r;
  r.status = StopTimeStatus::kInfeasibleFallback;
  for (int j = 1; j <= p.num_tentative; ++j) {
    const double t = p.t_stop_wc_s * j / p.num_tentative;
    if (feasible(start, t)) {
      r.t_stop_s = t;
      r.status = StopTimeStatus::kFirstFeasible;
      break;
    }
  }
  r.max_torque_ratio = max_torque_ratio(start, r.t_stop_s, p.num_samples);
  r.torque_evaluations = evaluations_;
  return r;
}

}  // namespace dynzone::safety
