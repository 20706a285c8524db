#include "priortrack/track/latent_term_cost.h"
#include "priortrack/track/pose_pieces.h"
#include "priortrack/track/pose_prior_cost.h"
#include "priortrack/track/pose_reconstruction_cost.h"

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

// ---- PoseReconstructionCost --------------------------------------------------------------

PoseReconstructionCost::PoseReconstructionCost(const gp::PosePrior& prior)
    : prior_(&prior), ws_(prior), r_(prior.pose_dim()), J_r_y_(prior.pose_dim()), J_r_x_(prior.pose_dim(), prior.latent_dim()) {
  set_num_residuals(prior.pose_dim());
  mutable_parameter_block_sizes()->push_back(prior.latent_dim());
  mutable_parameter_block_sizes()->push_back(prior.pose_dim());
}

bool PoseReconstructionCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int d = prior_->latent_dim(), D = prior_->pose_dim();
  if (!all_finite(parameters[0], d) || !all_finite(parameters[1], D)) return false;
  Eigen::Map<const Eigen::VectorXd> x(parameters[0], d), y(parameters[1], D);
  prior_->whitened_residual(x, y, ws_, r_, jacobians && jacobians[0] ? &J_r_x_ : nullptr,
                            jacobians && jacobians[1] ? &J_r_y_ : nullptr);
  Eigen::Map<Eigen::VectorXd>(residuals, D) = r_;
  if (jacobians) {
    if (jacobians[0]) Eigen::Map<RowMatrix>(jacobians[0], D, d) = J_r_x_;
    if (jacobians[1]) {
      Eigen::Map<RowMatrix> J(jacobians[1], D, D);
      J.setZero();
      J.diagonal() = J_r_y_;
    }
  }
  return r_.allFinite();
}

// ---- PosePriorCost -----------------------------------------------------------------------

PosePriorCost::PosePriorCost(const gp::PosePrior& prior)
    : prior_(&prior),
      log_var_min_(std::log(prior.kernel().noise_variance())),
      ws_(prior),
      mean_(prior.pose_dim()),
      J_var_(prior.latent_dim()),
      J_mean_(prior.pose_dim(), prior.latent_dim()) {
  set_num_residuals(prior.pose_dim() + prior.latent_dim() + 1);
  mutable_parameter_block_sizes()->push_back(prior.latent_dim());
  mutable_parameter_block_sizes()->push_back(prior.pose_dim());
}

bool PosePriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int d = prior_->latent_dim(), D = prior_->pose_dim();
  if (!all_finite(parameters[0], d) || !all_finite(parameters[1], D)) return false;
  Eigen::Map<const Eigen::VectorXd> x(parameters[0], d), y(parameters[1], D);
  const bool want = jacobians != nullptr;
  const double var = prior_->predict(x, ws_, mean_, want ? &J_mean_ : nullptr, want ? &J_var_ : nullptr);
  const double sigma = std::sqrt(var);
  const Eigen::VectorXd& W = prior_->scales();
  Eigen::Map<Eigen::VectorXd> r(residuals, D);
  r = W.cwiseProduct(y - mean_) / sigma;
  const double arg = std::max(0.0, D * (std::log(var) - log_var_min_)) + LatentTermCost::kEpsilon;
  const double rho = std::sqrt(arg);
  residuals[D] = rho;
  for (int i = 0; i < d; ++i) residuals[D + 1 + i] = x[i];
  if (!std::isfinite(rho) || !r.allFinite()) return false;
  if (!want) return true;
  if (jacobians[0]) {
    Eigen::Map<RowMatrix> J(jacobians[0], D + d + 1, d);
    // r = W (y - mu) var^-1/2: dr/dx = -W dmu/dx / sigma - r / (2 var) dvar/dx.
    J.topRows(D) = -(W.asDiagonal() * J_mean_) / sigma - (r / (2.0 * var)) * J_var_.transpose();
    J.row(D) = (D / (2.0 * rho * var)) * J_var_.transpose();
    J.bottomRows(d).setIdentity();
  }
  if (jacobians[1]) {
    Eigen::Map<RowMatrix> J(jacobians[1], D + d + 1, D);
    J.setZero();
    J.topRows(D).diagonal() = W / sigma;
  }
  return true;
}

// ---- LatentTermCost ----------------------------------------------------------------------

LatentTermCost::LatentTermCost(const gp::PosePrior& prior)
    : prior_(&prior), log_var_min_(std::log(prior.kernel().noise_variance())), ws_(prior), J_var_(prior.latent_dim()) {
  set_num_residuals(prior.latent_dim() + 1);
  mutable_parameter_block_sizes()->push_back(prior.latent_dim());
}

LatentTermCost::LatentTermCost(PosePrediction* shared) : LatentTermCost(shared->prior()) { shared_ = shared; }

bool LatentTermCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int d = prior_->latent_dim();
  const double D = prior_->pose_dim();
  if (!all_finite(parameters[0], d)) return false;
  Eigen::Map<const Eigen::VectorXd> x(parameters[0], d);
  const bool want = jacobians && jacobians[0];
  double var = 0;
  if (shared_) {
    if (!shared_->update(parameters[0], want)) return false;
    var = shared_->variance();
    if (want) J_var_ = shared_->J_var();
  } else {
    var = prior_->variance(x, ws_, want ? &J_var_ : nullptr);
  }
  const double arg = std::max(0.0, D * (std::log(var) - log_var_min_)) + kEpsilon;
  const double rho = std::sqrt(arg);
  residuals[0] = rho;
  for (int i = 0; i < d; ++i) residuals[1 + i] = x[i];
  if (jacobians && jacobians[0]) {
    Eigen::Map<RowMatrix> J(jacobians[0], d + 1, d);
    J.row(0) = (D / (2.0 * rho * var)) * J_var_.transpose();
    J.bottomRows(d).setIdentity();
  }
  return std::isfinite(rho);
}

}  // namespace priortrack::costs
