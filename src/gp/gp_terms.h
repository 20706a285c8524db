// src/gp/gp_terms.h — the two Gaussian-process marginal-likelihood terms that the SGPLVM
// (eq. 5.7) and GPDM (eqs. 6.12-6.13) learning objectives are made of, evaluated with their
// gradients and reusable workspaces (no allocation once sized).
//
// Reconstruction term (eq. 5.3 / 6.5 negated, constants dropped):
//   T_Y = D/2 ln|K_Y| + 1/2 tr(K_Y^-1 Y W^2 Y^T) - N ln|W|  [+ sum_j w_j^2 / (2 kappa^2)]
// Dynamics term (eq. 6.9 negated, times the balance weight lambda, eq. 6.13):
//   T_X = lambda (d/2 ln|K_X| + 1/2 tr(K_X^-1 X_out X_out^T))
//
// Both use one Cholesky factor L of K: Z = L^-1 (targets) gives the trace term as |Z|_F^2 and
// B = L^-T Z = K^-1 targets; K^-1 comes from L^-1 (triangular inverse, n^3/3) and the
// triangular product L^-T L^-1 (n^3/3), and dT/dK = 1/2 (c K^-1 - B B^T) (c = D or d) is formed
// in its lower triangle by a symmetric rank update and then mirrored. The jitter a failing
// factorisation needed is part of the K that is differentiated (it only shifts the
// diagonal, so the gradient formulas are unchanged).
//
// The arithmetic runs in dense_core.h (one build per instruction set, chosen at run time);
// set_threads() spreads its O(n^2) loops over threads with bit-identical results.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "priortrack/gp/kernel.h"

namespace priortrack::gp::detail {

class ReconstructionTerm {
 public:
  /// Adds T_Y to *value and its gradients to J_X (N x d; may be null), J_log_beta (3) and
  /// J_log_w (D). Returns false when K_Y cannot be factorised.
  bool evaluate(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
                const RbfKernel& kernel, const Eigen::Ref<const Eigen::VectorXd>& w, double w_prior_variance,
                bool want_gradient, double* value, Eigen::MatrixXd* J_X, Eigen::Ref<Eigen::VectorXd> J_log_beta,
                Eigen::Ref<Eigen::VectorXd> J_log_w);
  void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }

 private:
  Eigen::MatrixXd X_, T_, J_X_;
  Eigen::VectorXd workspace_, col_sq_;
  int threads_ = 1;
};

class DynamicsTerm {
 public:
  /// X_in = X(in, :), X_out = X(out, :). Adds T_X to *value, gradients to J_X (N x d; may be
  /// null) and J_log_alpha (4).
  bool evaluate(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& in, const std::vector<int>& out,
                const LinearRbfKernel& kernel, double lambda, bool want_gradient, double* value, Eigen::MatrixXd* J_X,
                Eigen::Ref<Eigen::VectorXd> J_log_alpha);
  void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }

 private:
  Eigen::MatrixXd X_in_, X_out_, B_, J_in_;
  Eigen::VectorXd workspace_;
  int threads_ = 1;
};

}  // namespace priortrack::gp::detail
