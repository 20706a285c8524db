// priortrack/gp/dynamics_prior.h — the learned GPDM latent dynamics as a prior over new
// latent trajectories (ch. 6.1, eqs. 6.9, 6.14-6.17; ch. 6.2).
//
// Training transitions x_in -> x_out (X_in, X_out: N' x d, see gp/sequences.h) with the
// linear + RBF kernel k_X (alpha1..alpha4, gp/kernel.h) define a GP on the first-order map
// x_t = f(x_t-1) + noise. For one step (Algorithm 1 of ch. 6.2):
//
//   mu_X(x)       = X_out^T K_X^-1 k_X(x)
//   sigma_X^2(x)  = k_X(x, x) - k_X(x)^T K_X^-1 k_X(x)     (k_X(x, x) includes 1/alpha4)
//
// (each latent coordinate has the same variance, clamped below at the noise variance 1/alpha4,
// which it cannot undercut in exact arithmetic). predict(), mean() and variance() are
// allocation-free with a Workspace and pre-sized outputs; the window functions allocate their
// small T x T / N' x T temporaries. For a window of new latent points
// x'_1..x'_T that follows a fixed point x'_0 (the previous MAP estimate, eq. 6.16), the
// density of the new motion with the training data held fixed (eq. 6.14) is the Gaussian
// conditional of the new outputs X'_out = [x'_1..x'_T] given the new inputs
// X'_in = [x'_0..x'_T-1] and the training pairs: with K_* = k_X(X_in, X'_in) (N' x T) and
// K_** = k_X(X'_in, X'_in) + I/alpha4,
//
//   M = K_*^T K_X^-1 X_out                (T x d, row t = mean of x'_t)
//   C = K_** - K_*^T K_X^-1 K_*           (T x T, shared by the d coordinates)
//   -ln p(X'_out | X'_in, X, alpha) = d/2 ln|C| + 1/2 tr(C^-1 (X'_out - M)(X'_out - M)^T) + const.
//
// Tracking anneals it by an exponent lambda (ch. 6.2: "raising the dynamics density to a small
// exponent ... for which the kernel matrix must also be updated to include X'_t"; lambda = 0.5):
//
//   E_dyn(X'; lambda) = lambda (d/2 ln|C| + 1/2 tr(C^-1 E E^T)),  E = X'_out - M.
//
// For a least-squares solver the two parts are offered separately: the whitened transition
// residuals r = sqrt(lambda) L_C^-1 E (T*d values, C = L_C L_C^T, so 1/2 |r|^2 is the trace
// part) with their Jacobian, and the log-determinant part lambda d/2 ln|C| with its gradient.
// Window matrices hold one latent point per row; residuals and parameters are flattened
// row-major (index t*d + c, i.e. frame by frame, as Ceres parameter blocks of size d).
// With T = 1 the density is the one-step Gaussian N(x'_1; mu_X(x'_0), sigma_X^2(x'_0) I).
//
// Numerics of C. Writing K_X = F + I/alpha4 and K_** = F_** + I/alpha4 (F the noise-free
// kernel values),
//
//   C = I/alpha4 + (F_** - K_*^T K_X^-1 K_*),
//
// and the bracket is the posterior covariance of the noise-free map at X'_in, positive
// semi-definite: the spectrum of C is bounded below by the noise variance 1/alpha4 exactly.
// A Balanced GPDM learns a tiny noise (alpha4 ~ 3e6 - 1e7 on the CMU walks), so C is a small
// remainder of a subtraction of O(alpha1 + alpha3 |x|^2) terms. The window functions therefore
// (1) form the subtracted term as V^T V with V = L_X^-1 K_* from the Cholesky factor L_X of
// K_X (a Gram matrix, never the explicit inverse, whose rounding grows with cond(K_X) ~
// alpha4) and the mean as M = V^T (L_X^-1 X_out) (K_X^-1 X_out grows like alpha4, and its
// product with K_* cancels), (2) symmetrise, and (3) floor the eigenvalues of C at 1/alpha4,
//
//   C = U diag(l) U^T  ->  C_f = U diag(max(l_i, 1/alpha4)) U^T,
//
// which changes nothing in exact arithmetic and removes the negative or sub-noise eigenvalues
// that rounding leaves. The factor L_C of C_f comes from a QR factorisation of
// diag(sqrt(max(l, 1/alpha4))) U^T (no squaring), and ln|C_f| = sum ln max(l_i, 1/alpha4), so
// they only fail for non-finite input (InvalidArgument). The gradients differentiate C_f as
// computed: dC_f = U (Phi o (U^T dC U)) U^T (Daleckii-Krein), Phi_ij the divided difference
// (f(l_i) - f(l_j)) / (l_i - l_j) of f(l) = max(l, 1/alpha4) (f'(l_i) when l_i = l_j), which is
// the identity map when no eigenvalue is floored.
//
// Fair samples (fig. 6.3f) come in two kinds: kMarginal draws
// x_t ~ N(mu_X(x_t-1), sigma_X^2(x_t-1) I) from the training GP alone; kSequential draws
// exactly from the GP by adding every sampled transition to the conditioning set (a growing
// Cholesky factor), so a trajectory never revisits a state with fresh independent noise.
// kMean follows the mean prediction.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "priortrack/gp/kernel.h"

namespace priortrack::gp {

enum class DynamicsSampling { kMean, kMarginal, kSequential };

class DynamicsPrior {
 public:
  struct Workspace {
    explicit Workspace(const DynamicsPrior& prior);
    Eigen::VectorXd k, Kinv_k;  ///< N'
    Eigen::MatrixXd J_k_x;      ///< N' x d
    Eigen::VectorXd next;       ///< d
  };

  DynamicsPrior() = default;
  /// Factorises K_X (escalating jitter if needed; InvalidArgument if that fails or sizes
  /// disagree).
  DynamicsPrior(Eigen::MatrixXd X_in, Eigen::MatrixXd X_out, LinearRbfKernel kernel);
  /// From stored precomputations (model files): predictions are bit-identical.
  static DynamicsPrior from_precomputed(Eigen::MatrixXd X_in, Eigen::MatrixXd X_out, LinearRbfKernel kernel,
                                        Eigen::MatrixXd Kinv, Eigen::MatrixXd Kinv_X_out, double jitter);

  int size() const { return static_cast<int>(X_in_.rows()); }       ///< N'
  int latent_dim() const { return static_cast<int>(X_in_.cols()); } ///< d
  const Eigen::MatrixXd& inputs() const { return X_in_; }
  const Eigen::MatrixXd& outputs() const { return X_out_; }
  const LinearRbfKernel& kernel() const { return kernel_; }
  const Eigen::MatrixXd& inverse_kernel_matrix() const { return Kinv_; }
  const Eigen::MatrixXd& inverse_kernel_times_outputs() const { return Kinv_X_out_; }
  double jitter() const { return jitter_; }

  /// mu_X(x) into `next` (d), J (d x d) when non-null; returns sigma_X^2(x) and its gradient.
  double predict(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> next,
                 Eigen::MatrixXd* J_mean_x = nullptr, Eigen::VectorXd* J_var_x = nullptr) const;
  void mean(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> next,
            Eigen::MatrixXd* J_mean_x = nullptr) const;
  double variance(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::VectorXd* J_var_x = nullptr) const;

  /// E_dyn of a window (T x d) after `previous` (d); gradient w.r.t. the window (T x d) when
  /// non-null. lambda > 0 (1: the plain conditional density, 0.5 when tracking).
  double window_energy(const Eigen::Ref<const Eigen::VectorXd>& previous, const Eigen::Ref<const Eigen::MatrixXd>& window,
                       double lambda, Eigen::MatrixXd* J_window = nullptr) const;
  /// r = sqrt(lambda) L_C^-1 (X'_out - M), T*d values; J_r_window (T*d x T*d) when non-null.
  void window_residuals(const Eigen::Ref<const Eigen::VectorXd>& previous, const Eigen::Ref<const Eigen::MatrixXd>& window,
                        double lambda, Eigen::VectorXd& r, Eigen::MatrixXd* J_r_window = nullptr) const;
  /// lambda d/2 ln|C|, gradient w.r.t. the window (T x d) when non-null.
  double window_log_det(const Eigen::Ref<const Eigen::VectorXd>& previous, const Eigen::Ref<const Eigen::MatrixXd>& window,
                        double lambda, Eigen::MatrixXd* J_window = nullptr) const;

  struct Window;
  /// The conditionals of the last window evaluated through it, kept for the next call: a solver
  /// evaluates a point first without and then (an accepted step) with derivatives, and the
  /// second call then only adds what the derivatives need. One thread at a time.
  class WindowCache {
   public:
    WindowCache();
    ~WindowCache();
    WindowCache(WindowCache&&) noexcept;
    WindowCache& operator=(WindowCache&&) noexcept;

   private:
    friend class DynamicsPrior;
    std::unique_ptr<Window> w_;
    Eigen::VectorXd previous_;
    Eigen::MatrixXd window_;
    bool valid_ = false, derivatives_ = false;
  };

  /// window_residuals and window_log_det from one evaluation of the window conditionals (the
  /// tracker needs both at every step); returns lambda d/2 ln|C|. With a cache, a call on the
  /// same (previous, window) as the cache's last one reuses its conditionals (same values).
  double window_residuals_and_log_det(const Eigen::Ref<const Eigen::VectorXd>& previous,
                                      const Eigen::Ref<const Eigen::MatrixXd>& window, double lambda,
                                      Eigen::VectorXd& r, Eigen::MatrixXd* J_r_window = nullptr,
                                      Eigen::MatrixXd* J_log_det_window = nullptr, WindowCache* cache = nullptr) const;

  /// A trajectory of `steps` + 1 rows starting at x0 (row 0), drawn with `seed`.
  Eigen::MatrixXd sample(const Eigen::Ref<const Eigen::VectorXd>& x0, int steps, std::uint64_t seed,
                         DynamicsSampling mode) const;

 private:
  void compute_window(const Eigen::Ref<const Eigen::VectorXd>& previous, const Eigen::Ref<const Eigen::MatrixXd>& window,
                      Window& w, bool for_derivatives) const;
  /// What the derivatives need beyond the values (K_X^-1 K_* from w.V).
  void add_derivative_terms(Window& w) const;
  void window_gradient(const Window& w, double lambda, bool trace_part, bool log_det_part, Eigen::MatrixXd& J) const;
  void window_residuals(const Window& w, double lambda, Eigen::VectorXd& r, Eigen::MatrixXd* J_r_window) const;

  Eigen::MatrixXd X_in_, X_out_, Kinv_, Kinv_X_out_;
  Eigen::MatrixXd L_;  ///< lower Cholesky factor of K_X + jitter I (window conditionals)
  Eigen::MatrixXd Z_;  ///< L_^-1 X_out (window means)
  LinearRbfKernel kernel_;
  double jitter_ = 0.0;
};

}  // namespace priortrack::gp
