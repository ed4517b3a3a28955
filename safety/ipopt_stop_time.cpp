#include "safety/ipopt_stop_time.hpp"

#include "robot/dynamics.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <vector>

namespace dynzone::safety {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using robot::Dual;
using robot::kNumJoints;

/// The NLP (6)-(7); caches tau and d tau / d t_s for the last t_s it saw.
class StopTimeNlp final : public Ipopt::TNLP {
 public:
  StopTimeNlp(const robot::Model& model, const StopTimeParams& params) : model_(model), params_(params) {
    tau_.resize(static_cast<size_t>(kNumJoints) * params.num_samples);
    dtau_.resize(tau_.size());
  }

  void set_problem(const robot::JointState& start, double t_prev_s) {
    start_ = start;
    t_prev_s_ = t_prev_s;
    cached_t_ = std::nan("");
    solution_t_ = std::nan("");
  }
  double solution() const { return solution_t_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = 2;
    m = 2 + kNumJoints * params_.num_samples;
    nnz_jac_g = 4 + kNumJoints * params_.num_samples;
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    x_l[0] = params_.t_stop_min_s;
    x_u[0] = params_.t_stop_wc_s;
    x_l[1] = 0.0;
    x_u[1] = 2e19;
    g_l[0] = g_l[1] = 0.0;
    g_u[0] = g_u[1] = 2e19;
    for (Index j = 2; j < m; ++j) g_l[j] = -1.0, g_u[j] = 1.0;
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) {
      x[0] = std::clamp(t_prev_s_, params_.t_stop_min_s, params_.t_stop_wc_s);
      x[1] = 0.0;
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = params_.w0 * x[0] + params_.w1 * x[1];
    return true;
  }
  bool eval_grad_f(Index, const Number*, bool, Number* grad) override {
    grad[0] = params_.w0;
    grad[1] = params_.w1;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    g[0] = x[1] - (x[0] - t_prev_s_);
    g[1] = x[1] + (x[0] - t_prev_s_);
    if (!evaluate(x[0])) return false;
    for (size_t j = 0; j < tau_.size(); ++j) g[2 + j] = tau_[j];
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    const Index n_tau = kNumJoints * params_.num_samples;
    if (values == nullptr) {
      rows[0] = 0, cols[0] = 0;
      rows[1] = 0, cols[1] = 1;
      rows[2] = 1, cols[2] = 0;
      rows[3] = 1, cols[3] = 1;
      for (Index j = 0; j < n_tau; ++j) rows[4 + j] = 2 + j, cols[4 + j] = 0;
      return true;
    }
    values[0] = -1.0, values[1] = 1.0, values[2] = 1.0, values[3] = 1.0;
    if (!evaluate(x[0])) return false;
    for (Index j = 0; j < n_tau; ++j) values[4 + j] = dtau_[j];
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*, const Number*, Index, const Number*, const Number*,
                         Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_t_ = x[0];
  }

 private:
  /// tau_i(t_k) / tau_max,i and its derivative in t_s, for every sample, by one AD pass.
  bool evaluate(double t_stop_s) {
    if (t_stop_s == cached_t_) return true;
    const int K = params_.num_samples;
    const Dual T(t_stop_s, Eigen::Matrix<double, 1, 1>(1.0));
    robot::Vector7<Dual> q, qd, qdd;
    for (int k = 0; k < K; ++k) {
      robot::stop_state_at(start_, params_.stop_end, T, static_cast<double>(k) / (K - 1), q, qd, qdd);
      const robot::Vector7<Dual> tau = robot::inverse_dynamics<Dual>(model_, q, qd, qdd);
      for (int i = 0; i < kNumJoints; ++i) {
        const double scale = 1.0 / ((1.0 - params_.torque_margin) * model_.limits.tau_max_Nm[i]);
        tau_[static_cast<size_t>(k) * kNumJoints + i] = tau[i].value() * scale;
        dtau_[static_cast<size_t>(k) * kNumJoints + i] = tau[i].derivatives()[0] * scale;
        if (!std::isfinite(tau[i].value())) return false;
      }
    }
    cached_t_ = t_stop_s;
    return true;
  }

  const robot::Model& model_;
  const StopTimeParams params_;
  robot::JointState start_;
  double t_prev_s_ = 0.0;
  double cached_t_ = std::nan("");
  double solution_t_ = std::nan("");
  std::vector<double> tau_, dtau_;
};

}  // namespace

struct IpoptStopTimeSolver::Impl {
  Impl(const robot::Model& m, const StopTimeParams& p, const IpoptOptions& o)
      : nlp(new StopTimeNlp(m, p)), app(IpoptApplicationFactory()), checker(m, p), params(p) {
    Ipopt::OptionsList& opt = *app->Options();
    opt.SetStringValue("sb", "yes");
    opt.SetIntegerValue("print_level", 0);
    opt.SetStringValue("hessian_approximation", "limited-memory");
    opt.SetIntegerValue("max_iter", o.max_iterations);
    opt.SetNumericValue("tol", 1e-8);
    opt.SetNumericValue("bound_relax_factor", 0.0);
    opt.SetStringValue("mu_strategy", "adaptive");
    if (o.max_cpu_time_s > 0.0) opt.SetNumericValue("max_cpu_time", o.max_cpu_time_s);
    if (app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialise");
  }
  Ipopt::SmartPtr<StopTimeNlp> nlp;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  StopTimePlanner checker;
  StopTimeParams params;
};

IpoptStopTimeSolver::IpoptStopTimeSolver(const robot::Model& model, const StopTimeParams& params, const IpoptOptions& options) {
  params.validate();
  if (options.max_iterations < 1) throw std::invalid_argument("Ipopt max_iterations must be >= 1");
  if (!(options.max_cpu_time_s >= 0.0)) throw std::invalid_argument("Ipopt max_cpu_time_s must be >= 0");
  impl_ = std::make_unique<Impl>(model, params, options);
}

IpoptStopTimeSolver::~IpoptStopTimeSolver() = default;

StopTimeResult IpoptStopTimeSolver::solve(const robot::JointState& start, double t_prev_s, int* iterations) {
  StopTimeResult r;
  r.t_stop_s = impl_->params.t_stop_wc_s;
  if (iterations) *iterations = 0;
  const bool finite = start.q_rad.allFinite() && start.qd_radps.allFinite() && start.qdd_radps2.allFinite() && std::isfinite(t_prev_s);
  if (!finite) return r;  // kInvalidInput
  impl_->nlp->set_problem(start, t_prev_s);
  const Ipopt::ApplicationReturnStatus status = impl_->app->OptimizeTNLP(Ipopt::GetRawPtr(impl_->nlp));
  if (iterations && Ipopt::IsValid(impl_->app->Statistics())) *iterations = impl_->app->Statistics()->IterationCount();
  const double t = impl_->nlp->solution();
  const bool returned = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level ||
                        status == Ipopt::Maximum_Iterations_Exceeded || status == Ipopt::Maximum_CpuTime_Exceeded;
  r.status = StopTimeStatus::kInfeasibleFallback;
  if (returned && std::isfinite(t) && impl_->checker.max_torque_ratio(start, t, impl_->params.num_samples) <= 1.0 &&
      t >= impl_->params.t_stop_min_s - 1e-9 && t <= impl_->params.t_stop_wc_s + 1e-9) {
    r.t_stop_s = std::clamp(t, impl_->params.t_stop_min_s, impl_->params.t_stop_wc_s);
    r.status = status == Ipopt::Solve_Succeeded ? StopTimeStatus::kOptimal : StopTimeStatus::kFirstFeasible;
  }
  r.max_torque_ratio = impl_->checker.max_torque_ratio(start, r.t_stop_s, impl_->params.num_samples);
  r.torque_evaluations = impl_->checker.evaluations();
  return r;
}

}  // namespace dynzone::safety
