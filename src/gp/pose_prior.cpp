#include "priortrack/gp/pose_prior.h"

#include <cmath>

#include "gp/dense_core.h"
#include "gp/linalg.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/optimizer.h"

namespace priortrack::gp {

namespace {


void check_prior_inputs(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::VectorXd& mean,
                        const Eigen::VectorXd& W, const RbfKernel& kernel) {
  if (X.rows() == 0 || X.cols() == 0) throw InvalidArgument("pose prior: no latent positions");
  if (Y.rows() != X.rows())
    throw InvalidArgument("pose prior: expected " + std::to_string(X.rows()) + " training poses (one per latent position), found " +
                          std::to_string(Y.rows()));
  if (mean.size() != Y.cols() || W.size() != Y.cols())
    throw InvalidArgument("pose prior: expected mean and scales of size " + std::to_string(Y.cols()) + ", found " +
                          std::to_string(mean.size()) + " and " + std::to_string(W.size()));
  if (!X.allFinite() || !Y.allFinite() || !mean.allFinite() || !W.allFinite())
    throw InvalidArgument("pose prior: non-finite latent positions, poses, mean or scales");
  if (!kernel.is_valid())
    throw InvalidArgument("pose prior: kernel parameters must be finite and positive, found beta = (" +
                          std::to_string(kernel.beta1) + ", " + std::to_string(kernel.beta2) + ", " +
                          std::to_string(kernel.beta3) + ")");
}

// L(x, y) restricted to x, for fit_latent.
class LatentFit final : public DifferentiableFunction {
 public:
  LatentFit(const PosePrior& prior, const Eigen::Ref<const Eigen::VectorXd>& y) : prior_(prior), y_(y), ws_(prior) {}
  int num_parameters() const override { return prior_.latent_dim(); }
  bool evaluate(const double* p, double* value, double* gradient) const override {
    const Eigen::Map<const Eigen::VectorXd> x(p, prior_.latent_dim());
    if (gradient) {
      *value = prior_.neg_log_likelihood(x, y_, ws_, &grad_);
      Eigen::Map<Eigen::VectorXd>(gradient, prior_.latent_dim()) = grad_;
    } else {
      *value = prior_.neg_log_likelihood(x, y_, ws_);
    }
    return std::isfinite(*value);
  }

 private:
  const PosePrior& prior_;
  Eigen::VectorXd y_;
  mutable PosePrior::Workspace ws_;
  mutable Eigen::VectorXd grad_;
};

}  // namespace

Eigen::VectorXd closed_form_scales(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                   const RbfKernel& kernel, double w_prior_variance) {
  if (X.rows() != Y.rows())
    throw InvalidArgument("closed_form_scales: expected one latent position per pose, found " + std::to_string(X.rows()) +
                          " and " + std::to_string(Y.rows()));
  Eigen::MatrixXd K, L;
  kernel.matrix(X, K);
  if (!detail::cholesky_with_jitter(K, L).ok)
    throw InvalidArgument("closed_form_scales: the kernel matrix is not positive definite even with jitter");
  const Eigen::MatrixXd Z = L.triangularView<Eigen::Lower>().solve(Y);
  const double inv_kappa2 = w_prior_variance > 0 ? 1.0 / w_prior_variance : 0.0;
  Eigen::VectorXd w(Y.cols());
  for (Eigen::Index j = 0; j < Y.cols(); ++j) {
    const double denom = Z.col(j).squaredNorm() + inv_kappa2;
    if (!(denom > 0))
      throw InvalidArgument("closed_form_scales: column " + std::to_string(j) +
                            " is zero and there is no prior on W: no finite optimum");
    w[j] = std::sqrt(static_cast<double>(Y.rows()) / denom);
  }
  return w;
}

PosePrior::Workspace::Workspace(const PosePrior& prior)
    : k(prior.size()),
      Kinv_k(prior.size()),
      J_k_x(prior.size(), prior.latent_dim()),
      mean(prior.pose_dim()),
      J_mean_x(prior.pose_dim(), prior.latent_dim()),
      J_var_x(prior.latent_dim()) {}

PosePrior::PosePrior(Eigen::MatrixXd X, Eigen::MatrixXd Y, Eigen::VectorXd mean, Eigen::VectorXd W, RbfKernel kernel)
    : X_(std::move(X)), Y_(std::move(Y)), mean_(std::move(mean)), W_(std::move(W)), kernel_(kernel) {
  check_prior_inputs(X_, Y_, mean_, W_, kernel_);
  W2_ = W_.array().square();
  Eigen::MatrixXd K, L, work;
  kernel_.matrix(X_, K);
  const detail::CholeskyOutcome chol = detail::cholesky_with_jitter(K, L);
  if (!chol.ok)
    throw InvalidArgument("pose prior: the " + detail::dims_text(K.rows(), K.cols()) +
                          " kernel matrix is not positive definite even with jitter (beta = " +
                          std::to_string(kernel_.beta1) + ", " + std::to_string(kernel_.beta2) + ", " +
                          std::to_string(kernel_.beta3) + ")");
  jitter_ = chol.jitter;
  detail::inverse_from_factor(L, Kinv_, work);
  Kinv_Y_ = L.triangularView<Eigen::Lower>().solve(Y_);
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(Kinv_Y_);
}

PosePrior PosePrior::from_precomputed(Eigen::MatrixXd X, Eigen::MatrixXd Y, Eigen::VectorXd mean, Eigen::VectorXd W,
                                      RbfKernel kernel, Eigen::MatrixXd Kinv, Eigen::MatrixXd Kinv_Y, double jitter) {
  check_prior_inputs(X, Y, mean, W, kernel);
  if (Kinv.rows() != X.rows() || Kinv.cols() != X.rows() || Kinv_Y.rows() != X.rows() || Kinv_Y.cols() != Y.cols())
    throw InvalidArgument("pose prior: expected precomputed K^-1 " + detail::dims_text(X.rows(), X.rows()) + " and K^-1 Y " +
                          detail::dims_text(X.rows(), Y.cols()) + ", found " + detail::dims_text(Kinv.rows(), Kinv.cols()) + " and " +
                          detail::dims_text(Kinv_Y.rows(), Kinv_Y.cols()));
  PosePrior p;
  p.X_ = std::move(X);
  p.Y_ = std::move(Y);
  p.mean_ = std::move(mean);
  p.W_ = std::move(W);
  p.W2_ = p.W_.array().square();
  p.kernel_ = kernel;
  p.Kinv_ = std::move(Kinv);
  // The predictions read K^-1 whole; its lower triangle is the stored one (as before).
  p.Kinv_.triangularView<Eigen::StrictlyUpper>() = p.Kinv_.transpose();
  p.Kinv_Y_ = std::move(Kinv_Y);
  p.jitter_ = jitter;
  return p;
}

double PosePrior::clamp_variance(double raw, bool* clamped) const {
  const double floor = kernel_.noise_variance();
  *clamped = !(raw > floor);
  return *clamped ? floor : raw;
}

void PosePrior::mean(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> y,
                     Eigen::MatrixXd* J_mean_x) const {
  kernel_.cross_covariance(X_, x, ws.k);
  y = mean_;
  y.noalias() += Kinv_Y_.transpose() * ws.k;
  if (J_mean_x) {
    kernel_.cross_covariance_jacobian(X_, x, ws.k, ws.J_k_x);
    J_mean_x->resize(pose_dim(), latent_dim());
    // One matrix-vector product per latent coordinate: Eigen's blocked product is slower for
    // so few columns.
    for (Eigen::Index c = 0; c < ws.J_k_x.cols(); ++c) J_mean_x->col(c).noalias() = Kinv_Y_.transpose() * ws.J_k_x.col(c);
  }
}

double PosePrior::variance(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::VectorXd* J_var_x) const {
  kernel_.cross_covariance(X_, x, ws.k);
  // K^-1 is stored whole: a plain product is faster than a symmetric one. The tracker's
  // hottest product, so it runs in the CPU's best instruction set (dense_core.h).
  ws.Kinv_k.resize(ws.k.size());
  detail::dense::best_implementation().matvec(Kinv_.data(), Kinv_.rows(), Kinv_.cols(), ws.k.data(), ws.Kinv_k.data());
  bool clamped = false;
  const double var = clamp_variance(kernel_.self_covariance() - ws.k.dot(ws.Kinv_k), &clamped);
  if (J_var_x) {
    J_var_x->resize(latent_dim());
    if (clamped) {
      J_var_x->setZero();
    } else {
      kernel_.cross_covariance_jacobian(X_, x, ws.k, ws.J_k_x);
      J_var_x->noalias() = -2.0 * ws.J_k_x.transpose() * ws.Kinv_k;
    }
  }
  return var;
}

double PosePrior::predict(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::Ref<Eigen::VectorXd> y,
                          Eigen::MatrixXd* J_mean_x, Eigen::VectorXd* J_var_x) const {
  kernel_.cross_covariance(X_, x, ws.k);
  // K^-1 is stored whole: a plain product is faster than a symmetric one. The tracker's
  // hottest product, so it runs in the CPU's best instruction set (dense_core.h).
  ws.Kinv_k.resize(ws.k.size());
  detail::dense::best_implementation().matvec(Kinv_.data(), Kinv_.rows(), Kinv_.cols(), ws.k.data(), ws.Kinv_k.data());
  y = mean_;
  y.noalias() += Kinv_Y_.transpose() * ws.k;
  bool clamped = false;
  const double var = clamp_variance(kernel_.self_covariance() - ws.k.dot(ws.Kinv_k), &clamped);
  if (J_mean_x || J_var_x) predict_jacobians(x, ws, var, J_mean_x, J_var_x);
  return var;
}

void PosePrior::predict_jacobians(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, double variance,
                                  Eigen::MatrixXd* J_mean_x, Eigen::VectorXd* J_var_x) const {
  const bool clamped = !(variance > kernel_.noise_variance());  // clamp_variance's floor
  kernel_.cross_covariance_jacobian(X_, x, ws.k, ws.J_k_x);
  if (J_mean_x) {
    J_mean_x->resize(pose_dim(), latent_dim());
    // One matrix-vector product per latent coordinate: Eigen's blocked product is slower for
    // so few columns.
    for (Eigen::Index c = 0; c < ws.J_k_x.cols(); ++c) J_mean_x->col(c).noalias() = Kinv_Y_.transpose() * ws.J_k_x.col(c);
  }
  if (J_var_x) {
    J_var_x->resize(latent_dim());
    if (clamped)
      J_var_x->setZero();
    else
      J_var_x->noalias() = -2.0 * ws.J_k_x.transpose() * ws.Kinv_k;
  }
}

double PosePrior::neg_log_likelihood(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
                                     Workspace& ws, Eigen::VectorXd* J_L_x, Eigen::VectorXd* J_L_y) const {
  const bool need_x = J_L_x != nullptr;
  const double s = predict(x, ws, ws.mean, need_x ? &ws.J_mean_x : nullptr, need_x ? &ws.J_var_x : nullptr);
  const int D = pose_dim();
  // ws.mean becomes W^2 (y - mu) / s once q is known, to avoid another D-vector.
  double q = 0.0;
  for (int j = 0; j < D; ++j) {
    const double e = y[j] - ws.mean[j];
    q += W2_[j] * e * e;
    ws.mean[j] = W2_[j] * e / s;
  }
  const double value = 0.5 * q / s + 0.5 * D * std::log(s) + 0.5 * x.squaredNorm();
  if (J_L_y) {
    J_L_y->resize(D);
    *J_L_y = ws.mean;
  }
  if (J_L_x) {
    J_L_x->resize(latent_dim());
    J_L_x->noalias() = -ws.J_mean_x.transpose() * ws.mean;
    *J_L_x += (0.5 * D / s - 0.5 * q / (s * s)) * ws.J_var_x + x;
  }
  return value;
}

void PosePrior::whitened_residual(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
                                  Workspace& ws, Eigen::Ref<Eigen::VectorXd> r, Eigen::MatrixXd* J_r_x,
                                  Eigen::VectorXd* J_r_y_diagonal) const {
  const double s = predict(x, ws, ws.mean, J_r_x ? &ws.J_mean_x : nullptr, J_r_x ? &ws.J_var_x : nullptr);
  const double sigma = std::sqrt(s);
  r = W_.cwiseProduct(y - ws.mean) / sigma;
  if (J_r_x) {
    // d r/dx = -W J_mean / sigma - r (d sigma^2/dx)^T / (2 sigma^2)
    J_r_x->resize(pose_dim(), latent_dim());
    J_r_x->noalias() = -(W_.asDiagonal() * ws.J_mean_x) / sigma;
    J_r_x->noalias() -= (0.5 / s) * r * ws.J_var_x.transpose();
  }
  if (J_r_y_diagonal) {
    J_r_y_diagonal->resize(pose_dim());
    *J_r_y_diagonal = W_ / sigma;
  }
}

double PosePrior::latent_term(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws, Eigen::VectorXd* J_V_x) const {
  const double s = variance(x, ws, J_V_x ? &ws.J_var_x : nullptr);
  if (J_V_x) {
    J_V_x->resize(latent_dim());
    *J_V_x = (0.5 * pose_dim() / s) * ws.J_var_x + x;
  }
  return 0.5 * pose_dim() * std::log(s) + 0.5 * x.squaredNorm();
}

void PosePrior::predict_batch(const Eigen::Ref<const Eigen::MatrixXd>& Xq, Eigen::MatrixXd* means,
                              Eigen::VectorXd* variances) const {
  if (Xq.cols() != latent_dim())
    throw InvalidArgument("pose prior: expected query points of dimension " + std::to_string(latent_dim()) + ", found " +
                          std::to_string(Xq.cols()));
  Eigen::MatrixXd Kq;  // n x m
  kernel_.cross_covariance(Xq, X_, Kq);
  if (means) {
    means->noalias() = Kq * Kinv_Y_;
    means->rowwise() += mean_.transpose();
  }
  if (variances) {
    const Eigen::MatrixXd KqKinv = Kq * Kinv_;
    *variances = (kernel_.self_covariance() - KqKinv.cwiseProduct(Kq).rowwise().sum().array()).matrix();
    const double floor = kernel_.noise_variance();
    for (Eigen::Index i = 0; i < variances->size(); ++i)
      if (!((*variances)[i] > floor)) (*variances)[i] = floor;
  }
}

int PosePrior::nearest_training_pose(const Eigen::Ref<const Eigen::VectorXd>& y) const {
  if (y.size() != pose_dim())
    throw InvalidArgument("pose prior: expected a pose of size " + std::to_string(pose_dim()) + ", found " +
                          std::to_string(y.size()));
  Eigen::Index best = 0;
  const Eigen::VectorXd centred = y - mean_;
  ((Y_.rowwise() - centred.transpose()) * W_.asDiagonal()).rowwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

bool FitLatentOptions::IsValid(std::string* error) const {
  if (max_iterations < 1) return invalid_option(error, "max_iterations must be >= 1, found " + std::to_string(max_iterations));
  if (!(gradient_tolerance >= 0) || !std::isfinite(gradient_tolerance))
    return invalid_option(error, "gradient_tolerance must be >= 0, found " + number_text(gradient_tolerance));
  if (!(function_tolerance >= 0) || !std::isfinite(function_tolerance))
    return invalid_option(error, "function_tolerance must be >= 0, found " + number_text(function_tolerance));
  return true;
}

FitLatentResult PosePrior::fit_latent(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::Ref<const Eigen::VectorXd>& x0,
                                      const FitLatentOptions& options) const {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("pose prior: fit_latent: " + why);
  if (y.size() != pose_dim() || x0.size() != latent_dim())
    throw InvalidArgument("pose prior: fit_latent expected a pose of size " + std::to_string(pose_dim()) +
                          " and a start of size " + std::to_string(latent_dim()) + ", found " + std::to_string(y.size()) +
                          " and " + std::to_string(x0.size()));
  LatentFit objective(*this, y);
  FitLatentResult result;
  result.x = x0;
  OptimizerOptions o;
  o.method = options.method;
  o.max_iterations = options.max_iterations;
  o.gradient_tolerance = options.gradient_tolerance;
  o.function_tolerance = options.function_tolerance;
  const LearnSummary s = minimize(objective, result.x, o);
  Workspace ws(*this);
  result.objective = neg_log_likelihood(result.x, y, ws);
  result.iterations = s.iterations;
  result.converged = s.converged;
  return result;
}

}  // namespace priortrack::gp
