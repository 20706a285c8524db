// priortrack/gp/kernel.h — the two covariance functions of the thesis's Gaussian processes.
//
// Pose (reconstruction) kernel, eq. 5.4 / 6.6 (RBF plus white noise):
//
//   k_Y(x, x') = beta1 exp(-beta2/2 |x - x'|^2) + delta_{x,x'} / beta3
//
//   beta1: output scale, 1/beta2: squared RBF width, 1/beta3: noise variance.
//
// Dynamics kernel, ch. 6.1 (eq. after 6.9; "linear + RBF"):
//
//   k_X(x, x') = alpha1 exp(-alpha2/2 |x - x'|^2) + alpha3 x.x' + delta_{x,x'} / alpha4
//
// delta is the Kronecker delta on *indices*: the noise term sits on the diagonal of a kernel
// matrix built from one point set (matrix(), and the self covariance k(x, x) used by the
// predictive variances 5.13 / 6.25), never in a cross-covariance between two point sets.
//
// Learning optimises log-parameters (theta_i = ln beta_i), which keeps every parameter
// positive; gradients are therefore returned with respect to the logarithms:
//   dL/dln(beta_i) = beta_i dL/dbeta_i.
// The gradient helpers take G = dL/dK, the derivative of a scalar L with respect to the
// entries of a symmetric kernel matrix K treated as N^2 independent numbers (for the GP
// marginal likelihood G = 1/2 (D K^-1 - K^-1 Y Y^T K^-1)), and contract it with dK/dtheta
// and dK/dX:  dL/dtheta = sum_ij G_ij dK_ij/dtheta.
//
//   gp::RbfKernel k{1.0, 2.0, 100.0};
//   Eigen::MatrixXd K;
//   gp::KernelTerms terms;
//   k.matrix(X, K, &terms);             // K = beta1 E + I / beta3, E kept in terms
//   Eigen::Vector3d J_L_logbeta = Eigen::Vector3d::Zero();
//   Eigen::MatrixXd J_L_X = Eigen::MatrixXd::Zero(X.rows(), X.cols());
//   k.accumulate_gradient(X, G, terms, J_L_logbeta, &J_L_X);
//
// Matrices hold one point per row (X: N x d). Functions taking output references resize them
// when their size differs and otherwise never allocate.
#pragma once

#include <Eigen/Core>

namespace priortrack::gp {

/// What a kernel matrix's gradient reuses from its evaluation, plus scratch space (so that
/// repeated evaluations of one size never allocate).
struct KernelTerms {
  Eigen::MatrixXd sq_dist;   ///< |x_i - x_j|^2
  Eigen::MatrixXd unit_rbf;  ///< E_ij = exp(-gamma/2 |x_i - x_j|^2), gamma = beta2 or alpha2
  Eigen::MatrixXd scratch;   ///< N x N
  Eigen::MatrixXd scratch_x; ///< N x d
  Eigen::VectorXd scratch_n; ///< N
};

/// RBF + white-noise kernel of eq. 5.4 / 6.6, parameters beta1..beta3 (all > 0).
struct RbfKernel {
  static constexpr int kNumParameters = 3;

  double beta1 = 1.0;  ///< output scale
  double beta2 = 1.0;  ///< inverse squared width
  double beta3 = 1.0;  ///< inverse noise variance

  /// (ln beta1, ln beta2, ln beta3).
  Eigen::Vector3d log_parameters() const;
  /// Inverse of log_parameters(); `log_params` must have 3 entries.
  static RbfKernel from_log_parameters(const Eigen::Ref<const Eigen::VectorXd>& log_params);
  /// All parameters finite and strictly positive.
  bool is_valid() const;

  double noise_variance() const { return 1.0 / beta3; }
  /// k(x, x) including the noise term: the prior variance of a new pose coordinate.
  double self_covariance() const { return beta1 + 1.0 / beta3; }

  /// k(a, b) for two *different* points (no noise term).
  double covariance(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) const;

  /// Kernel matrix K_ij = k(x_i, x_j) with noise on the diagonal (symmetric, N x N). When
  /// `terms` is given it keeps the squared distances and E for accumulate_gradient().
  void matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& K, KernelTerms* terms = nullptr) const;

  /// Cross-covariance C_ij = k(a_i, b_j) between two point sets (no noise term), |A| x |B|.
  void cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                        Eigen::MatrixXd& C) const;

  /// k_i = k(x_i, x) for every row x_i of X (no noise term): the vector k_Y(x) of eq. 5.10.
  void cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::VectorXd>& x,
                        Eigen::Ref<Eigen::VectorXd> k) const;

  /// J_k_x (N x d): row i is d k(x_i, x) / dx = -beta2 k_i (x - x_i)^T, given k from
  /// cross_covariance(X, x, k).
  void cross_covariance_jacobian(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& k, Eigen::Ref<Eigen::MatrixXd> J_k_x) const;

  /// Adds sum_ij G_ij dK_ij/dln(beta) to J_L_log_params (3) and, when J_L_X is given (N x d,
  /// accumulated), sum_ij G_ij dK_ij/dX, for a symmetric G (full matrix) and the `terms` that
  /// matrix(X, ...) filled (their scratch members are overwritten).
  void accumulate_gradient(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& G,
                           KernelTerms& terms, Eigen::Ref<Eigen::VectorXd> J_L_log_params, Eigen::MatrixXd* J_L_X) const;
};

/// Linear + RBF + white-noise dynamics kernel of ch. 6.1, parameters alpha1..alpha4 (all > 0).
struct LinearRbfKernel {
  static constexpr int kNumParameters = 4;

  double alpha1 = 1.0;  ///< RBF output scale
  double alpha2 = 1.0;  ///< RBF inverse squared width
  double alpha3 = 1.0;  ///< linear-term scale
  double alpha4 = 1.0;  ///< inverse noise variance

  Eigen::Vector4d log_parameters() const;
  static LinearRbfKernel from_log_parameters(const Eigen::Ref<const Eigen::VectorXd>& log_params);
  bool is_valid() const;

  double noise_variance() const { return 1.0 / alpha4; }
  /// k(x, x) including the noise term.
  double self_covariance(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// d k(x, x) / dx = 2 alpha3 x (the RBF part of k(x, x) is constant).
  Eigen::VectorXd self_covariance_gradient(const Eigen::Ref<const Eigen::VectorXd>& x) const { return 2.0 * alpha3 * x; }

  /// k(a, b) for two different points (no noise term).
  double covariance(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) const;

  /// Kernel matrix with noise on the diagonal; `terms` as for RbfKernel::matrix (alpha2).
  void matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& K, KernelTerms* terms = nullptr) const;

  void cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                        Eigen::MatrixXd& C) const;
  void cross_covariance(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::VectorXd>& x,
                        Eigen::Ref<Eigen::VectorXd> k) const;
  /// Row i: d k(x_i, x)/dx = -alpha2 alpha1 e_i (x - x_i)^T + alpha3 x_i^T, with e_i the unit RBF.
  void cross_covariance_jacobian(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::MatrixXd> J_k_x) const;

  /// As RbfKernel::accumulate_gradient, for (ln alpha1..ln alpha4).
  void accumulate_gradient(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& G,
                           KernelTerms& terms, Eigen::Ref<Eigen::VectorXd> J_L_log_params, Eigen::MatrixXd* J_L_X) const;
};

/// Squared Euclidean distances between the rows of A and of B (|A| x |B|), clamped at 0.
void squared_distances(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                       Eigen::MatrixXd& R2);

}  // namespace priortrack::gp
