#include "priortrack/gp/dynamics_prior.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <random>

#include "gp/dense_core.h"
#include "gp/linalg.h"
#include "priortrack/core/error.h"

namespace priortrack::gp {


// Everything a window evaluation derives from (previous, window).
struct DynamicsPrior::Window {
  Eigen::Index T = 0;
  Eigen::MatrixXd X_in_new, X_out_new;  // T x d
  Eigen::MatrixXd Ks;                   // N' x T
  Eigen::MatrixXd Kss;                  // T x T (with noise)
  KernelTerms terms_ss;                 // of Kss
  Eigen::MatrixXd V;                    // L_X^-1 Ks, N' x T
  Eigen::MatrixXd Q;                    // K_X^-1 Ks, N' x T
  Eigen::MatrixXd M, E;                 // T x d
  Eigen::MatrixXd C, LC, Cinv;          // T x T; C is the floored C_f of the header
  Eigen::MatrixXd U;                    // eigenvectors of the unfloored C
  Eigen::VectorXd eigenvalues;          // of the unfloored C (ascending)
  Eigen::VectorXd floored;              // max(eigenvalues, 1/alpha4)
  bool any_floored = false;
  double noise = 0.0;                   // 1/alpha4
  Eigen::MatrixXd R;                    // L_C^-1 E (unscaled residuals), T x d
  double log_det = 0.0;
  // Column 0 of Ks, V and Q belongs to the window's first input, the fixed previous point:
  // a window kept across evaluations (WindowCache) computes it once while that point stays.
  Eigen::VectorXd first_input;
  bool first_V = false, first_Q = false;

  // dC_f = U (Phi o (U^T dC U)) U^T for a symmetric dC (header). Self-adjoint under the
  // trace inner product, so it also maps df/dC_f back to df/dC in reverse mode.
  Eigen::MatrixXd floor_derivative(const Eigen::MatrixXd& dC) const {
    if (!any_floored) return dC;
    Eigen::MatrixXd B = U.transpose() * dC * U;
    for (Eigen::Index i = 0; i < T; ++i)
      for (Eigen::Index j = 0; j < T; ++j) {
        const double li = eigenvalues[i], lj = eigenvalues[j];
        // f(l) = max(l, noise): divided difference, or f'(l) for equal eigenvalues.
        const double phi = (li != lj) ? (floored[i] - floored[j]) / (li - lj) : (li > noise ? 1.0 : 0.0);
        B(i, j) *= phi;
      }
    return U * B * U.transpose();
  }
};

DynamicsPrior::Workspace::Workspace(const DynamicsPrior& prior)
    : k(prior.size()), Kinv_k(prior.size()), J_k_x(prior.size(), prior.latent_dim()), next(prior.latent_dim()) {}

DynamicsPrior::DynamicsPrior(Eigen::MatrixXd X_in, Eigen::MatrixXd X_out, LinearRbfKernel kernel)
    : X_in_(std::move(X_in)), X_out_(std::move(X_out)), kernel_(kernel) {
  if (X_in_.rows() == 0 || X_in_.rows() != X_out_.rows() || X_in_.cols() != X_out_.cols())
    throw InvalidArgument("dynamics prior: expected matching non-empty X_in and X_out, found " +
                          detail::dims_text(X_in_.rows(), X_in_.cols()) + " and " + detail::dims_text(X_out_.rows(), X_out_.cols()));
  if (!X_in_.allFinite() || !X_out_.allFinite()) throw InvalidArgument("dynamics prior: non-finite latent positions");
  if (!kernel_.is_valid()) throw InvalidArgument("dynamics prior: kernel parameters must be finite and positive");
  Eigen::MatrixXd K, L, work;
  kernel_.matrix(X_in_, K);
  const detail::CholeskyOutcome chol = detail::cholesky_with_jitter(K, L);
  if (!chol.ok)
    throw InvalidArgument("dynamics prior: the " + detail::dims_text(K.rows(), K.cols()) +
                          " kernel matrix is not positive definite even with jitter");
  jitter_ = chol.jitter;
  L.triangularView<Eigen::StrictlyUpper>().setZero();
  detail::inverse_from_factor(L, Kinv_, work);
  Kinv_X_out_ = L.triangularView<Eigen::Lower>().solve(X_out_);
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(Kinv_X_out_);
  L_ = std::move(L);
  Z_ = L_.triangularView<Eigen::Lower>().solve(X_out_);
}

DynamicsPrior DynamicsPrior::from_precomputed(Eigen::MatrixXd X_in, Eigen::MatrixXd X_out, LinearRbfKernel kernel,
                                              Eigen::MatrixXd Kinv, Eigen::MatrixXd Kinv_X_out, double jitter) {
  const Eigen::Index n = X_in.rows(), d = X_in.cols();
  if (n == 0 || X_out.rows() != n || X_out.cols() != d || Kinv.rows() != n || Kinv.cols() != n ||
      Kinv_X_out.rows() != n || Kinv_X_out.cols() != d)
    throw InvalidArgument("dynamics prior: inconsistent precomputed sizes (X_in " + detail::dims_text(n, d) + ", X_out " +
                          detail::dims_text(X_out.rows(), X_out.cols()) + ", K^-1 " + detail::dims_text(Kinv.rows(), Kinv.cols()) + ")");
  if (!kernel.is_valid()) throw InvalidArgument("dynamics prior: kernel parameters must be finite and positive");
  DynamicsPrior p;
  p.X_in_ = std::move(X_in);
  p.X_out_ = std::move(X_out);
  p.kernel_ = kernel;
  p.Kinv_ = std::move(Kinv);
  p.Kinv_X_out_ = std::move(Kinv_X_out);
  p.jitter_ = jitter;
  // The window conditionals need the Cholesky factor, which files do not store: refactorise
  // K_X + jitter I exactly as the constructor did (same values, so the same factor).
  if (!p.X_in_.allFinite() || !p.X_out_.allFinite()) throw InvalidArgument("dynamics prior: non-finite latent positions");
  Eigen::MatrixXd K;
  p.kernel_.matrix(p.X_in_, K);
  K.diagonal().array() += jitter;
  if (!detail::cholesky_with_jitter(K, p.L_).ok)
    throw InvalidArgument("dynamics prior: the stored " + detail::dims_text(n, n) + " kernel matrix is not positive definite");
  p.L_.triangularView<Eigen::StrictlyUpper>().setZero();
  p.Z_ = p.L_.triangularView<Eigen::Lower>().solve(p.X_out_);
  return p;
}

double DynamicsPrior::predict(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> next,
                              Eigen::MatrixXd* J_mean_x, Eigen::VectorXd* J_var_x) const {
  kernel_.cross_covariance(X_in_, x, ws.k);
  ws.Kinv_k.noalias() = Kinv_ * ws.k;
  next.noalias() = Kinv_X_out_.transpose() * ws.k;
  const double floor = kernel_.noise_variance();
  const double raw = kernel_.self_covariance(x) - ws.k.dot(ws.Kinv_k);
  const bool clamped = !(raw > floor);
  if (J_mean_x || J_var_x) kernel_.cross_covariance_jacobian(X_in_, x, ws.J_k_x);
  if (J_mean_x) {
    J_mean_x->resize(latent_dim(), latent_dim());
    J_mean_x->noalias() = Kinv_X_out_.transpose() * ws.J_k_x;
  }
  if (J_var_x) {
    J_var_x->resize(latent_dim());
    if (clamped) {
      J_var_x->setZero();
    } else {
      J_var_x->noalias() = -2.0 * ws.J_k_x.transpose() * ws.Kinv_k;
      *J_var_x += 2.0 * kernel_.alpha3 * x;
    }
  }
  return clamped ? floor : raw;
}

void DynamicsPrior::mean(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> next,
                         Eigen::MatrixXd* J_mean_x) const {
  kernel_.cross_covariance(X_in_, x, ws.k);
  next.noalias() = Kinv_X_out_.transpose() * ws.k;
  if (J_mean_x) {
    kernel_.cross_covariance_jacobian(X_in_, x, ws.J_k_x);
    J_mean_x->resize(latent_dim(), latent_dim());
    J_mean_x->noalias() = Kinv_X_out_.transpose() * ws.J_k_x;
  }
}

double DynamicsPrior::variance(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::VectorXd* J_var_x) const {
  return predict(x, ws, ws.next, nullptr, J_var_x);
}

void DynamicsPrior::compute_window(const Eigen::Ref<const Eigen::VectorXd>& previous,
                                   const Eigen::Ref<const Eigen::MatrixXd>& window, Window& w,
                                   bool for_derivatives) const {
  const Eigen::Index d = latent_dim();
  if (previous.size() != d || window.cols() != d || window.rows() < 1)
    throw InvalidArgument("dynamics window: expected a previous point of size " + std::to_string(d) +
                          " and a window of T >= 1 rows of size " + std::to_string(d) + ", found " +
                          std::to_string(previous.size()) + " and " + detail::dims_text(window.rows(), window.cols()));
  const Eigen::Index T = window.rows();
  w.T = T;
  w.X_out_new = window;
  w.X_in_new.resize(T, d);
  w.X_in_new.row(0) = previous.transpose();
  if (T > 1) w.X_in_new.bottomRows(T - 1) = window.topRows(T - 1);
  if (!previous.allFinite() || !window.allFinite())
    throw InvalidArgument("dynamics window: non-finite latent points");
  // Column 0 (the previous point) is kept when it is the one the window was last computed for.
  const bool keep_first = w.first_V && w.Ks.rows() == size() && w.Ks.cols() == T && w.first_input == previous;
  if (!keep_first) {
    w.Ks.resize(size(), T);
    w.V.resize(size(), T);
    w.first_V = w.first_Q = false;
  }
  const Eigen::Index t0 = keep_first ? 1 : 0;
  for (Eigen::Index t = t0; t < T; ++t) kernel_.cross_covariance(X_in_, w.X_in_new.row(t).transpose(), w.Ks.col(t));
  kernel_.matrix(w.X_in_new, w.Kss, &w.terms_ss);
  // C = K_** - V^T V, V = L_X^-1 K_* (header: a Gram matrix instead of K_*^T K_X^-1 K_*). One
  // triangular solve per column (for a few right-hand sides Eigen's vector solve is faster
  // than its blocked matrix solve), in the CPU's best instruction set (dense_core.h).
  const detail::dense::Implementation& impl = detail::dense::best_implementation();
  for (Eigen::Index t = t0; t < T; ++t) {
    w.V.col(t) = w.Ks.col(t);
    impl.lower_solve(L_.data(), size(), w.V.col(t).data(), false);
  }
  w.first_input = previous;
  w.first_V = true;
  const Eigen::MatrixXd& V = w.V;
  if (for_derivatives) add_derivative_terms(w);
  // M = K_*^T K_X^-1 X_out = V^T Z with Z = L_X^-1 X_out: products of moderate numbers, whereas
  // K_X^-1 X_out grows like alpha4 and its product with K_* cancels. (Lazy products: the
  // results are T x d and T x T, too small for Eigen's blocked matrix product.)
  w.M.noalias() = V.transpose().lazyProduct(Z_);
  w.E = w.X_out_new - w.M;
  w.C = w.Kss;
  w.C.noalias() -= V.transpose().lazyProduct(V);
  w.C = 0.5 * (w.C + w.C.transpose());
  if (!w.C.allFinite() || !w.E.allFinite())
    throw InvalidArgument("dynamics window: the conditional covariance is not finite (latent points too far away)");
  // Floor the spectrum at the noise variance, its exact lower bound.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(w.C);
  if (eig.info() != Eigen::Success)
    throw InvalidArgument("dynamics window: no eigendecomposition of the conditional covariance");
  const double noise = kernel_.noise_variance();
  w.noise = noise;
  w.U = eig.eigenvectors();
  w.eigenvalues = eig.eigenvalues();
  w.floored = w.eigenvalues.cwiseMax(noise);
  w.any_floored = (w.eigenvalues.array() < noise).any();
  w.C = w.U * w.floored.asDiagonal() * w.U.transpose();
  w.C = 0.5 * (w.C + w.C.transpose());
  w.log_det = w.floored.array().log().sum();
  w.Cinv = w.U * w.floored.cwiseInverse().asDiagonal() * w.U.transpose();
  w.Cinv = 0.5 * (w.Cinv + w.Cinv.transpose());
  // L_C = R^T from A = diag(sqrt(l_f)) U^T = Q_A R, since C_f = A^T A = R^T R.
  const Eigen::MatrixXd A = w.floored.cwiseSqrt().asDiagonal() * w.U.transpose();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  Eigen::MatrixXd Rq = qr.matrixQR().triangularView<Eigen::Upper>();
  for (Eigen::Index i = 0; i < T; ++i)
    if (Rq(i, i) < 0) Rq.row(i) *= -1.0;
  w.LC = Rq.transpose();
  w.R = w.LC.triangularView<Eigen::Lower>().solve(w.E);
}

void DynamicsPrior::add_derivative_terms(Window& w) const {
  // K_X^-1 K_*: only the derivatives need it (column 0 kept with V's, see compute_window).
  const Eigen::Index T = w.V.cols();
  const bool keep_first = w.first_Q && w.Q.rows() == w.V.rows() && w.Q.cols() == T;
  if (!keep_first) w.Q.resize(w.V.rows(), T);
  const detail::dense::Implementation& impl = detail::dense::best_implementation();
  for (Eigen::Index t = keep_first ? 1 : 0; t < T; ++t) {
    w.Q.col(t) = w.V.col(t);
    impl.lower_solve(L_.data(), size(), w.Q.col(t).data(), true);
  }
  w.first_Q = true;
}

void DynamicsPrior::window_gradient(const Window& w, double lambda, bool trace_part, bool log_det_part,
                                    Eigen::MatrixXd& J) const {
  const Eigen::Index T = w.T, d = latent_dim();
  // Reverse mode. f = lambda (d/2 ln|C| + 1/2 tr(C^-1 E E^T)).
  Eigen::MatrixXd G_C = Eigen::MatrixXd::Zero(T, T);  // df/dC
  Eigen::MatrixXd J_out = Eigen::MatrixXd::Zero(T, d);  // df/dX'_out (direct)
  Eigen::MatrixXd J_M = Eigen::MatrixXd::Zero(T, d);    // df/dM
  if (log_det_part) G_C += (0.5 * lambda * static_cast<double>(d)) * w.Cinv;
  if (trace_part) {
    const Eigen::MatrixXd P = w.Cinv * w.E;
    G_C -= (0.5 * lambda) * P * P.transpose();
    J_out = lambda * P;
    J_M = -lambda * P;
  }
  G_C = w.floor_derivative(G_C);  // df/dC_f -> df/dC
  // df/dKs through M = Ks^T B and C = Kss - Ks^T K^-1 Ks.
  const Eigen::MatrixXd H = Kinv_X_out_.lazyProduct(J_M.transpose()) - 2.0 * w.Q.lazyProduct(G_C);  // N' x T
  Eigen::MatrixXd J_in = Eigen::MatrixXd::Zero(T, d);
  Eigen::MatrixXd Jk(size(), d);
  for (Eigen::Index t = 0; t < T; ++t) {
    kernel_.cross_covariance_jacobian(X_in_, w.X_in_new.row(t).transpose(), Jk);
    J_in.row(t) += H.col(t).transpose() * Jk;
  }
  Eigen::VectorXd unused = Eigen::VectorXd::Zero(LinearRbfKernel::kNumParameters);
  KernelTerms terms = w.terms_ss;
  kernel_.accumulate_gradient(w.X_in_new, G_C, terms, unused, &J_in);
  J = J_out;
  // Row t+1 of X'_in is window row t; row 0 is the fixed previous point.
  if (T > 1) J.topRows(T - 1) += J_in.bottomRows(T - 1);
}

double DynamicsPrior::window_energy(const Eigen::Ref<const Eigen::VectorXd>& previous,
                                    const Eigen::Ref<const Eigen::MatrixXd>& window, double lambda,
                                    Eigen::MatrixXd* J_window) const {
  if (!(lambda > 0)) throw InvalidArgument("dynamics window: expected lambda > 0, found " + std::to_string(lambda));
  Window w;
  compute_window(previous, window, w, J_window != nullptr);
  if (J_window) window_gradient(w, lambda, true, true, *J_window);
  return lambda * (0.5 * static_cast<double>(latent_dim()) * w.log_det + 0.5 * w.R.squaredNorm());
}

double DynamicsPrior::window_log_det(const Eigen::Ref<const Eigen::VectorXd>& previous,
                                     const Eigen::Ref<const Eigen::MatrixXd>& window, double lambda,
                                     Eigen::MatrixXd* J_window) const {
  if (!(lambda > 0)) throw InvalidArgument("dynamics window: expected lambda > 0, found " + std::to_string(lambda));
  Window w;
  compute_window(previous, window, w, J_window != nullptr);
  if (J_window) window_gradient(w, lambda, false, true, *J_window);
  return lambda * 0.5 * static_cast<double>(latent_dim()) * w.log_det;
}

void DynamicsPrior::window_residuals(const Eigen::Ref<const Eigen::VectorXd>& previous,
                                     const Eigen::Ref<const Eigen::MatrixXd>& window, double lambda, Eigen::VectorXd& r,
                                     Eigen::MatrixXd* J_r_window) const {
  if (!(lambda > 0)) throw InvalidArgument("dynamics window: expected lambda > 0, found " + std::to_string(lambda));
  Window w;
  compute_window(previous, window, w, J_r_window != nullptr);
  window_residuals(w, lambda, r, J_r_window);
}

double DynamicsPrior::window_residuals_and_log_det(const Eigen::Ref<const Eigen::VectorXd>& previous,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& window, double lambda,
                                                   Eigen::VectorXd& r, Eigen::MatrixXd* J_r_window,
                                                   Eigen::MatrixXd* J_log_det_window, WindowCache* cache) const {
  if (!(lambda > 0)) throw InvalidArgument("dynamics window: expected lambda > 0, found " + std::to_string(lambda));
  const bool derivatives = J_r_window != nullptr || J_log_det_window != nullptr;
  Window local;
  Window* w = &local;
  if (cache) {
    if (!cache->w_) cache->w_ = std::make_unique<Window>();
    w = cache->w_.get();
    const bool same = cache->valid_ && cache->previous_.size() == previous.size() && cache->window_.rows() == window.rows() &&
                      cache->window_.cols() == window.cols() && cache->previous_ == previous && cache->window_ == window;
    if (!same) {
      cache->valid_ = false;
      compute_window(previous, window, *w, derivatives);  // may throw: the cache stays invalid
      cache->previous_ = previous;
      cache->window_ = window;
      cache->valid_ = true;
      cache->derivatives_ = derivatives;
    } else if (derivatives && !cache->derivatives_) {
      add_derivative_terms(*w);
      cache->derivatives_ = true;
    }
  } else {
    compute_window(previous, window, local, derivatives);
  }
  window_residuals(*w, lambda, r, J_r_window);
  if (J_log_det_window) window_gradient(*w, lambda, false, true, *J_log_det_window);
  return lambda * 0.5 * static_cast<double>(latent_dim()) * w->log_det;
}

DynamicsPrior::WindowCache::WindowCache() = default;
DynamicsPrior::WindowCache::~WindowCache() = default;
DynamicsPrior::WindowCache::WindowCache(WindowCache&&) noexcept = default;
DynamicsPrior::WindowCache& DynamicsPrior::WindowCache::operator=(WindowCache&&) noexcept = default;

void DynamicsPrior::window_residuals(const Window& w, double lambda, Eigen::VectorXd& r,
                                     Eigen::MatrixXd* J_r_window) const {
  const Eigen::Index T = w.T, d = latent_dim();
  const double s = std::sqrt(lambda);
  r.resize(T * d);
  for (Eigen::Index t = 0; t < T; ++t)
    for (Eigen::Index c = 0; c < d; ++c) r[t * d + c] = s * w.R(t, c);
  if (!J_r_window) return;
  // Forward mode, one window coordinate (frame u, coordinate c) at a time:
  //   dr = sqrt(lambda) (L^-1 dE - A R),  A = Phi(L^-1 dC L^-T),  Phi = lower part, half diagonal,
  // since C = L L^T gives L^-1 dC L^-T = A + A^T with A = L^-1 dL lower triangular.
  J_r_window->setZero(T * d, T * d);
  const auto L = w.LC.triangularView<Eigen::Lower>();
  Eigen::MatrixXd Jk(size(), d), Jss(T, d), dE(T, d), dC(T, T), A(T, T);
  for (Eigen::Index frame = 0; frame < T; ++frame) {
    const Eigen::Index u = frame + 1;  // the X'_in row this window point also is (if u < T)
    if (u < T) {
      kernel_.cross_covariance_jacobian(X_in_, w.X_in_new.row(u).transpose(), Jk);
      kernel_.cross_covariance_jacobian(w.X_in_new, w.X_in_new.row(u).transpose(), Jss);
    }
    for (Eigen::Index c = 0; c < d; ++c) {
      dE.setZero();
      dE(frame, c) = 1.0;
      dC.setZero();
      if (u < T) {
        const Eigen::VectorXd dKs_u = Jk.col(c);                   // d Ks(:, u)
        dE.row(u) -= dKs_u.transpose() * Kinv_X_out_;              // -dM
        const Eigen::VectorXd q = w.Q.transpose() * dKs_u;         // T
        for (Eigen::Index v = 0; v < T; ++v) {
          const double dk = (v == u) ? 2.0 * kernel_.alpha3 * w.X_in_new(u, c) : Jss(v, c);
          dC(u, v) += dk;
          if (v != u) dC(v, u) += dk;
        }
        dC.row(u) -= q.transpose();
        dC.col(u) -= q;
      }
      dC = w.floor_derivative(dC);                         // dC -> dC_f
      A = L.solve(L.solve(dC).transpose()).transpose();  // L^-1 dC_f L^-T (symmetric)
      A.triangularView<Eigen::StrictlyUpper>().setZero();
      A.diagonal() *= 0.5;
      const Eigen::MatrixXd dR = L.solve(dE) - A * w.R;
      for (Eigen::Index t = 0; t < T; ++t)
        for (Eigen::Index cc = 0; cc < d; ++cc) (*J_r_window)(t * d + cc, frame * d + c) = s * dR(t, cc);
    }
  }
}

Eigen::MatrixXd DynamicsPrior::sample(const Eigen::Ref<const Eigen::VectorXd>& x0, int steps, std::uint64_t seed,
                                      DynamicsSampling mode) const {
  const Eigen::Index d = latent_dim();
  if (x0.size() != d || steps < 0)
    throw InvalidArgument("dynamics sampling: expected a start of size " + std::to_string(d) +
                          " and steps >= 0, found " + std::to_string(x0.size()) + " and " + std::to_string(steps));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd traj(steps + 1, d);
  traj.row(0) = x0.transpose();
  if (mode != DynamicsSampling::kSequential) {
    Workspace ws(*this);
    Eigen::VectorXd next(d);
    for (int t = 1; t <= steps; ++t) {
      const double var = predict(traj.row(t - 1).transpose(), ws, next);
      if (mode == DynamicsSampling::kMarginal)
        for (Eigen::Index c = 0; c < d; ++c) next[c] += std::sqrt(var) * normal(rng);
      traj.row(t) = next.transpose();
    }
    return traj;
  }
  // Exact sequential sampling: every drawn transition joins the training pairs. Keep the
  // Cholesky factor L of the growing K_X and Z = L^-1 X_out, so that a step costs O(n^2):
  //   v = L^-1 k(x), mean = Z^T v, var = k(x, x) - |v|^2, new row of L = [v^T, sqrt(var)],
  //   new row of Z = (x_new - Z^T v)^T / sqrt(var).
  const Eigen::Index n0 = size(), n_max = n0 + steps;
  Eigen::MatrixXd K;
  kernel_.matrix(X_in_, K);
  K.diagonal().array() += jitter_;
  Eigen::MatrixXd L0;
  if (!detail::cholesky_with_jitter(K, L0).ok) throw InternalError("dynamics sampling: K_X lost positive definiteness");
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n_max, n_max), Z(n_max, d), inputs(n_max, d);
  L.topLeftCorner(n0, n0) = L0.triangularView<Eigen::Lower>();
  Z.topRows(n0) = L0.triangularView<Eigen::Lower>().solve(X_out_);
  inputs.topRows(n0) = X_in_;
  Eigen::VectorXd k(n_max), v(n_max);
  for (int t = 1; t <= steps; ++t) {
    const Eigen::Index n = n0 + t - 1;
    const Eigen::VectorXd x = traj.row(t - 1).transpose();
    kernel_.cross_covariance(inputs.topRows(n), x, k.head(n));
    v.head(n) = L.topLeftCorner(n, n).triangularView<Eigen::Lower>().solve(k.head(n));
    const Eigen::VectorXd mean = Z.topRows(n).transpose() * v.head(n);
    const double var = std::max(kernel_.self_covariance(x) + jitter_ - v.head(n).squaredNorm(), kernel_.noise_variance());
    const double sd = std::sqrt(var);
    Eigen::VectorXd next = mean;
    for (Eigen::Index c = 0; c < d; ++c) next[c] += sd * normal(rng);
    traj.row(t) = next.transpose();
    L.row(n).head(n) = v.head(n).transpose();
    L(n, n) = sd;
    Z.row(n) = (next - mean).transpose() / sd;
    inputs.row(n) = x.transpose();
  }
  return traj;
}

}  // namespace priortrack::gp
