#include "gp/gp_terms.h"

#include <cmath>

#include "gp/dense_core.h"

namespace priortrack::gp::detail {

bool ReconstructionTerm::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                  const RbfKernel& kernel, const Eigen::Ref<const Eigen::VectorXd>& w,
                                  double w_prior_variance, bool want_gradient, double* value, Eigen::MatrixXd* J_X,
                                  Eigen::Ref<Eigen::VectorXd> J_log_beta, Eigen::Ref<Eigen::VectorXd> J_log_w) {
  const Eigen::Index n = X.rows(), d = X.cols(), D = Y.cols();
  X_ = X;
  T_.resize(n, D);
  T_.noalias() = Y * w.asDiagonal();
  workspace_.resize(static_cast<Eigen::Index>(dense::full_term_workspace(n, d, D)));
  col_sq_.resize(D);
  dense::FullTermArgs a;
  a.X = X_.data();
  a.n = n;
  a.d = d;
  a.T = T_.data();
  a.c = D;
  a.kernel = dense::KernelParams{dense::KernelKind::kRbf, kernel.beta1, kernel.beta2, 0.0, kernel.noise_variance()};
  a.gradient = want_gradient;
  a.threads = threads_;
  dense::FullTermResult r;
  r.col_sq = col_sq_.data();
  if (want_gradient) {
    J_X_.resize(n, d);
    r.J_X = J_X_.data();
  }
  if (!dense::best_implementation().full_term(a, workspace_.data(), r)) return false;
  double t = r.value - static_cast<double>(n) * w.array().log().sum();
  if (w_prior_variance > 0) t += 0.5 * w.squaredNorm() / w_prior_variance;
  *value += t;
  if (!std::isfinite(t)) return false;
  if (!want_gradient) return true;
  for (Eigen::Index j = 0; j < D; ++j) {
    J_log_w[j] += col_sq_[j] - static_cast<double>(n);
    if (w_prior_variance > 0) J_log_w[j] += w[j] * w[j] / w_prior_variance;
  }
  J_log_beta[0] += r.J_log_params[0];
  J_log_beta[1] += r.J_log_params[1];
  J_log_beta[2] += r.J_log_params[3];
  if (J_X) *J_X += J_X_;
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
  workspace_.resize(static_cast<Eigen::Index>(dense::full_term_workspace(np, d, d)));
  dense::FullTermArgs a;
  a.X = X_in_.data();
  a.n = np;
  a.d = d;
  a.T = X_out_.data();
  a.c = d;
  a.kernel = dense::KernelParams{dense::KernelKind::kLinearRbf, kernel.alpha1, kernel.alpha2, kernel.alpha3,
                                 kernel.noise_variance()};
  a.weight = lambda;
  a.gradient = want_gradient;
  a.threads = threads_;
  dense::FullTermResult r;
  if (want_gradient) {
    J_in_.resize(np, d);
    B_.resize(np, d);
    r.J_X = J_in_.data();
    r.B = B_.data();
  }
  if (!dense::best_implementation().full_term(a, workspace_.data(), r)) return false;
  *value += r.value;
  if (!std::isfinite(r.value)) return false;
  if (!want_gradient) return true;
  for (int i = 0; i < 4; ++i) J_log_alpha[i] += r.J_log_params[i];
  if (J_X) {
    for (Eigen::Index t = 0; t < np; ++t) {
      J_X->row(in[static_cast<std::size_t>(t)]) += J_in_.row(t);
      J_X->row(out[static_cast<std::size_t>(t)]) += lambda * B_.row(t);
    }
  }
  return true;
}

}  // namespace priortrack::gp::detail
