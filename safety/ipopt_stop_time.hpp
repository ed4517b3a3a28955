#pragma once
// Approach 1 with Ipopt: the NLP (6)–(7) as written, for the comparison with the exact solver and
// for users who want the paper's formulation.
//
//   variables  t_s in [t_stop_min_s, t_stop_wc_s], slack e >= 0
//   minimise   w0 t_s + w1 e
//   subject to e >= t_s - t_s,prev,  e >= t_s,prev - t_s          (|t_s - t_s,prev| via the slack)
//              -1 <= tau_i(t_k) / tau_max,i <= 1,  k = 0..K-1, i = 1..7   (7)
//
// Exact first derivatives d tau / d t_s by forward-mode AD through the RNEA (robot::Dual) and the
// stop trajectory (robot::stop_state_at); limited-memory Hessian. Warm start from t_s,prev. At most
// max_iterations iterations (paper §4.3: 10); in live use also a CPU-time deadline (Ipopt 3.11 has
// no wall-clock limit), in simulation the iteration cap only so that results are deterministic.
// Ipopt's banner and output are silenced. The answer is re-checked on the K samples: a point Ipopt
// returns that violates (7), or any failure, gives t_s,wc with status kInfeasibleFallback.
//
// Ipopt allocates and is not real-time: this solver is for simulation and comparison, never the
// live default. Not thread-safe across instances (MUMPS); campaigns use worker processes.

#include "safety/stop_time.hpp"

#include <memory>

namespace dynzone::safety {

struct IpoptOptions {
  int max_iterations = 10;
  double max_cpu_time_s = 0.0;  ///< 0 = no deadline (simulation); t_r in live use.
};

class IpoptStopTimeSolver {
 public:
  IpoptStopTimeSolver(const robot::Model& model, const StopTimeParams& params, const IpoptOptions& options = {});
  ~IpoptStopTimeSolver();
  IpoptStopTimeSolver(const IpoptStopTimeSolver&) = delete;
  IpoptStopTimeSolver& operator=(const IpoptStopTimeSolver&) = delete;

  /// Same contract as StopTimePlanner::solve_exact; `iterations` reports Ipopt's iteration count.
  StopTimeResult solve(const robot::JointState& start, double t_prev_s, int* iterations = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::safety
