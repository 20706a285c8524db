// priortrack/gp/pose_prior.h — the learned reconstruction GP as a prior over (latent, pose).
//
// Given the (active) training latent positions X (m x d), the mean-subtracted training poses
// Y (m x D), their mean mu, the scales W = diag(w_1..w_D) and the RBF kernel k_Y (eq. 5.4),
// the joint density of a new latent position x and pose y has (ch. 5.1.1, eqs. 5.11-5.13;
// identical in the GPDM, eqs. 6.24-6.25):
//
//   mu_Y(x)      = mu + Y^T K_Y^-1 k_Y(x)                                          (5.12)
//   sigma^2(x)   = k_Y(x, x) - k_Y(x)^T K_Y^-1 k_Y(x)                              (5.13)
//   L(x, y)      = |W (y - mu_Y(x))|^2 / (2 sigma^2(x)) + D/2 ln sigma^2(x) + |x|^2/2  (5.11)
//
// with k_Y(x)_i = k_Y(x_i, x) (no noise term) and k_Y(x, x) = beta1 + 1/beta3 (noise
// included: sigma^2 is the predictive variance of a pose coordinate before scaling by W).
// sigma^2(x) >= 1/beta3 in exact arithmetic; rounding below that floor is clamped to it
// (and the gradient of the clamped value is 0).
//
// Construction precomputes K_Y^-1 Y (m x D) and K_Y^-1 (m x m), so each query costs one
// m-vector of kernel values, one m x m and one m x D matrix-vector product. The query
// functions are const, thread-compatible and allocation-free when given a Workspace (one per
// thread) and pre-sized outputs; Jacobians are column-major Eigen matrices, filled only
// when a non-null pointer is passed (a Ceres cost function copies them into its row-major
// blocks).
//
// For tracking (eq. 6.26) the terms are also offered separately: L = 1/2 |r|^2 + V with the
// whitened residual r = W (y - mu_Y(x)) / sigma(x) (D values) and V = D/2 ln sigma^2 + |x|^2/2.
//
//   gp::PosePrior::Workspace ws(prior);
//   Eigen::VectorXd y(prior.pose_dim());
//   Eigen::MatrixXd J_y_x(prior.pose_dim(), prior.latent_dim());
//   Eigen::VectorXd J_var_x(prior.latent_dim());
//   const double var = prior.predict(x, ws, y, &J_y_x, &J_var_x);
#pragma once

#include <Eigen/Core>
#include <string>

#include "priortrack/gp/kernel.h"
#include "priortrack/gp/optimizer.h"

namespace priortrack::gp {

struct FitLatentOptions {
  /// SCG by default: its step length comes from the curvature along the search direction,
  /// whereas L-BFGS's first unit step along a steep gradient can leap out of the narrow basin
  /// around the training data into the flat far-field valley of L (fig. 5.6).
  OptimizerMethod method = OptimizerMethod::kScaledConjugateGradient;
  int max_iterations = 200;
  double gradient_tolerance = 1e-9;
  double function_tolerance = 1e-12;
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

struct FitLatentResult {
  Eigen::VectorXd x;          ///< arg min_x L(x, y) found
  double objective = 0.0;     ///< L(x, y) there
  int iterations = 0;
  bool converged = false;
};

/// The scales W that minimise the reconstruction term of eqs. 5.7 / 6.12 for fixed X and
/// kernel: w_j = sqrt(N / (y_j^T K_Y^-1 y_j + 1/kappa^2)) (kappa^2 = w_prior_variance; 0: no
/// prior). Throws InvalidArgument when a column is zero without a prior (no finite optimum)
/// or K_Y cannot be factorised.
Eigen::VectorXd closed_form_scales(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                   const RbfKernel& kernel, double w_prior_variance);

class PosePrior {
 public:
  /// Scratch buffers for one thread's queries (sized for the prior it was made for).
  struct Workspace {
    explicit Workspace(const PosePrior& prior);
    Eigen::VectorXd k;        ///< k_Y(x), m
    Eigen::VectorXd Kinv_k;   ///< K_Y^-1 k_Y(x), m
    Eigen::MatrixXd J_k_x;    ///< d k_Y(x)/dx, m x d
    Eigen::VectorXd mean;     ///< D
    Eigen::MatrixXd J_mean_x; ///< D x d
    Eigen::VectorXd J_var_x;  ///< d
  };

  PosePrior() = default;
  /// Factorises K_Y (with escalating jitter if needed; throws InvalidArgument if even that
  /// fails or the sizes disagree). Y holds mean-subtracted poses, one per row.
  PosePrior(Eigen::MatrixXd X, Eigen::MatrixXd Y, Eigen::VectorXd mean, Eigen::VectorXd W, RbfKernel kernel);
  /// Rebuilds a prior from stored precomputations (model files): no factorisation, so the
  /// predictions are bit-identical to those of the prior that produced them.
  static PosePrior from_precomputed(Eigen::MatrixXd X, Eigen::MatrixXd Y, Eigen::VectorXd mean, Eigen::VectorXd W,
                                    RbfKernel kernel, Eigen::MatrixXd Kinv, Eigen::MatrixXd Kinv_Y, double jitter);

  int size() const { return static_cast<int>(X_.rows()); }       ///< m
  int latent_dim() const { return static_cast<int>(X_.cols()); } ///< d
  int pose_dim() const { return static_cast<int>(Y_.cols()); }   ///< D
  const Eigen::MatrixXd& latent_positions() const { return X_; }
  const Eigen::MatrixXd& training_poses() const { return Y_; }    ///< mean-subtracted
  const Eigen::VectorXd& pose_mean() const { return mean_; }
  const Eigen::VectorXd& scales() const { return W_; }
  const RbfKernel& kernel() const { return kernel_; }
  const Eigen::MatrixXd& inverse_kernel_matrix() const { return Kinv_; }
  const Eigen::MatrixXd& inverse_kernel_times_poses() const { return Kinv_Y_; }
  /// Diagonal jitter that the factorisation of K_Y needed (0 normally).
  double jitter() const { return jitter_; }

  /// mu_Y(x) (eq. 5.12) into `y` (D); J_mean_x (D x d) when non-null.
  void mean(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> y,
            Eigen::MatrixXd* J_mean_x = nullptr) const;
  /// sigma^2(x) (eq. 5.13); its gradient (d) when non-null.
  double variance(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::VectorXd* J_var_x = nullptr) const;
  /// Both at once (one kernel evaluation); returns sigma^2(x).
  double predict(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> mean,
                 Eigen::MatrixXd* J_mean_x = nullptr, Eigen::VectorXd* J_var_x = nullptr) const;
  /// The Jacobians of the last predict(x, ws, ...) on this workspace (same x; `variance` what it
  /// returned) without recomputing the prediction: for callers that evaluate a point first
  /// without and then with Jacobians (a solver's accepted step).
  void predict_jacobians(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, double variance,
                         Eigen::MatrixXd* J_mean_x, Eigen::VectorXd* J_var_x) const;

  /// L(x, y) of eq. 5.11 with gradients in x (d) and y (D) when non-null.
  double neg_log_likelihood(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
                            Workspace& ws, Eigen::VectorXd* J_L_x = nullptr, Eigen::VectorXd* J_L_y = nullptr) const;
  /// r = W (y - mu_Y(x)) / sigma(x) into `r` (D); J_r_x (D x d) and the diagonal of J_r_y (D,
  /// equal to w / sigma) when non-null.
  void whitened_residual(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
                         Workspace& ws, Eigen::Ref<Eigen::VectorXd> r, Eigen::MatrixXd* J_r_x = nullptr,
                         Eigen::VectorXd* J_r_y_diagonal = nullptr) const;
  /// V(x) = D/2 ln sigma^2(x) + |x|^2/2, the part of L that is not a squared residual (also
  /// the whole reconstruction term when y = mu_Y(x) is assumed, end of ch. 6.2).
  double latent_term(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::VectorXd* J_V_x = nullptr) const;

  /// Rows of Xq (n x d): means (n x D) and/or variances (n), via blocked products.
  void predict_batch(const Eigen::Ref<const Eigen::MatrixXd>& Xq, Eigen::MatrixXd* means,
                     Eigen::VectorXd* variances) const;

  /// Row index of the training pose closest to `y` in the scaled metric |W (y - y_i)|
  /// (`y` not mean-subtracted).
  int nearest_training_pose(const Eigen::Ref<const Eigen::VectorXd>& y) const;
  /// arg min_x L(x, y) by L-BFGS from x0 (ch. 7.1.2 starts at the latent position of the
  /// nearest training pose).
  FitLatentResult fit_latent(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::Ref<const Eigen::VectorXd>& x0,
                             const FitLatentOptions& options = {}) const;

 private:
  double clamp_variance(double raw, bool* clamped) const;

  Eigen::MatrixXd X_, Y_;
  Eigen::VectorXd mean_, W_, W2_;
  RbfKernel kernel_;
  Eigen::MatrixXd Kinv_, Kinv_Y_;
  double jitter_ = 0.0;
};

}  // namespace priortrack::gp
