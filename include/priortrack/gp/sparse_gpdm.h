// priortrack/gp/sparse_gpdm.h — inducing-point (sparse) GPDM and Balanced GPDM learning for
// large training sets (issue 14; the thesis names sparsification as future work, ch. 5.1.3,
// 8.2).
//
// Both GP terms of eqs. 6.12 / 6.13 are replaced by the collapsed variational bound of
// M. Titsias, "Variational learning of inducing variables in sparse Gaussian processes"
// (AISTATS 2009), negated: for inputs X (n x d), inducing inputs U (m x d), targets T (n x c)
// and noise variance s,
//
//   F(T | X, U) = c/2 ln|Q + s I| + 1/2 tr((Q + s I)^-1 T T^T) + c/(2s) tr(K_ff - Q),
//   Q = K_fu K_uu^-1 K_uf,
//
// an upper bound of the full term c/2 ln|K| + 1/2 tr(K^-1 T T^T) (K = K_ff + s I) that equals it
// when U = X. The objective is
//
//   L = lambda F(X_out | X_in, V; k_X) + 1/2 sum_s |x_(s,1)|^2
//       - N ln|W| + F(Y W | X, U; k_Y) + sum ln alpha + sum ln beta   [+ W prior]
//
// with the inducing inputs tied to latent positions of the data (the thesis's active set is
// the special case of a subset of the training points): K transitions are chosen evenly along
// the sequences, every other transition at least, and U holds both ends of each (M = 2K
// points), V their starting points. Learning costs O(N M^2) per evaluation and
// O(N M + M^2) memory (dense_core.h; blocks of 256 points, threads bit-identical).
//
// The learned model is an ordinary Gpdm (same model file types "gpdm" / "bgpdm") over the M
// inducing points: its pose prior is the DTC predictive of the sparse reconstruction GP,
//   mu_Y(x) = mu + A^T k_u(x),  A = (s K_uu + K_uf K_fu)^-1 K_uf Y,
//   sigma^2(x) = k(x, x) - k_u(x)^T (K_uu^-1 - s (s K_uu + K_uf K_fu)^-1) k_u(x),
// stored as PosePrior's K^-1 Y and K^-1 (so eqs. 5.11-5.13 apply unchanged), and its dynamics
// the GP conditioned on the K inducing transitions (each stored as a sequence of length 2).
// Tracking therefore costs O(M) per frame, independent of N.
//
//   gp::GpdmOptions options;
//   options.balanced = true;
//   options.inducing = 300;             // M; 0 = the full GPDM
//   const gp::Gpdm model = gp::Gpdm::learn(Y, lengths, options);   // model.size() == 300
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "priortrack/gp/gpdm.h"

namespace priortrack::gp {

namespace detail {
class PairRunner;
}  // namespace detail

/// K transitions (indices into make_transitions(lengths).in) evenly spaced, at least two apart
/// so that their 2K end points are distinct. Throws InvalidArgument unless 1 <= K <= N'/2.
std::vector<int> select_inducing_transitions(const std::vector<int>& lengths, int K);

/// The sparse objective above, with the same parameter vector as GpdmObjective (every part
/// free): p = [vec(X) | ln beta1..3 | ln alpha1..4 | ln w_1..D].
class SparseGpdmObjective final : public DifferentiableFunction {
 public:
  /// `pose_rows`: rows of X that are the reconstruction GP's inducing inputs U;
  /// `dynamics_transitions`: indices into the transitions whose inputs are the dynamics GP's
  /// inducing inputs V. `uu_jitter`: relative diagonal jitter of K_uu (times its scale).
  SparseGpdmObjective(Eigen::MatrixXd Y, std::vector<int> lengths, int latent_dim, double dynamics_weight,
                      double w_prior_variance, std::vector<int> pose_rows, std::vector<int> dynamics_transitions,
                      double uu_jitter = 1e-6);
  ~SparseGpdmObjective() override;
  SparseGpdmObjective(const SparseGpdmObjective&) = delete;
  SparseGpdmObjective& operator=(const SparseGpdmObjective&) = delete;

  int num_parameters() const override;
  bool evaluate(const double* parameters, double* value, double* gradient) const override;

  Eigen::VectorXd pack(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& pose_kernel,
                       const LinearRbfKernel& dynamics_kernel, const Eigen::Ref<const Eigen::VectorXd>& w) const;
  void unpack(const Eigen::Ref<const Eigen::VectorXd>& parameters, Eigen::MatrixXd* X, RbfKernel* pose_kernel,
              LinearRbfKernel* dynamics_kernel, Eigen::VectorXd* w) const;

  /// Threads (>= 1): two run the two terms side by side, more also split their point blocks.
  void set_threads(int threads);
  const Transitions& transitions() const { return transitions_; }

 private:
  Eigen::MatrixXd Y_;
  std::vector<int> lengths_;
  Transitions transitions_;
  int d_;
  double lambda_, w_prior_variance_, uu_jitter_;
  std::vector<int> pose_rows_, dynamics_transitions_;
  GpdmObjective layout_;
  int threads_ = 1;
  mutable Eigen::MatrixXd X_, T_, U_, X_in_, X_out_, V_;
  mutable Eigen::MatrixXd J_X_rec_, J_U_rec_, J_T_rec_, J_X_dyn_, J_U_dyn_, J_T_dyn_, J_X_;
  mutable Eigen::VectorXd ws_rec_, ws_dyn_;
  mutable std::unique_ptr<detail::PairRunner> pair_;
};

}  // namespace priortrack::gp
