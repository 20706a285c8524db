// priortrack/gp/gpdm.h — Gaussian Process Dynamical Model and Balanced GPDM (ch. 6.1).
//
// A GPDM pairs the reconstruction GP of the SGPLVM (poses from latent positions, RBF kernel
// beta1..beta3, scales W; eq. 6.5) with a GP over first-order latent dynamics (linear + RBF
// kernel alpha1..alpha4; eq. 6.9). Several training sequences share one latent space: X_in
// and X_out skip the transitions between sequences, and the first latent position of every
// sequence gets an isotropic Gaussian prior (ch. 6.1). Learning minimises (eq. 6.12, 6.13)
//
//   L = lambda [d/2 ln|K_X| + 1/2 tr(K_X^-1 X_out X_out^T)]
//       + 1/2 sum_{sequences s} |x_(s,1)|^2
//       - N ln|W| + D/2 ln|K_Y| + 1/2 tr(K_Y^-1 Y W^2 Y^T)
//       + sum_i ln alpha_i + sum_i ln beta_i              [+ sum_j w_j^2 / (2 kappa^2)]
//
// over X, ln alpha, ln beta, ln w, with lambda = 1 for the GPDM and lambda = D/d for the
// Balanced GPDM (eq. 6.13 rescales exactly the two dynamics terms; the reference MATLAB code
// also rescales the x_1 prior, which makes no difference for lambda = 1). Constant pose
// columns are handled as in sgplvm.h (refused unless kappa^2 > 0). Cyclic sequences may
// replicate their first pose at the end (TrainingDataOptions::replicate_first_pose,
// ch. 6.1.3).
//
// The objective has no minimum when every hyperparameter is free: scaling the latent space,
// X -> s X, with beta2 -> beta2 / s^2 and (alpha1, alpha2, alpha4) -> (s^2 alpha1,
// alpha2 / s^2, alpha4 / s^2) leaves the reconstruction term unchanged and multiplies K_X by
// s^2, so L changes by (lambda d N' - 4) ln s + (s^2 - 1) sum |x_1|^2 / 2 (N' transitions;
// the -4 ln s from the 1/alpha, 1/beta priors) and tends to -infinity as s -> 0: the latent
// space slowly collapses. Learning is therefore stopped by the iteration limit, as in the
// reference code (1000 SCG iterations; OptimizerOptions::max_iterations defaults to 1000) and
// the summary reports NO_CONVERGENCE. Holding the dynamics hyperparameters fixed
// (optimize_dynamics_hyperparameters = false; N. Lawrence's suggestion, quoted in J. Wang's
// code) makes the objective bounded below, but then the noise level 1/alpha4 sets the latent
// scale and the optimum is a small latent space: early stopping remains the practical rule.
//
// Constant pose columns kept with a W prior (w_prior_variance > 0) add 1/2 ln|K_Y| each
// without a data term, which rewards shrinking the kernel's overall scale (beta1 -> 0,
// beta3 -> infinity; an exact symmetry of the other columns' likelihood together with W):
// another unbounded direction. Remove constant columns (ch. 5.1.2) whenever possible.
//
// After learning, pose_prior() gives mu_Y, sigma^2 and L(x, y) (eqs. 6.24-6.25, 5.11) and
// dynamics() the dynamics GP (mean prediction of Algorithm 1, the window density of
// eqs. 6.14-6.17 with tracking's annealing exponent lambda = 0.5, samples for fig. 6.3f).
// window_energy() combines them into the prior part of the tracking objective F_t (eq. 6.26)
// under the approximation of eq. 6.17:
//
//   E(X', Y') = E_dyn(X'; lambda) + sum_j L(x'_j, y'_j).
//
//   gp::GpdmOptions options;            // d = 3, PCA start, GPDM
//   options.balanced = true;            // B-GPDM, lambda = D/d
//   options.data.replicate_first_pose = true;
//   gp::LearnSummary summary;
//   const gp::Gpdm model = gp::Gpdm::learn(Y, lengths, options, &summary);
//   model.save("walk.model");
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "priortrack/gp/dynamics_prior.h"
#include "priortrack/gp/kernel.h"
#include "priortrack/gp/latent_init.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/optimizer.h"
#include "priortrack/gp/pose_prior.h"
#include "priortrack/gp/sequences.h"
#include "priortrack/gp/training_data.h"

namespace priortrack::gp {

namespace detail {
class ReconstructionTerm;
class DynamicsTerm;
class PairRunner;
}  // namespace detail

/// Annealing exponent of the dynamics when tracking (ch. 6.2).
inline constexpr double kTrackingDynamicsLambda = 0.5;

struct GpdmOptions {
  int latent_dim = 3;  ///< "the smallest dimension for which we can robustly learn complex motions" (6.1.3)
  LatentInit init = LatentInit::kPca;
  LatentInitOptions init_options;
  TrainingDataOptions data;   ///< subsampling, replicate_first_pose for cyclic motions
  bool balanced = false;      ///< Balanced GPDM (eq. 6.13)
  double dynamics_weight = 0; ///< lambda; <= 0: 1 for the GPDM, D/d when balanced
  RbfKernel initial_pose_kernel{1.0, 1.0, 1.0};             ///< "hyperparameters were initially set to one"
  LinearRbfKernel initial_dynamics_kernel{1.0, 1.0, 1.0, 1.0};
  double w_prior_variance = 0.0;  ///< kappa^2; 0: uniform prior on W
  double constant_column_tolerance = 1e-10;
  bool optimize_latent = true;
  /// false: hold alpha at initial_dynamics_kernel (Lawrence's suggestion, see above; bounds the
  /// objective below).
  bool optimize_dynamics_hyperparameters = true;
  /// 0: ln W is optimised jointly with everything else. k > 0: the reference code's schedule —
  /// W is excluded from the gradient parameters and set to its closed-form optimum
  /// (closed_form_scales(), pose_prior.h) before every k optimiser iterations; each block
  /// restarts the optimiser, and optimizer.max_iterations counts all blocks together.
  int scale_update_interval = 0;
  /// Scaled conjugate gradients by default (the reference code's optimiser): L-BFGS lowers the
  /// unbounded objective faster, but the dynamics it reaches extrapolate badly (sampled
  /// trajectories leave the training data and diverge; docs/results/gp.md), at no gain in
  /// tracking accuracy.
  OptimizerOptions optimizer = scaled_conjugate_gradient_options();
  /// Threads for the objective and its gradient (OpenMP): the reconstruction and dynamics
  /// terms run side by side. Results are bit-identical for every thread count.
  int threads = 1;
  /// M inducing points for sparse learning (gp/sparse_gpdm.h: O(N M^2), the model keeps the M
  /// points only); 0, or M >= the number of training poses: the full GPDM. Sparse learning
  /// needs every part free (optimize_latent, optimize_dynamics_hyperparameters, no
  /// scale_update_interval).
  int inducing = 0;

  bool IsValid(std::string* error) const;
};

/// The GPDM objective above as a DifferentiableFunction of
///   p = [vec(X) (column-major, absent when fixed) | ln beta1..3 | ln alpha1..4 (absent when
///        fixed) | ln w_1..D (absent when fixed)].
/// evaluate() is const but uses internal workspaces: not thread-safe (it may itself use
/// set_threads() threads, with bit-identical results for every count).
class GpdmObjective final : public DifferentiableFunction {
 public:
  /// `Y` mean-subtracted (N x D), `lengths` the stacked sequences (each >= 2 poses). Non-null
  /// `fixed_latent` / `fixed_dynamics_kernel` / `fixed_scales` hold X / alpha / W constant
  /// (not parameters).
  GpdmObjective(Eigen::MatrixXd Y, std::vector<int> lengths, int latent_dim, double dynamics_weight,
                double w_prior_variance, const Eigen::MatrixXd* fixed_latent = nullptr,
                const LinearRbfKernel* fixed_dynamics_kernel = nullptr, const Eigen::VectorXd* fixed_scales = nullptr);
  ~GpdmObjective() override;
  GpdmObjective(const GpdmObjective&) = delete;
  GpdmObjective& operator=(const GpdmObjective&) = delete;

  int num_parameters() const override;
  bool evaluate(const double* parameters, double* value, double* gradient) const override;

  Eigen::VectorXd pack(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& pose_kernel,
                       const LinearRbfKernel& dynamics_kernel, const Eigen::Ref<const Eigen::VectorXd>& w) const;
  void unpack(const Eigen::Ref<const Eigen::VectorXd>& parameters, Eigen::MatrixXd* X, RbfKernel* pose_kernel,
              LinearRbfKernel* dynamics_kernel, Eigen::VectorXd* w) const;

  /// The objective's parts at `parameters` (for reports; total is what evaluate() returns).
  struct Terms {
    double reconstruction = 0;  ///< D/2 ln|K_Y| + 1/2 tr(...) - N ln|W| [+ W prior]
    double dynamics = 0;        ///< lambda [d/2 ln|K_X| + 1/2 tr(...)]
    double start_prior = 0;     ///< 1/2 sum |x_1|^2
    double hyper_prior = 0;     ///< sum ln alpha + sum ln beta
    double total = 0;
  };
  Terms terms(const Eigen::Ref<const Eigen::VectorXd>& parameters) const;

  const Transitions& transitions() const { return transitions_; }
  /// Adds the loop transition of the sequences flagged closed (one flag per sequence; gp/sequences.h).
  void close_sequences(const std::vector<bool>& closed) { transitions_ = make_transitions(lengths_, closed); }
  double dynamics_weight() const { return lambda_; }
  /// Threads for evaluate() (>= 1; default 1).
  void set_threads(int threads);
  int threads() const { return threads_; }

 private:
  Eigen::MatrixXd Y_;
  std::vector<int> lengths_;
  Transitions transitions_;
  int d_;
  double lambda_, w_prior_variance_;
  bool latent_free_, alpha_free_, w_free_;
  Eigen::MatrixXd fixed_X_;
  LinearRbfKernel fixed_alpha_;
  Eigen::VectorXd fixed_w_;
  std::unique_ptr<detail::ReconstructionTerm> reconstruction_;
  std::unique_ptr<detail::DynamicsTerm> dynamics_;
  mutable Eigen::MatrixXd X_, J_X_, J_X_reconstruction_, J_X_dynamics_;
  int threads_ = 1;
  mutable std::unique_ptr<detail::PairRunner> pair_;
};

class Gpdm {
 public:
  /// Learns from `poses` (N x D, not mean-subtracted; sequences stacked per `lengths`, each of
  /// at least 2 poses; empty = one sequence). Throws InvalidArgument for invalid options or
  /// data, Error when learning ends without a usable model; `summary` reports the run.
  static Gpdm learn(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& lengths,
                    const GpdmOptions& options, LearnSummary* summary = nullptr);

  /// Assembles a model from learned parts (`data.Y` mean-subtracted).
  Gpdm(TrainingSet data, Eigen::MatrixXd X, RbfKernel pose_kernel, LinearRbfKernel dynamics_kernel, Eigen::VectorXd W,
       double dynamics_weight, double w_prior_variance = 0.0);

  /// The model a sparse learning run keeps (gp/sparse_gpdm.h): the 2K end points of the
  /// inducing `transitions` of X (stored as K sequences of length 2), the DTC pose prior of the
  /// whole training set `data` at them and the dynamics GP of those transitions.
  static Gpdm from_inducing(const TrainingSet& data, const Eigen::MatrixXd& X, const std::vector<int>& transitions,
                            const RbfKernel& pose_kernel, const LinearRbfKernel& dynamics_kernel, const Eigen::VectorXd& W,
                            double dynamics_weight, double w_prior_variance, double uu_jitter);

  /// "gpdm" (lambda = 1) or "bgpdm".
  std::string model_type() const;
  const PosePrior& pose_prior() const { return pose_; }
  const DynamicsPrior& dynamics() const { return dynamics_; }
  const Eigen::MatrixXd& latent_positions() const { return X_; }
  const Eigen::MatrixXd& training_poses() const { return data_.Y; }
  const Eigen::VectorXd& pose_mean() const { return data_.mean; }
  const std::vector<int>& sequence_lengths() const { return data_.sequence_lengths; }
  /// Rows added by replicate_first_pose (true) among the training rows.
  const std::vector<bool>& replica() const { return data_.replica; }
  /// Per sequence: closed into a loop (its last pose transitions to its first; training_data.h).
  const std::vector<bool>& closed_sequences() const { return data_.closed; }
  const Eigen::VectorXd& scales() const { return pose_.scales(); }
  const RbfKernel& pose_kernel() const { return pose_.kernel(); }
  const LinearRbfKernel& dynamics_kernel() const { return dynamics_.kernel(); }
  double dynamics_weight() const { return lambda_; }
  double w_prior_variance() const { return w_prior_variance_; }
  int latent_dim() const { return static_cast<int>(X_.cols()); }
  int pose_dim() const { return static_cast<int>(data_.Y.cols()); }
  int size() const { return static_cast<int>(X_.rows()); }

  /// Training poses of the sparse learning run that made this model (gp/sparse_gpdm.h; the
  /// model keeps only its inducing points), 0 for a full model.
  int sparse_training_size() const { return sparse_training_size_; }

  /// The learning objective (eq. 6.12 / 6.13, as GpdmObjective) at the model. A sparse model
  /// no longer holds the N poses of its objective: reconstruction, dynamics and total are NaN
  /// (the learn summary's final_objective is the sparse objective), the priors are evaluated.
  double learning_objective() const;
  GpdmObjective::Terms learning_terms() const;

  /// arg min_x L(x, y) (eq. 5.11) from the latent position of the nearest training pose.
  FitLatentResult fit_latent(const Eigen::Ref<const Eigen::VectorXd>& y, const FitLatentOptions& options = {}) const;

  /// E(X', Y') = E_dyn(X'; lambda) + sum_j L(x'_j, y'_j) for a window X' (T x d), Y' (T x D)
  /// after the fixed latent point `previous`; gradients (T x d, T x D) when non-null.
  double window_energy(const Eigen::Ref<const Eigen::VectorXd>& previous, const Eigen::Ref<const Eigen::MatrixXd>& X_window,
                       const Eigen::Ref<const Eigen::MatrixXd>& Y_window, double lambda,
                       Eigen::MatrixXd* J_X = nullptr, Eigen::MatrixXd* J_Y = nullptr) const;

  /// mu_Y for every row of X (n x d) -> n x D poses.
  Eigen::MatrixXd mean_poses(const Eigen::Ref<const Eigen::MatrixXd>& X) const;

  /// Model file of type model_type() (gp/model_file.h).
  void save(const std::filesystem::path& path, const ModelMetadata& metadata = {}) const;
  static Gpdm load(const std::filesystem::path& path, ModelMetadata* metadata = nullptr);

 private:
  Gpdm() = default;
  TrainingSet data_;
  Eigen::MatrixXd X_;
  PosePrior pose_;
  DynamicsPrior dynamics_;
  double lambda_ = 1.0;
  double w_prior_variance_ = 0.0;
  int sparse_training_size_ = 0;
};

}  // namespace priortrack::gp
