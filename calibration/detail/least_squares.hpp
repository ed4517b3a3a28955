#pragma once
// Private to dynzone_calibration: a small dense Levenberg–Marquardt solver for the pose
// refinements (a dozen parameters, a few thousand residuals), with a central-difference Jacobian.

#include <Eigen/Core>

#include <functional>

namespace dynzone::calibration::detail {

/// A problem in local coordinates: residuals are evaluated at "estimate ⊕ delta" and accepted steps
/// are folded into the estimate with apply(), so every linearisation is at delta = 0.
struct LeastSquaresProblem {
  int parameter_count = 0;
  int residual_count = 0;
  std::function<void(const Eigen::VectorXd& delta, Eigen::VectorXd& residuals)> evaluate;
  std::function<void(const Eigen::VectorXd& delta)> apply;
};

struct LeastSquaresSummary {
  double rms = 0.0;            ///< sqrt(mean squared residual) at the solution.
  Eigen::MatrixXd covariance;  ///< σ² (JᵀJ)⁻¹ with σ² = Σr² / (m − n): covariance of the parameters.
};

/// Minimises Σ r² by Levenberg–Marquardt, at most `max_iterations` steps; stops when a step changes
/// the cost by less than 1e-12 relative or the parameters by less than 1e-12.
LeastSquaresSummary solve_least_squares(const LeastSquaresProblem& problem, int max_iterations = 100);

}  // namespace dynzone::calibration::detail
