#include "priortrack/gp/gpdm.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gp/gp_terms.h"
#include "gp/learn_common.h"
#include "gp/pair_runner.h"
#include "gp/sparse_learning.h"
#include "gp/payload.h"
#include "priortrack/core/error.h"

namespace priortrack::gp {

using detail::kAlpha;
using detail::kBeta;

bool GpdmOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (latent_dim < 1) return fail("latent_dim must be >= 1, found " + std::to_string(latent_dim));
  if (!initial_pose_kernel.is_valid()) return fail("initial pose kernel parameters must be finite and positive");
  if (!initial_dynamics_kernel.is_valid()) return fail("initial dynamics kernel parameters must be finite and positive");
  if (!(w_prior_variance >= 0.0)) return fail("w_prior_variance must be >= 0");
  if (!std::isfinite(dynamics_weight)) return fail("dynamics_weight must be finite");
  if (scale_update_interval < 0) return fail("scale_update_interval must be >= 0");
  if (data.subsample < 1) return fail("subsample must be >= 1, found " + std::to_string(data.subsample));
  if (threads < 1) return fail("threads must be >= 1, found " + std::to_string(threads));
  if (inducing < 0) return fail("inducing must be >= 0, found " + std::to_string(inducing));
  if (inducing > 0 && (scale_update_interval > 0 || !optimize_latent || !optimize_dynamics_hyperparameters))
    return fail("sparse learning (inducing > 0) needs optimize_latent, optimize_dynamics_hyperparameters and "
                "scale_update_interval = 0");
  std::string why;
  if (!optimizer.IsValid(&why)) return fail("optimizer: " + why);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Objective

GpdmObjective::GpdmObjective(Eigen::MatrixXd Y, std::vector<int> lengths, int latent_dim, double dynamics_weight,
                             double w_prior_variance, const Eigen::MatrixXd* fixed_latent,
                             const LinearRbfKernel* fixed_dynamics_kernel, const Eigen::VectorXd* fixed_scales)
    : Y_(std::move(Y)),
      lengths_(resolve_sequence_lengths(lengths, static_cast<int>(Y_.rows()), "GPDM", 2)),
      transitions_(make_transitions(lengths_)),
      d_(latent_dim),
      lambda_(dynamics_weight),
      w_prior_variance_(w_prior_variance),
      latent_free_(fixed_latent == nullptr),
      alpha_free_(fixed_dynamics_kernel == nullptr),
      w_free_(fixed_scales == nullptr),
      reconstruction_(std::make_unique<detail::ReconstructionTerm>()),
      dynamics_(std::make_unique<detail::DynamicsTerm>()) {
  if (d_ < 1) throw InvalidArgument("GPDM objective: expected latent_dim >= 1, found " + std::to_string(d_));
  if (!(lambda_ > 0)) throw InvalidArgument("GPDM objective: expected a positive dynamics weight, found " + std::to_string(lambda_));
  if (fixed_latent) {
    if (fixed_latent->rows() != Y_.rows() || fixed_latent->cols() != d_)
      throw InvalidArgument("GPDM objective: expected fixed latent positions of size " + std::to_string(Y_.rows()) + "x" +
                            std::to_string(d_));
    fixed_X_ = *fixed_latent;
  }
  if (fixed_dynamics_kernel) {
    if (!fixed_dynamics_kernel->is_valid())
      throw InvalidArgument("GPDM objective: fixed dynamics kernel parameters must be finite and positive");
    fixed_alpha_ = *fixed_dynamics_kernel;
  }
  if (fixed_scales) {
    if (fixed_scales->size() != Y_.cols() || !fixed_scales->allFinite() || (fixed_scales->array() <= 0).any())
      throw InvalidArgument("GPDM objective: expected " + std::to_string(Y_.cols()) + " finite positive fixed scales");
    fixed_w_ = *fixed_scales;
  }
}

GpdmObjective::~GpdmObjective() = default;

void GpdmObjective::set_threads(int threads) {
  threads_ = threads < 1 ? 1 : threads;
  // Two threads run the two terms side by side (one each); more are shared out to the terms'
  // own loops (the reconstruction term is the larger).
  const int rest = std::max(1, threads_ - 1);
  reconstruction_->set_threads(threads_ > 2 ? rest : 1);
  dynamics_->set_threads(1);
}

int GpdmObjective::num_parameters() const {
  return (latent_free_ ? static_cast<int>(Y_.rows()) * d_ : 0) + kBeta + (alpha_free_ ? kAlpha : 0) +
         (w_free_ ? static_cast<int>(Y_.cols()) : 0);
}

Eigen::VectorXd GpdmObjective::pack(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& pose_kernel,
                                    const LinearRbfKernel& dynamics_kernel, const Eigen::Ref<const Eigen::VectorXd>& w) const {
  Eigen::VectorXd p(num_parameters());
  Eigen::Index o = 0;
  if (latent_free_) {
    const Eigen::MatrixXd contiguous = X;
    p.head(X.size()) = Eigen::Map<const Eigen::VectorXd>(contiguous.data(), X.size());
    o = X.size();
  }
  p.segment<kBeta>(o) = pose_kernel.log_parameters();
  if (alpha_free_) p.segment<kAlpha>(o + kBeta) = dynamics_kernel.log_parameters();
  if (w_free_) p.tail(Y_.cols()) = w.array().log().matrix();
  return p;
}

void GpdmObjective::unpack(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::MatrixXd* X, RbfKernel* pose_kernel,
                           LinearRbfKernel* dynamics_kernel, Eigen::VectorXd* w) const {
  const Eigen::Index n = Y_.rows();
  Eigen::Index o = 0;
  if (latent_free_) {
    if (X) *X = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, d_);
    o = n * d_;
  } else if (X) {
    *X = fixed_X_;
  }
  if (pose_kernel) *pose_kernel = RbfKernel::from_log_parameters(p.segment<kBeta>(o));
  if (dynamics_kernel)
    *dynamics_kernel = alpha_free_ ? LinearRbfKernel::from_log_parameters(p.segment<kAlpha>(o + kBeta)) : fixed_alpha_;
  if (w) *w = w_free_ ? Eigen::VectorXd(p.tail(Y_.cols()).array().exp().matrix()) : fixed_w_;
}

bool GpdmObjective::evaluate(const double* parameters, double* value, double* gradient) const {
  const Eigen::Index n = Y_.rows(), D = Y_.cols();
  const Eigen::Map<const Eigen::VectorXd> p(parameters, num_parameters());
  Eigen::Index o = 0;
  if (latent_free_) {
    X_ = Eigen::Map<const Eigen::MatrixXd>(parameters, n, d_);
    o = n * d_;
  } else {
    X_ = fixed_X_;
  }
  const RbfKernel beta = RbfKernel::from_log_parameters(p.segment<kBeta>(o));
  const LinearRbfKernel alpha =
      alpha_free_ ? LinearRbfKernel::from_log_parameters(p.segment<kAlpha>(o + kBeta)) : fixed_alpha_;
  const Eigen::VectorXd w = w_free_ ? Eigen::VectorXd(p.tail(D).array().exp().matrix()) : fixed_w_;
  if (!beta.is_valid() || !alpha.is_valid() || !w.allFinite() || (w.array() <= 0.0).any()) return false;

  // 1/alpha and 1/beta priors (eq. 6.10); constant when alpha is fixed.
  double f = p.segment<kBeta>(o).sum() + alpha.log_parameters().sum();
  Eigen::Matrix<double, kBeta, 1> J_beta = Eigen::Matrix<double, kBeta, 1>::Ones();
  Eigen::Matrix<double, kAlpha, 1> J_alpha = Eigen::Matrix<double, kAlpha, 1>::Ones();
  Eigen::VectorXd J_w = Eigen::VectorXd::Zero(D);
  Eigen::MatrixXd* J_X = nullptr;
  if (gradient && latent_free_) {
    J_X_.setZero(n, d_);
    J_X = &J_X_;
  }
  for (int s : transitions_.starts) {
    f += 0.5 * X_.row(s).squaredNorm();
    if (J_X) J_X->row(s) += X_.row(s);
  }
  const bool want = gradient != nullptr;
  // The two GP terms are independent: with threads they run side by side, each into its own
  // buffers, combined below in one fixed order (so any thread count gives the same bits).
  double f_reconstruction = 0.0, f_dynamics = 0.0;
  bool ok_reconstruction = false, ok_dynamics = false;
  if (J_X) {
    J_X_reconstruction_.setZero(n, d_);
    J_X_dynamics_.setZero(n, d_);
  }
  auto reconstruction = [&] {
    ok_reconstruction = reconstruction_->evaluate(X_, Y_, beta, w, w_prior_variance_, want, &f_reconstruction,
                                                  J_X ? &J_X_reconstruction_ : nullptr, J_beta, J_w);
  };
  auto dynamics = [&] {
    ok_dynamics = dynamics_->evaluate(X_, transitions_.in, transitions_.out, alpha, lambda_, want, &f_dynamics,
                                      J_X ? &J_X_dynamics_ : nullptr, J_alpha);
  };
  if (threads_ > 1) {
    if (!pair_) pair_ = std::make_unique<detail::PairRunner>();
    pair_->run(reconstruction, dynamics);
  } else {
    reconstruction();
    dynamics();
  }
  if (!ok_reconstruction || !ok_dynamics) return false;
  f += f_reconstruction;
  f += f_dynamics;
  if (J_X) {
    *J_X += J_X_reconstruction_;
    *J_X += J_X_dynamics_;
  }
  if (!std::isfinite(f)) return false;
  *value = f;
  if (gradient) {
    Eigen::Map<Eigen::VectorXd> g(gradient, num_parameters());
    if (latent_free_) g.head(n * d_) = Eigen::Map<const Eigen::VectorXd>(J_X_.data(), n * d_);
    g.segment<kBeta>(o) = J_beta;
    if (alpha_free_) g.segment<kAlpha>(o + kBeta) = J_alpha;
    if (w_free_) g.tail(D) = J_w;
  }
  return true;
}

GpdmObjective::Terms GpdmObjective::terms(const Eigen::Ref<const Eigen::VectorXd>& p) const {
  Terms t;
  Eigen::MatrixXd X;
  RbfKernel beta;
  LinearRbfKernel alpha;
  Eigen::VectorXd w;
  unpack(p, &X, &beta, &alpha, &w);
  t.hyper_prior = beta.log_parameters().sum() + alpha.log_parameters().sum();
  for (int s : transitions_.starts) t.start_prior += 0.5 * X.row(s).squaredNorm();
  Eigen::Matrix<double, kBeta, 1> jb;
  Eigen::Matrix<double, kAlpha, 1> ja;
  Eigen::VectorXd jw(Y_.cols());
  if (!reconstruction_->evaluate(X, Y_, beta, w, w_prior_variance_, false, &t.reconstruction, nullptr, jb, jw) ||
      !dynamics_->evaluate(X, transitions_.in, transitions_.out, alpha, lambda_, false, &t.dynamics, nullptr, ja))
    throw InvalidArgument("GPDM objective: undefined at the given parameters (kernel matrix not positive definite)");
  t.total = t.reconstruction + t.dynamics + t.start_prior + t.hyper_prior;
  return t;
}

// ---------------------------------------------------------------------------------------------
// Model

namespace {
DynamicsPrior make_dynamics(const Eigen::MatrixXd& X, const std::vector<int>& lengths, const std::vector<bool>& closed,
                            const LinearRbfKernel& kernel) {
  const Transitions t = make_transitions(lengths, closed);
  return DynamicsPrior(detail::gather_rows(X, t.in), detail::gather_rows(X, t.out), kernel);
}
}  // namespace

Gpdm::Gpdm(TrainingSet data, Eigen::MatrixXd X, RbfKernel pose_kernel, LinearRbfKernel dynamics_kernel, Eigen::VectorXd W,
           double dynamics_weight, double w_prior_variance)
    : data_(std::move(data)), X_(std::move(X)), lambda_(dynamics_weight), w_prior_variance_(w_prior_variance) {
  if (X_.rows() != data_.Y.rows())
    throw InvalidArgument("GPDM: expected one latent position per training pose (" + std::to_string(data_.Y.rows()) +
                          "), found " + std::to_string(X_.rows()));
  data_.sequence_lengths = resolve_sequence_lengths(data_.sequence_lengths, static_cast<int>(X_.rows()), "GPDM", 2);
  if (data_.replica.size() != static_cast<std::size_t>(X_.rows())) data_.replica.assign(static_cast<std::size_t>(X_.rows()), false);
  if (data_.closed.size() != data_.sequence_lengths.size()) data_.closed.assign(data_.sequence_lengths.size(), false);
  if (!(lambda_ > 0)) throw InvalidArgument("GPDM: expected a positive dynamics weight, found " + std::to_string(lambda_));
  pose_ = PosePrior(X_, data_.Y, data_.mean, std::move(W), pose_kernel);
  dynamics_ = make_dynamics(X_, data_.sequence_lengths, data_.closed, dynamics_kernel);
}

std::string Gpdm::model_type() const { return lambda_ == 1.0 ? "gpdm" : "bgpdm"; }

GpdmObjective::Terms Gpdm::learning_terms() const {
  if (sparse_training_size_ > 0) {
    GpdmObjective::Terms t;
    t.hyper_prior = pose_kernel().log_parameters().sum() + dynamics_kernel().log_parameters().sum();
    for (int s : make_transitions(data_.sequence_lengths).starts) t.start_prior += 0.5 * X_.row(s).squaredNorm();
    t.reconstruction = t.dynamics = t.total = std::numeric_limits<double>::quiet_NaN();
    return t;
  }
  GpdmObjective objective(data_.Y, data_.sequence_lengths, latent_dim(), lambda_, w_prior_variance_);
  objective.close_sequences(data_.closed);
  return objective.terms(objective.pack(X_, pose_kernel(), dynamics_kernel(), scales()));
}

double Gpdm::learning_objective() const { return learning_terms().total; }

FitLatentResult Gpdm::fit_latent(const Eigen::Ref<const Eigen::VectorXd>& y, const FitLatentOptions& options) const {
  const int nearest = pose_.nearest_training_pose(y);
  return pose_.fit_latent(y, X_.row(nearest).transpose(), options);
}

double Gpdm::window_energy(const Eigen::Ref<const Eigen::VectorXd>& previous, const Eigen::Ref<const Eigen::MatrixXd>& X_window,
                           const Eigen::Ref<const Eigen::MatrixXd>& Y_window, double lambda, Eigen::MatrixXd* J_X,
                           Eigen::MatrixXd* J_Y) const {
  if (Y_window.rows() != X_window.rows() || Y_window.cols() != pose_dim())
    throw InvalidArgument("GPDM window: expected " + std::to_string(X_window.rows()) + " poses of size " +
                          std::to_string(pose_dim()) + ", found " + std::to_string(Y_window.rows()) + "x" +
                          std::to_string(Y_window.cols()));
  double e = dynamics_.window_energy(previous, X_window, lambda, J_X);
  if (J_Y) J_Y->resize(Y_window.rows(), Y_window.cols());
  PosePrior::Workspace ws(pose_);
  Eigen::VectorXd gx, gy;
  for (Eigen::Index t = 0; t < X_window.rows(); ++t) {
    e += pose_.neg_log_likelihood(X_window.row(t).transpose(), Y_window.row(t).transpose(), ws, J_X ? &gx : nullptr,
                                  J_Y ? &gy : nullptr);
    if (J_X) J_X->row(t) += gx.transpose();
    if (J_Y) J_Y->row(t) = gy.transpose();
  }
  return e;
}

Eigen::MatrixXd Gpdm::mean_poses(const Eigen::Ref<const Eigen::MatrixXd>& X) const {
  Eigen::MatrixXd out;
  pose_.predict_batch(X, &out, nullptr);
  return out;
}

Gpdm Gpdm::learn(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& lengths,
                 const GpdmOptions& options, LearnSummary* summary_out) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("GPDM options: " + why);
  TrainingSet data = make_training_set(poses, lengths, options.data);
  (void)resolve_sequence_lengths(data.sequence_lengths, static_cast<int>(data.Y.rows()), "GPDM", 2);
  detail::require_no_constant_columns(data.Y, options.constant_column_tolerance, options.w_prior_variance, "GPDM");
  detail::zero_constant_columns(data.Y, options.constant_column_tolerance);
  const int d = options.latent_dim;
  const double lambda = options.dynamics_weight > 0 ? options.dynamics_weight
                        : options.balanced          ? static_cast<double>(data.Y.cols()) / d
                                                    : 1.0;
  Eigen::MatrixXd X = initial_latent_positions(data.Y, d, options.init, data.sequence_lengths, options.init_options);
  RbfKernel beta = options.initial_pose_kernel;
  LinearRbfKernel alpha = options.initial_dynamics_kernel;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(data.Y.cols());
  const LinearRbfKernel* fixed_alpha = options.optimize_dynamics_hyperparameters ? nullptr : &options.initial_dynamics_kernel;
  LearnSummary summary;
  if (options.inducing > 0 && options.inducing < data.Y.rows()) {
    data.closed.assign(data.sequence_lengths.size(), false);  // sparse learning keeps open sequences (sparse_gpdm.h)
    Gpdm model = detail::learn_sparse_gpdm(data, std::move(X), beta, alpha, lambda, options, &summary);
    if (summary_out) *summary_out = summary;
    return model;
  }
  if (options.scale_update_interval <= 0) {
    GpdmObjective objective(data.Y, data.sequence_lengths, d, lambda, options.w_prior_variance,
                            options.optimize_latent ? nullptr : &X, fixed_alpha);
    objective.close_sequences(data.closed);
    objective.set_threads(options.threads);
    Eigen::VectorXd p = objective.pack(X, beta, alpha, w);
    summary = minimize(objective, p, options.optimizer);
    detail::require_usable(summary, p.allFinite(), "GPDM");
    objective.unpack(p, &X, &beta, &alpha, &w);
  } else {
    // The reference code's schedule: closed-form W, then a block of optimiser iterations.
    OptimizerOptions block = options.optimizer;
    int done = 0;
    bool first = true;
    while (done < options.optimizer.max_iterations) {
      const Eigen::VectorXd w_previous = w;
      w = closed_form_scales(X, data.Y, beta, options.w_prior_variance);
      const bool w_settled = !first && ((w - w_previous).array().abs() <= 1e-9 * w_previous.array().abs()).all();
      block.max_iterations = std::min(options.scale_update_interval, options.optimizer.max_iterations - done);
      if (options.optimizer.progress) {
        block.progress = [&, offset = done](const IterationReport& r) {
          IterationReport shifted = r;
          shifted.iteration += offset;
          options.optimizer.progress(shifted);
        };
      }
      GpdmObjective objective(data.Y, data.sequence_lengths, d, lambda, options.w_prior_variance,
                              options.optimize_latent ? nullptr : &X, fixed_alpha, &w);
      objective.close_sequences(data.closed);
      objective.set_threads(options.threads);
      Eigen::VectorXd p = objective.pack(X, beta, alpha, w);
      const LearnSummary s = minimize(objective, p, block);
      detail::require_usable(s, p.allFinite(), "GPDM");
      objective.unpack(p, &X, &beta, &alpha, nullptr);
      detail::accumulate_summary(summary, s, first);
      first = false;
      done += std::max(1, s.iterations);
      // Stop early only when neither the block nor the W update moves anything any more.
      if (s.converged && w_settled) break;
    }
    // Report the objective at the returned parameters, W included.
    GpdmObjective objective(data.Y, data.sequence_lengths, d, lambda, options.w_prior_variance);
    objective.close_sequences(data.closed);
    summary.final_objective = objective.terms(objective.pack(X, beta, alpha, w)).total;
    summary.message = "W updated in closed form every " + std::to_string(options.scale_update_interval) +
                      " iterations; last block: " + summary.message;
  }
  if (summary_out) *summary_out = summary;
  return Gpdm(std::move(data), std::move(X), beta, alpha, std::move(w), lambda, options.w_prior_variance);
}

// ---------------------------------------------------------------------------------------------
// Model files

void Gpdm::save(const std::filesystem::path& path, const ModelMetadata& metadata) const {
  nlohmann::json j;
  j["X"] = detail::encode_matrix(X_);
  j["Y"] = detail::encode_matrix(data_.Y);
  j["mean"] = detail::encode_matrix(data_.mean);
  j["W"] = detail::encode_matrix(scales());
  const Eigen::Vector4d alpha(dynamics_kernel().alpha1, dynamics_kernel().alpha2, dynamics_kernel().alpha3,
                              dynamics_kernel().alpha4);
  j["alpha"] = detail::encode_matrix(alpha);
  const Eigen::Vector3d beta(pose_kernel().beta1, pose_kernel().beta2, pose_kernel().beta3);
  j["beta"] = detail::encode_matrix(beta);
  j["sequence_lengths"] = detail::encode_ints(data_.sequence_lengths);
  j["source_rows"] = detail::encode_ints(data_.source_rows);
  std::vector<int> replica(data_.replica.begin(), data_.replica.end());
  j["replica"] = detail::encode_ints(replica);
  if (std::find(data_.closed.begin(), data_.closed.end(), true) != data_.closed.end()) {
    std::vector<int> closed(data_.closed.begin(), data_.closed.end());
    j["closed"] = detail::encode_ints(closed);  // absent: every sequence open (models before closed cycles)
  }
  j["dynamics_weight"] = lambda_;
  j["w_prior_variance"] = w_prior_variance_;
  j["Kinv_Y"] = detail::encode_matrix(pose_.inverse_kernel_matrix());
  j["Kinv_Y_poses"] = detail::encode_matrix(pose_.inverse_kernel_times_poses());
  j["jitter_Y"] = pose_.jitter();
  j["Kinv_X"] = detail::encode_matrix(dynamics_.inverse_kernel_matrix());
  j["Kinv_X_out"] = detail::encode_matrix(dynamics_.inverse_kernel_times_outputs());
  j["jitter_X"] = dynamics_.jitter();
  if (sparse_training_size_ > 0) j["sparse_training_poses"] = sparse_training_size_;
  ModelEnvelope envelope;
  envelope.model_type = model_type();
  envelope.payload = nlohmann::json::to_cbor(j);
  envelope.metadata = metadata;
  write_model_file(path, envelope);
}

Gpdm Gpdm::load(const std::filesystem::path& path, ModelMetadata* metadata) {
  const ModelEnvelope envelope = read_model_file(path, {"gpdm", "bgpdm"});
  const detail::PayloadReader r(envelope.payload, path.string());
  Gpdm m;
  m.X_ = r.matrix("X");
  const Eigen::Index n = m.X_.rows(), d = m.X_.cols();
  m.data_.Y = r.matrix("Y", n);
  const Eigen::Index D = m.data_.Y.cols();
  m.data_.mean = r.vector("mean", D);
  const Eigen::VectorXd W = r.vector("W", D);
  const Eigen::VectorXd beta = r.vector("beta", kBeta);
  const Eigen::VectorXd alpha = r.vector("alpha", kAlpha);
  m.data_.sequence_lengths = r.ints("sequence_lengths");
  m.data_.source_rows = r.ints("source_rows");
  const std::vector<int> replica = r.ints("replica");
  if (replica.size() != static_cast<std::size_t>(n)) r.fail(std::to_string(n) + " replica flags", std::to_string(replica.size()));
  m.data_.replica.assign(replica.begin(), replica.end());
  m.lambda_ = r.number("dynamics_weight");
  m.w_prior_variance_ = r.number("w_prior_variance");
  if (!(m.lambda_ > 0)) r.fail("a positive dynamics_weight", std::to_string(m.lambda_));
  if ((m.lambda_ == 1.0) != (envelope.model_type == "gpdm"))
    r.fail("dynamics_weight consistent with model type '" + envelope.model_type + "'", std::to_string(m.lambda_));
  Transitions t;
  try {
    m.data_.sequence_lengths = resolve_sequence_lengths(m.data_.sequence_lengths, static_cast<int>(n), "GPDM model", 2);
    m.data_.closed.assign(m.data_.sequence_lengths.size(), false);
    if (r.has("closed")) {
      const std::vector<int> closed = r.ints("closed");
      if (closed.size() != m.data_.sequence_lengths.size())
        r.fail(std::to_string(m.data_.sequence_lengths.size()) + " closed flags", std::to_string(closed.size()));
      m.data_.closed.assign(closed.begin(), closed.end());
    }
    t = make_transitions(m.data_.sequence_lengths, m.data_.closed);
  } catch (const InvalidArgument& e) {
    r.fail("sequence lengths (>= 2 each) summing to the number of training poses", e.what());
  }
  const auto np = static_cast<Eigen::Index>(t.in.size());
  const Eigen::MatrixXd KinvY = r.matrix("Kinv_Y", n, n);
  const Eigen::MatrixXd KinvYposes = r.matrix("Kinv_Y_poses", n, D);
  const Eigen::MatrixXd KinvX = r.matrix("Kinv_X", np, np);
  const Eigen::MatrixXd KinvXout = r.matrix("Kinv_X_out", np, d);
  try {
    m.pose_ = PosePrior::from_precomputed(m.X_, m.data_.Y, m.data_.mean, W, RbfKernel{beta[0], beta[1], beta[2]}, KinvY,
                                          KinvYposes, r.number("jitter_Y"));
    m.dynamics_ = DynamicsPrior::from_precomputed(detail::gather_rows(m.X_, t.in), detail::gather_rows(m.X_, t.out),
                                                  LinearRbfKernel{alpha[0], alpha[1], alpha[2], alpha[3]}, KinvX,
                                                  KinvXout, r.number("jitter_X"));
  } catch (const InvalidArgument& e) {
    r.fail("a consistent GPDM model", e.what());
  }
  if (r.has("sparse_training_poses")) {
    m.sparse_training_size_ = r.integer("sparse_training_poses");
    if (m.sparse_training_size_ < 0) r.fail("sparse_training_poses >= 0", std::to_string(m.sparse_training_size_));
  }
  if (metadata) *metadata = envelope.metadata;
  return m;
}

}  // namespace priortrack::gp
