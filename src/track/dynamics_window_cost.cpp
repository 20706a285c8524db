#include "priortrack/track/dynamics_window_cost.h"

#include <cmath>
#include <cstring>

#include "cost_support.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack::costs {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using detail::all_finite;
}  // namespace

// ---- DynamicsWindowCost ------------------------------------------------------------------

DynamicsWindowCost::DynamicsWindowCost(const gp::DynamicsPrior& prior, int window, double lambda, const double* previous)
    : prior_(&prior), T_(window), d_(prior.latent_dim()), lambda_(lambda), previous_(previous) {
  if (window < 1) throw InvalidArgument("dynamics window needs at least one new latent point");
  // C = K_** - K_*^T K^-1 K_* >= I / alpha4, so ln|C| >= T ln(1/alpha4).
  log_det_min_ = T_ * std::log(prior.kernel().noise_variance());
  set_num_residuals(T_ * d_ + 1);
  if (previous_ == nullptr) mutable_parameter_block_sizes()->push_back(d_);
  for (int t = 0; t < T_; ++t) mutable_parameter_block_sizes()->push_back(d_);
}

void DynamicsWindowCost::residuals_at(const Eigen::VectorXd& x0, const Eigen::MatrixXd& X, double* r, Eigen::MatrixXd* J_r_X,
                                      Eigen::MatrixXd* J_ld_X) const {
  Eigen::VectorXd rv;
  const double ld = prior_->window_residuals_and_log_det(x0, X, lambda_, rv, J_r_X, J_ld_X, &cache_);
  Eigen::Map<Eigen::VectorXd>(r, T_ * d_) = rv;
  // lambda d/2 ln|C| - its minimum, as 1/2 rho^2.
  const double arg = std::max(0.0, 2.0 * (ld - lambda_ * d_ / 2.0 * log_det_min_)) + kEpsilon;
  r[T_ * d_] = std::sqrt(arg);
}

bool DynamicsWindowCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int first = previous_ ? 0 : 1;
  Eigen::VectorXd x0(d_);
  for (int c = 0; c < d_; ++c) x0[c] = previous_ ? previous_[c] : parameters[0][c];
  Eigen::MatrixXd X(T_, d_);
  for (int t = 0; t < T_; ++t)
    for (int c = 0; c < d_; ++c) X(t, c) = parameters[first + t][c];
  if (!x0.allFinite() || !X.allFinite()) return false;
  const bool want = jacobians != nullptr;
  Eigen::MatrixXd J_r_X, J_ld_X;
  try {
    residuals_at(x0, X, residuals, want ? &J_r_X : nullptr, want ? &J_ld_X : nullptr);
  } catch (const Error&) {
    // Far from the training data the conditional covariance loses positive definiteness to
    // rounding (the linear kernel term grows with |x|^2): report the point as infeasible so
    // that the trust-region solver shrinks its step.
    return false;
  }
  const int n = T_ * d_ + 1;
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(residuals[i])) return false;
  if (!want) return true;
  const double rho = residuals[T_ * d_];
  for (int t = 0; t < T_; ++t) {
    double* Jb = jacobians[first + t];
    if (!Jb) continue;
    Eigen::Map<RowMatrix> J(Jb, n, d_);
    J.topRows(T_ * d_) = J_r_X.middleCols(t * d_, d_);
    for (int c = 0; c < d_; ++c) J(T_ * d_, c) = J_ld_X(t, c) / rho;  // d sqrt(2 v) = dv / rho
  }
  if (!previous_ && jacobians[0]) {
    // x_0 is free only in the first window of a sequence: central differences suffice there.
    Eigen::Map<RowMatrix> J(jacobians[0], n, d_);
    std::vector<double> rp(static_cast<size_t>(n)), rm(static_cast<size_t>(n));
    for (int c = 0; c < d_; ++c) {
      const double h = 1e-6 * std::max(1.0, std::abs(x0[c]));
      Eigen::VectorXd xp = x0, xm = x0;
      xp[c] += h;
      xm[c] -= h;
      try {
        residuals_at(xp, X, rp.data(), nullptr, nullptr);
        residuals_at(xm, X, rm.data(), nullptr, nullptr);
      } catch (const Error&) {
        return false;
      }
      for (int i = 0; i < n; ++i) J(i, c) = (rp[static_cast<size_t>(i)] - rm[static_cast<size_t>(i)]) / (2 * h);
    }
  }
  return true;
}

}  // namespace priortrack::costs
