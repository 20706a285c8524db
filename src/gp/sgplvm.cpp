#include "priortrack/gp/sgplvm.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gp/gp_terms.h"
#include "gp/learn_common.h"
#include "gp/payload.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/sequences.h"

namespace priortrack::gp {

// ---------------------------------------------------------------------------------------------
// Options and active set

bool SgplvmOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (latent_dim < 1) return fail("latent_dim must be >= 1, found " + std::to_string(latent_dim));
  if (active_set_size < 0) return fail("active_set_size must be >= 0, found " + std::to_string(active_set_size));
  if (active_set_rounds < 1) return fail("active_set_rounds must be >= 1, found " + std::to_string(active_set_rounds));
  if (!initial_kernel.is_valid()) return fail("initial kernel parameters must be finite and positive");
  if (!(w_prior_variance >= 0.0)) return fail("w_prior_variance must be >= 0");
  if (data.subsample < 1) return fail("subsample must be >= 1, found " + std::to_string(data.subsample));
  std::string why;
  if (!optimizer.IsValid(&why)) return fail("optimizer: " + why);
  return true;
}

std::vector<int> select_active_set(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& kernel, int m) {
  const auto n = static_cast<int>(X.rows());
  if (m < 1 || m > n)
    throw InvalidArgument("active set: expected 1 <= m <= " + std::to_string(n) + ", found " + std::to_string(m));
  // Pivoted partial Cholesky of K_Y: var[i] = sigma^2(x_i) given the chosen points (eq. 5.13).
  Eigen::VectorXd var = Eigen::VectorXd::Constant(n, kernel.self_covariance());
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, m);
  std::vector<bool> chosen(static_cast<std::size_t>(n), false);
  std::vector<int> active;
  Eigen::VectorXd column(n);
  for (int step = 0; step < m; ++step) {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (!chosen[static_cast<std::size_t>(i)] && (best < 0 || var[i] > var[best])) best = i;
    const double pivot = std::sqrt(std::max(var[best], 1e-300));
    kernel.cross_covariance(X, X.row(best).transpose(), column);
    column[best] += kernel.noise_variance();
    column.noalias() -= L.leftCols(step) * L.row(best).leftCols(step).transpose();
    L.col(step) = column / pivot;
    var -= L.col(step).cwiseAbs2();
    chosen[static_cast<std::size_t>(best)] = true;
    active.push_back(best);
  }
  return active;
}

// ---------------------------------------------------------------------------------------------
// Objective

SgplvmObjective::SgplvmObjective(Eigen::MatrixXd Y, int latent_dim, double w_prior_variance,
                                 const Eigen::MatrixXd* fixed_latent)
    : Y_(std::move(Y)),
      d_(latent_dim),
      w_prior_variance_(w_prior_variance),
      latent_free_(fixed_latent == nullptr),
      term_(std::make_unique<detail::ReconstructionTerm>()) {
  if (d_ < 1) throw InvalidArgument("SGPLVM objective: expected latent_dim >= 1, found " + std::to_string(d_));
  if (fixed_latent) {
    if (fixed_latent->rows() != Y_.rows() || fixed_latent->cols() != d_)
      throw InvalidArgument("SGPLVM objective: expected fixed latent positions of size " + std::to_string(Y_.rows()) +
                            "x" + std::to_string(d_));
    fixed_X_ = *fixed_latent;
  }
}

SgplvmObjective::~SgplvmObjective() = default;

int SgplvmObjective::num_parameters() const {
  return (latent_free_ ? static_cast<int>(Y_.rows()) * d_ : 0) + RbfKernel::kNumParameters + static_cast<int>(Y_.cols());
}

Eigen::VectorXd SgplvmObjective::pack(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& kernel,
                                      const Eigen::Ref<const Eigen::VectorXd>& w) const {
  Eigen::VectorXd p(num_parameters());
  Eigen::Index o = 0;
  if (latent_free_) {
    const Eigen::MatrixXd contiguous = X;
    p.head(X.size()) = Eigen::Map<const Eigen::VectorXd>(contiguous.data(), X.size());
    o = X.size();
  }
  p.segment<3>(o) = kernel.log_parameters();
  p.tail(Y_.cols()) = w.array().log().matrix();
  return p;
}

void SgplvmObjective::unpack(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::MatrixXd* X, RbfKernel* kernel,
                             Eigen::VectorXd* w) const {
  const Eigen::Index n = Y_.rows();
  Eigen::Index o = 0;
  if (latent_free_) {
    if (X) *X = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, d_);
    o = n * d_;
  } else if (X) {
    *X = fixed_X_;
  }
  if (kernel) *kernel = RbfKernel::from_log_parameters(p.segment<3>(o));
  if (w) *w = p.tail(Y_.cols()).array().exp().matrix();
}

bool SgplvmObjective::evaluate(const double* parameters, double* value, double* gradient) const {
  const Eigen::Index n = Y_.rows(), D = Y_.cols();
  const Eigen::Map<const Eigen::VectorXd> p(parameters, num_parameters());
  Eigen::Index o = 0;
  if (latent_free_) {
    X_ = Eigen::Map<const Eigen::MatrixXd>(parameters, n, d_);
    o = n * d_;
  } else {
    X_ = fixed_X_;
  }
  const Eigen::Vector3d log_beta = p.segment<3>(o);
  const RbfKernel kernel = RbfKernel::from_log_parameters(log_beta);
  const Eigen::VectorXd w = p.tail(D).array().exp().matrix();
  if (!kernel.is_valid() || !w.allFinite() || (w.array() <= 0.0).any()) return false;

  double f = 0.5 * X_.squaredNorm() + log_beta.sum();  // X prior and 1/beta priors (eq. 5.6)
  Eigen::Vector3d J_beta = Eigen::Vector3d::Ones();
  Eigen::VectorXd J_w = Eigen::VectorXd::Zero(D);
  if (gradient && latent_free_) J_X_ = X_;
  const bool ok = term_->evaluate(X_, Y_, kernel, w, w_prior_variance_, gradient != nullptr, &f,
                                  (gradient && latent_free_) ? &J_X_ : nullptr, J_beta, J_w);
  if (!ok || !std::isfinite(f)) return false;
  *value = f;
  if (gradient) {
    Eigen::Map<Eigen::VectorXd> g(gradient, num_parameters());
    if (latent_free_) g.head(n * d_) = Eigen::Map<const Eigen::VectorXd>(J_X_.data(), n * d_);
    g.segment<3>(o) = J_beta;
    g.tail(D) = J_w;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Model

Sgplvm::Sgplvm(TrainingSet data, Eigen::MatrixXd X, RbfKernel kernel, Eigen::VectorXd W, std::vector<int> active_set)
    : data_(std::move(data)), X_(std::move(X)), active_(std::move(active_set)) {
  if (X_.rows() != data_.Y.rows())
    throw InvalidArgument("SGPLVM: expected one latent position per training pose (" + std::to_string(data_.Y.rows()) +
                          "), found " + std::to_string(X_.rows()));
  if (active_.empty()) {
    active_.resize(static_cast<std::size_t>(X_.rows()));
    std::iota(active_.begin(), active_.end(), 0);
  }
  for (int i : active_)
    if (i < 0 || i >= X_.rows())
      throw InvalidArgument("SGPLVM: active-set index " + std::to_string(i) + " outside [0, " +
                            std::to_string(X_.rows()) + ")");
  prior_ = PosePrior(detail::gather_rows(X_, active_), detail::gather_rows(data_.Y, active_), data_.mean, std::move(W),
                     kernel);
}

double Sgplvm::learning_objective() const {
  const Eigen::MatrixXd Y = detail::gather_rows(data_.Y, active_);
  SgplvmObjective objective(Y, latent_dim(), w_prior_variance_);
  const Eigen::VectorXd p = objective.pack(detail::gather_rows(X_, active_), kernel(), scales());
  double f = 0.0;
  if (!objective.evaluate(p.data(), &f, nullptr)) throw InternalError("SGPLVM objective undefined at a learned model");
  return f;
}

FitLatentResult Sgplvm::fit_latent(const Eigen::Ref<const Eigen::VectorXd>& y, const FitLatentOptions& options) const {
  if (y.size() != pose_dim())
    throw InvalidArgument("SGPLVM: expected a pose of size " + std::to_string(pose_dim()) + ", found " +
                          std::to_string(y.size()));
  Eigen::Index best = 0;
  const Eigen::VectorXd centred = y - data_.mean;
  ((data_.Y.rowwise() - centred.transpose()) * scales().asDiagonal()).rowwise().squaredNorm().minCoeff(&best);
  return prior_.fit_latent(y, X_.row(best).transpose(), options);
}

Sgplvm Sgplvm::learn(const Eigen::Ref<const Eigen::MatrixXd>& poses, const std::vector<int>& lengths,
                     const SgplvmOptions& options, LearnSummary* summary_out) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("SGPLVM options: " + why);
  TrainingDataOptions data_options = options.data;
  data_options.replicate_first_pose = false;
  TrainingSet data = make_training_set(poses, lengths, data_options);
  detail::require_no_constant_columns(data.Y, options.constant_column_tolerance, options.w_prior_variance, "SGPLVM");
  detail::zero_constant_columns(data.Y, options.constant_column_tolerance);
  const auto n = static_cast<int>(data.Y.rows());
  const int d = options.latent_dim;
  Eigen::MatrixXd X = initial_latent_positions(data.Y, d, options.init, data.sequence_lengths, options.init_options);
  RbfKernel kernel = options.initial_kernel;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(data.Y.cols());
  LearnSummary summary;
  std::vector<int> active;
  const bool use_active = options.active_set_size > 0 && options.active_set_size < n;

  if (!use_active) {
    SgplvmObjective objective(data.Y, d, options.w_prior_variance, options.optimize_latent ? nullptr : &X);
    Eigen::VectorXd p = objective.pack(X, kernel, w);
    summary = minimize(objective, p, options.optimizer);
    objective.unpack(p, &X, &kernel, &w);
    detail::require_usable(summary, p.allFinite(), "SGPLVM");
  } else {
    std::vector<int> previous;
    int iteration_offset = 0;
    OptimizerOptions round_options = options.optimizer;
    for (int round = 0; round < options.active_set_rounds; ++round) {
      active = select_active_set(X, kernel, options.active_set_size);
      Eigen::MatrixXd X_active = detail::gather_rows(X, active);
      const Eigen::MatrixXd Y_active = detail::gather_rows(data.Y, active);
      if (options.optimizer.progress) {
        round_options.progress = [&, offset = iteration_offset](const IterationReport& r) {
          IterationReport shifted = r;
          shifted.iteration += offset;
          options.optimizer.progress(shifted);
        };
      }
      SgplvmObjective objective(Y_active, d, options.w_prior_variance, options.optimize_latent ? nullptr : &X_active);
      Eigen::VectorXd p = objective.pack(X_active, kernel, w);
      const LearnSummary s = minimize(objective, p, round_options);
      detail::require_usable(s, p.allFinite(), "SGPLVM");
      objective.unpack(p, &X_active, &kernel, &w);
      for (std::size_t i = 0; i < active.size(); ++i) X.row(active[i]) = X_active.row(static_cast<Eigen::Index>(i));
      detail::accumulate_summary(summary, s, round == 0);
      iteration_offset += s.iterations + 1;  // each round reports its own iteration 0
      if (options.optimize_latent) {
        // Step 3: inactive points to their most likely latent position under the active GP.
        const PosePrior prior(X_active, Y_active, data.mean, w, kernel);
        std::vector<bool> is_active(static_cast<std::size_t>(n), false);
        for (int i : active) is_active[static_cast<std::size_t>(i)] = true;
        for (int i = 0; i < n; ++i) {
          if (is_active[static_cast<std::size_t>(i)]) continue;
          // Two starts: the point's current position, and the latent position of the active
          // pose nearest to it (where the GP surely explains a similar pose); keep the better.
          const Eigen::VectorXd y = data.Y.row(i).transpose() + data.mean;
          const int nearest = prior.nearest_training_pose(y);
          const FitLatentResult a = prior.fit_latent(y, X.row(i).transpose(), options.inactive_fit);
          const FitLatentResult b = prior.fit_latent(y, X_active.row(nearest).transpose(), options.inactive_fit);
          const FitLatentResult& best = (b.objective < a.objective || !a.x.allFinite()) ? b : a;
          if (best.x.allFinite() && std::isfinite(best.objective)) X.row(i) = best.x.transpose();
        }
      }
      std::vector<int> sorted = active;
      std::sort(sorted.begin(), sorted.end());
      const bool stable = sorted == previous;
      previous = sorted;
      summary.message = "active-set round " + std::to_string(round + 1) + "/" + std::to_string(options.active_set_rounds) +
                        (stable ? " (active set unchanged)" : "") + ": " + s.message;
      if (stable && s.converged) break;
    }
  }
  if (summary_out) *summary_out = summary;
  Sgplvm model(std::move(data), std::move(X), kernel, std::move(w), std::move(active));
  model.w_prior_variance_ = options.w_prior_variance;
  return model;
}

// ---------------------------------------------------------------------------------------------
// Model files

void Sgplvm::save(const std::filesystem::path& path, const ModelMetadata& metadata) const {
  nlohmann::json j;
  j["X"] = detail::encode_matrix(X_);
  j["Y"] = detail::encode_matrix(data_.Y);
  j["mean"] = detail::encode_matrix(data_.mean);
  j["W"] = detail::encode_matrix(scales());
  j["beta"] = detail::encode_matrix(Eigen::Vector3d(kernel().beta1, kernel().beta2, kernel().beta3));
  j["active_set"] = detail::encode_ints(active_);
  j["sequence_lengths"] = detail::encode_ints(data_.sequence_lengths);
  j["source_rows"] = detail::encode_ints(data_.source_rows);
  j["w_prior_variance"] = w_prior_variance_;
  j["Kinv"] = detail::encode_matrix(prior_.inverse_kernel_matrix());
  j["Kinv_Y"] = detail::encode_matrix(prior_.inverse_kernel_times_poses());
  j["jitter"] = prior_.jitter();
  ModelEnvelope envelope;
  envelope.model_type = "sgplvm";
  envelope.payload = nlohmann::json::to_cbor(j);
  envelope.metadata = metadata;
  write_model_file(path, envelope);
}

Sgplvm Sgplvm::load(const std::filesystem::path& path, ModelMetadata* metadata) {
  const ModelEnvelope envelope = read_model_file(path, {"sgplvm"});
  const detail::PayloadReader r(envelope.payload, path.string());
  Sgplvm m;
  m.X_ = r.matrix("X");
  const Eigen::Index n = m.X_.rows();
  m.data_.Y = r.matrix("Y", n);
  const Eigen::Index D = m.data_.Y.cols();
  m.data_.mean = r.vector("mean", D);
  const Eigen::VectorXd W = r.vector("W", D);
  const Eigen::VectorXd beta = r.vector("beta", 3);
  m.active_ = r.ints("active_set");
  m.data_.sequence_lengths = r.ints("sequence_lengths");
  m.data_.source_rows = r.ints("source_rows");
  m.data_.replica.assign(static_cast<std::size_t>(n), false);
  m.w_prior_variance_ = r.number("w_prior_variance");
  for (int i : m.active_)
    if (i < 0 || i >= n) r.fail("active-set indices in [0, " + std::to_string(n) + ")", std::to_string(i));
  try {
    (void)resolve_sequence_lengths(m.data_.sequence_lengths, static_cast<int>(n), "SGPLVM model");
  } catch (const InvalidArgument& e) {
    r.fail("sequence lengths summing to the number of training poses", e.what());
  }
  const auto m_active = static_cast<Eigen::Index>(m.active_.size());
  const Eigen::MatrixXd Kinv = r.matrix("Kinv", m_active, m_active);
  const Eigen::MatrixXd Kinv_Y = r.matrix("Kinv_Y", m_active, D);
  const RbfKernel kernel{beta[0], beta[1], beta[2]};
  try {
    m.prior_ = PosePrior::from_precomputed(detail::gather_rows(m.X_, m.active_), detail::gather_rows(m.data_.Y, m.active_),
                                           m.data_.mean, W, kernel, Kinv, Kinv_Y, r.number("jitter"));
  } catch (const InvalidArgument& e) {
    r.fail("a consistent SGPLVM model", e.what());
  }
  if (metadata) *metadata = envelope.metadata;
  return m;
}

}  // namespace priortrack::gp
