#include "gp/gp_terms.h"

#include <cmath>

#include "gp/linalg.h"

namespace priortrack::gp::detail {

bool ReconstructionTerm::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                  const RbfKernel& kernel, const Eigen::Ref<const Eigen::VectorXd>& w,
                                  double w_prior_variance, bool want_gradient, double* value, Eigen::MatrixXd* J_X,
                                  Eigen::Ref<Eigen::VectorXd> J_log_beta, Eigen::Ref<Eigen::VectorXd> J_log_w) {
  const Eigen::Index n = X.rows(), D = Y.cols();
  kernel.matrix(X, K_, &terms_);
  if (!cholesky_with_jitter(K_, L_).ok) return false;
  Z_.resize(n, D);
  Z_.noalias() = Y * w.asDiagonal();
  L_.triangularView<Eigen::Lower>().solveInPlace(Z_);
  const double log_det = log_det_from_factor(L_);
  double t = 0.5 * static_cast<double>(D) * log_det + 0.5 * Z_.squaredNorm() -
             static_cast<double>(n) * w.array().log().sum();
  if (w_prior_variance > 0) t += 0.5 * w.squaredNorm() / w_prior_variance;
  *value += t;
  if (!std::isfinite(t)) return false;
  if (!want_gradient) return true;

  for (Eigen::Index j = 0; j < D; ++j) {
    J_log_w[j] += Z_.col(j).squaredNorm() - static_cast<double>(n);
    if (w_prior_variance > 0) J_log_w[j] += w[j] * w[j] / w_prior_variance;
  }
  B_ = Z_;
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(B_);  // K^-1 Y W
  inverse_from_factor(L_, Kinv_, work_);
  G_.resize(n, n);
  G_.triangularView<Eigen::Lower>() = (0.5 * static_cast<double>(D)) * Kinv_;
  G_.selfadjointView<Eigen::Lower>().rankUpdate(B_, -0.5);
  G_.triangularView<Eigen::StrictlyUpper>() = G_.transpose();
  kernel.accumulate_gradient(X, G_, terms_, J_log_beta, J_X);
  return true;
}

bool DynamicsTerm::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& in,
                            const std::vector<int>& out, const LinearRbfKernel& kernel, double lambda, bool want_gradient,
                            double* value, Eigen::MatrixXd* J_X, Eigen::Ref<Eigen::VectorXd> J_log_alpha) {
  const auto np = static_cast<Eigen::Index>(in.size());
  const Eigen::Index d = X.cols();
  if (np == 0) return true;
  X_in_.resize(np, d);
  X_out_.resize(np, d);
  for (Eigen::Index t = 0; t < np; ++t) {
    X_in_.row(t) = X.row(in[static_cast<std::size_t>(t)]);
    X_out_.row(t) = X.row(out[static_cast<std::size_t>(t)]);
  }
  kernel.matrix(X_in_, K_, &terms_);
  if (!cholesky_with_jitter(K_, L_).ok) return false;
  Z_ = X_out_;
  L_.triangularView<Eigen::Lower>().solveInPlace(Z_);
  const double t = lambda * (0.5 * static_cast<double>(d) * log_det_from_factor(L_) + 0.5 * Z_.squaredNorm());
  *value += t;
  if (!std::isfinite(t)) return false;
  if (!want_gradient) return true;

  B_ = Z_;
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(B_);  // K_X^-1 X_out
  inverse_from_factor(L_, Kinv_, work_);
  G_.resize(np, np);
  G_.triangularView<Eigen::Lower>() = (0.5 * lambda * static_cast<double>(d)) * Kinv_;
  G_.selfadjointView<Eigen::Lower>().rankUpdate(B_, -0.5 * lambda);
  G_.triangularView<Eigen::StrictlyUpper>() = G_.transpose();
  Eigen::MatrixXd* J_in = nullptr;
  if (J_X) {
    J_in_.setZero(np, d);
    J_in = &J_in_;
  }
  kernel.accumulate_gradient(X_in_, G_, terms_, J_log_alpha, J_in);
  if (J_X) {
    for (Eigen::Index t = 0; t < np; ++t) {
      J_X->row(in[static_cast<std::size_t>(t)]) += J_in_.row(t);
      J_X->row(out[static_cast<std::size_t>(t)]) += lambda * B_.row(t);
    }
  }
  return true;
}

}  // namespace priortrack::gp::detail
