// priortrack/gp/sgplvm.h — Scaled Gaussian Process Latent Variable Model (ch. 5.1).
//
// Model (eqs. 5.3-5.6): mean-subtracted poses Y (N x D) are a GP function of latent positions
// X (N x d) with the RBF kernel k_Y (eq. 5.4, beta1..beta3) and per-dimension scales
// W = diag(w_1..w_D). Priors: x_i ~ N(0, I), p(beta_i) ~ 1/beta_i, W uniform — or, optionally,
// a weak Gaussian prior w_j ~ N(0, kappa^2) (see below). Learning minimises the negative log
// posterior (eq. 5.7)
//
//   L_learn = D/2 ln|K_Y| + 1/2 tr(K_Y^-1 Y W^2 Y^T) + 1/2 sum_i |x_i|^2 + sum_i ln beta_i
//             - N ln|W|  [+ sum_j w_j^2 / (2 kappa^2)]
//
// over X, ln beta and ln w (log-parameters keep beta, w positive; L_learn is the same function,
// merely reparameterised) with analytic gradients and L-BFGS or SCG (gp/optimizer.h).
//
// Constant pose coordinates: for a column y_j that never varies, w_j^2 y_j^T K^-1 y_j = 0 and
// -N ln w_j decreases without bound, so L_learn has no minimum. The thesis removes such
// columns before learning (ch. 5.1.2; motion/pose_layout.h does it for joint angles). learn()
// refuses them with an InvalidArgument naming the columns unless `w_prior_variance` > 0
// (kappa^2), which bounds w_j at about sqrt(N) kappa for a constant column; J. Wang's GPDM code
// uses kappa^2 = 1e6. With kappa^2 that large the prior has negligible effect on varying
// columns. The prior is meant for *nearly* constant columns: an exactly constant one (set to
// zero after mean subtraction, see training_data.h) still adds 1/2 ln|K_Y| without a data
// term, rewarding a shrinking kernel scale (beta1 -> 0, beta3 -> infinity), so the objective
// is unbounded below and learning ends at the iteration limit.
//
// Active set (subset of data, ch. 5.1.3): the prior of eq. 5.11 is built from m points chosen
// greedily, one at a time, as the point of largest reconstruction variance sigma^2 (eq. 5.13)
// given those already chosen (a pivoted partial Cholesky of K_Y, O(N m^2)). When
// 0 < active_set_size < N, learning alternates for `active_set_rounds` rounds, following
// Lawrence's IVM-GPLVM scheme that the thesis cites (learning uses all data):
//   1. select the active set A from the current X and kernel;
//   2. minimise L_learn restricted to A (eq. 5.7 with N = m) over X_A, ln beta and ln w;
//   3. move every inactive latent position to arg min_x L(x, y_i) (eq. 5.11) under the GP
//      built from A, from two starts — its current position and the latent position of the
//      active pose nearest to y_i (the protocol of ch. 7.1.2) — keeping the better optimum.
// The learned model keeps the last active set; all N latent positions stay available for
// plots, jumps and nearest-pose starts. Otherwise the full objective is minimised once.
// `optimize_latent = false` keeps X at its initialisation and learns only the kernel and the
// scales (fig. 5.8).
//
//   gp::SgplvmOptions options;           // d = 2, PCA start
//   options.active_set_size = 22;        // fig. 5.9 (left)
//   gp::LearnSummary summary;
//   const gp::Sgplvm model = gp::Sgplvm::learn(Y, {}, options, &summary);
//   gp::PosePrior::Workspace ws(model.pose_prior());
//   const double L = model.pose_prior().neg_log_likelihood(x, y, ws);
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "priortrack/gp/kernel.h"
#include "priortrack/gp/latent_init.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/optimizer.h"
#include "priortrack/gp/pose_prior.h"
#include "priortrack/gp/training_data.h"

namespace priortrack::gp {

namespace detail {
class ReconstructionTerm;
}

struct SgplvmOptions {
  int latent_dim = 2;  ///< the thesis's SGPLVMs are 2-D (ch. 5.1.2)
  LatentInit init = LatentInit::kPca;
  LatentInitOptions init_options;
  TrainingDataOptions data;        ///< subsampling (replicate_first_pose is ignored here)
  int active_set_size = 0;         ///< m; 0 or >= N: every point
  int active_set_rounds = 8;       ///< alternations when an active set is used
  FitLatentOptions inactive_fit;   ///< step 3 of the active-set scheme
  RbfKernel initial_kernel{1.0, 1.0, 1.0};  ///< "the hyperparameters were initially set to one"
  double w_prior_variance = 0.0;   ///< kappa^2 of the optional Gaussian prior on w; 0: uniform (eq. 5.6)
  double constant_column_tolerance = 1e-10;  ///< see constant_columns()
  bool optimize_latent = true;     ///< false: keep X fixed at the initialisation (fig. 5.8)
  OptimizerOptions optimizer;      ///< per round when an active set is used

  bool IsValid(std::string* error) const;
};

/// Greedy subset-of-data selection (ch. 5.1.3): m row indices of X, each the point of largest
/// sigma^2 (eq. 5.13) given the previously chosen ones; ties go to the lowest index (so the
/// first choice is row 0, all prior variances being equal). Requires 1 <= m <= N.
std::vector<int> select_active_set(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& kernel, int m);

/// L_learn (eq. 5.7) as a DifferentiableFunction of
///   p = [vec(X) (column-major N*d, absent when X is fixed) | ln beta1..3 | ln w_1..w_D].
/// Holds workspaces: evaluate() is const but not thread-safe.
class SgplvmObjective final : public DifferentiableFunction {
 public:
  /// `Y` mean-subtracted (N x D). With `fixed_latent` non-null, X is that matrix and is not a
  /// parameter.
  SgplvmObjective(Eigen::MatrixXd Y, int latent_dim, double w_prior_variance,
                  const Eigen::MatrixXd* fixed_latent = nullptr);
  ~SgplvmObjective() override;
  SgplvmObjective(const SgplvmObjective&) = delete;
  SgplvmObjective& operator=(const SgplvmObjective&) = delete;

  int num_parameters() const override;
  bool evaluate(const double* parameters, double* value, double* gradient) const override;

  Eigen::VectorXd pack(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& kernel,
                       const Eigen::Ref<const Eigen::VectorXd>& w) const;
  void unpack(const Eigen::Ref<const Eigen::VectorXd>& parameters, Eigen::MatrixXd* X, RbfKernel* kernel,
              Eigen::VectorXd* w) const;

 private:
  Eigen::MatrixXd Y_;
  int d_;
  double w_prior_variance_;
  bool latent_free_;
  Eigen::MatrixXd fixed_X_;
  std::unique_ptr<detail::ReconstructionTerm> term_;
  mutable Eigen::MatrixXd X_, J_X_;
};

class Sgplvm {
 public:
  /// Learns from `poses` (N x D, rows = poses, not mean-subtracted; sequences stacked with
  /// `lengths`, empty = one). Throws InvalidArgument for invalid options or data (including
  /// constant columns without a W prior) and Error when learning ends without a usable model
  /// (the message says why); otherwise `summary` (optional) tells how it went.
  static Sgplvm learn(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& lengths,
                      const SgplvmOptions& options, LearnSummary* summary = nullptr);

  /// Assembles a model from learned parts (`data.Y` mean-subtracted, X: one latent row per
  /// training row, `active_set` sorted or not, empty = all rows).
  Sgplvm(TrainingSet data, Eigen::MatrixXd X, RbfKernel kernel, Eigen::VectorXd W, std::vector<int> active_set);

  const PosePrior& pose_prior() const { return prior_; }
  const Eigen::MatrixXd& latent_positions() const { return X_; }  ///< all N training rows
  const Eigen::MatrixXd& training_poses() const { return data_.Y; } ///< mean-subtracted, N x D
  const Eigen::VectorXd& pose_mean() const { return data_.mean; }
  const std::vector<int>& sequence_lengths() const { return data_.sequence_lengths; }
  const std::vector<int>& active_set() const { return active_; }
  const Eigen::VectorXd& scales() const { return prior_.scales(); }
  const RbfKernel& kernel() const { return prior_.kernel(); }
  int latent_dim() const { return static_cast<int>(X_.cols()); }
  int pose_dim() const { return static_cast<int>(data_.Y.cols()); }
  int size() const { return static_cast<int>(X_.rows()); }
  /// Options the model was learned with that matter for reporting (w prior).
  double w_prior_variance() const { return w_prior_variance_; }
  void set_w_prior_variance(double v) { w_prior_variance_ = v; }

  /// L_learn (eq. 5.7) of the model over its active set (all points without one).
  double learning_objective() const;

  /// arg min_x L(x, y) (eq. 5.11) from the latent position of the training pose nearest to y
  /// (scaled metric), as in the generalisation experiments of ch. 7.1.2.
  FitLatentResult fit_latent(const Eigen::Ref<const Eigen::VectorXd>& y, const FitLatentOptions& options = {}) const;

  /// Model file of type "sgplvm" (gp/model_file.h).
  void save(const std::filesystem::path& path, const ModelMetadata& metadata = {}) const;
  static Sgplvm load(const std::filesystem::path& path, ModelMetadata* metadata = nullptr);

 private:
  Sgplvm() = default;
  TrainingSet data_;
  Eigen::MatrixXd X_;
  std::vector<int> active_;
  PosePrior prior_;
  double w_prior_variance_ = 0.0;
};

}  // namespace priortrack::gp
