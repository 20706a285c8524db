#include "priortrack/gp/sparse_gpdm.h"

#include <algorithm>
#include <cmath>

#include "gp/dense_core.h"
#include "gp/learn_common.h"
#include "gp/pair_runner.h"
#include "gp/sparse_learning.h"
#include "priortrack/core/error.h"

namespace priortrack::gp {

namespace dense = detail::dense;

using detail::kAlpha;
using detail::kBeta;

namespace {

Eigen::MatrixXd rows_of(const Eigen::MatrixXd& M, const std::vector<int>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), M.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = M.row(rows[i]);
  return out;
}

std::vector<int> inducing_rows(const Transitions& t, const std::vector<int>& transitions) {
  std::vector<int> rows;
  rows.reserve(2 * transitions.size());
  for (int k : transitions) {
    rows.push_back(t.in[static_cast<std::size_t>(k)]);
    rows.push_back(t.out[static_cast<std::size_t>(k)]);
  }
  return rows;
}
}  // namespace

std::vector<int> select_inducing_transitions(const std::vector<int>& lengths, int K) {
  const Transitions t = make_transitions(lengths);
  const auto np = static_cast<int>(t.in.size());
  if (K < 1 || 2 * K > np)
    throw InvalidArgument("sparse GPDM: expected 1 <= inducing transitions <= " + std::to_string(np / 2) +
                          " (half the " + std::to_string(np) + " transitions), found " + std::to_string(K));
  std::vector<int> chosen(static_cast<std::size_t>(K));
  // Spacing np / K >= 2: consecutive choices are at least two transitions apart, so no end
  // point is shared (a transition's output is the next one's input).
  for (int k = 0; k < K; ++k)
    chosen[static_cast<std::size_t>(k)] = static_cast<int>((static_cast<long long>(k) * np) / K);
  return chosen;
}

// ---------------------------------------------------------------------------------------------
// Objective

SparseGpdmObjective::SparseGpdmObjective(Eigen::MatrixXd Y, std::vector<int> lengths, int latent_dim,
                                         double dynamics_weight, double w_prior_variance, std::vector<int> pose_rows,
                                         std::vector<int> dynamics_transitions, double uu_jitter)
    : Y_(std::move(Y)),
      lengths_(resolve_sequence_lengths(lengths, static_cast<int>(Y_.rows()), "sparse GPDM", 2)),
      transitions_(make_transitions(lengths_)),
      d_(latent_dim),
      lambda_(dynamics_weight),
      w_prior_variance_(w_prior_variance),
      uu_jitter_(uu_jitter),
      pose_rows_(std::move(pose_rows)),
      dynamics_transitions_(std::move(dynamics_transitions)),
      layout_(Y_, lengths_, latent_dim, dynamics_weight > 0 ? dynamics_weight : 1.0, w_prior_variance) {
  if (d_ < 1) throw InvalidArgument("sparse GPDM objective: expected latent_dim >= 1, found " + std::to_string(d_));
  if (!(lambda_ > 0))
    throw InvalidArgument("sparse GPDM objective: expected a positive dynamics weight, found " + std::to_string(lambda_));
  if (!(uu_jitter_ >= 0)) throw InvalidArgument("sparse GPDM objective: expected uu_jitter >= 0");
  if (pose_rows_.empty() || dynamics_transitions_.empty())
    throw InvalidArgument("sparse GPDM objective: expected at least one inducing point in each GP");
  for (int r : pose_rows_)
    if (r < 0 || r >= Y_.rows())
      throw InvalidArgument("sparse GPDM objective: inducing row " + std::to_string(r) + " outside [0, " +
                            std::to_string(Y_.rows()) + ")");
  for (int k : dynamics_transitions_)
    if (k < 0 || k >= static_cast<int>(transitions_.in.size()))
      throw InvalidArgument("sparse GPDM objective: inducing transition " + std::to_string(k) + " outside [0, " +
                            std::to_string(transitions_.in.size()) + ")");
}

SparseGpdmObjective::~SparseGpdmObjective() = default;

int SparseGpdmObjective::num_parameters() const { return layout_.num_parameters(); }

Eigen::VectorXd SparseGpdmObjective::pack(const Eigen::Ref<const Eigen::MatrixXd>& X, const RbfKernel& pose_kernel,
                                          const LinearRbfKernel& dynamics_kernel,
                                          const Eigen::Ref<const Eigen::VectorXd>& w) const {
  return layout_.pack(X, pose_kernel, dynamics_kernel, w);
}

void SparseGpdmObjective::unpack(const Eigen::Ref<const Eigen::VectorXd>& parameters, Eigen::MatrixXd* X,
                                 RbfKernel* pose_kernel, LinearRbfKernel* dynamics_kernel, Eigen::VectorXd* w) const {
  layout_.unpack(parameters, X, pose_kernel, dynamics_kernel, w);
}

void SparseGpdmObjective::set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }

bool SparseGpdmObjective::evaluate(const double* parameters, double* value, double* gradient) const {
  const Eigen::Index n = Y_.rows(), D = Y_.cols();
  const Eigen::Map<const Eigen::VectorXd> p(parameters, num_parameters());
  const Eigen::Index o = n * d_;
  X_ = Eigen::Map<const Eigen::MatrixXd>(parameters, n, d_);
  const RbfKernel beta = RbfKernel::from_log_parameters(p.segment<kBeta>(o));
  const LinearRbfKernel alpha = LinearRbfKernel::from_log_parameters(p.segment<kAlpha>(o + kBeta));
  const Eigen::VectorXd w = p.tail(D).array().exp().matrix();
  if (!beta.is_valid() || !alpha.is_valid() || !w.allFinite() || (w.array() <= 0.0).any()) return false;
  const bool want = gradient != nullptr;

  double f = p.segment<kBeta>(o).sum() + p.segment<kAlpha>(o + kBeta).sum();
  T_.resize(n, D);
  T_.noalias() = Y_ * w.asDiagonal();
  U_.resize(static_cast<Eigen::Index>(pose_rows_.size()), d_);
  for (std::size_t i = 0; i < pose_rows_.size(); ++i) U_.row(static_cast<Eigen::Index>(i)) = X_.row(pose_rows_[i]);
  const auto np = static_cast<Eigen::Index>(transitions_.in.size());
  X_in_.resize(np, d_);
  X_out_.resize(np, d_);
  for (Eigen::Index t = 0; t < np; ++t) {
    X_in_.row(t) = X_.row(transitions_.in[static_cast<std::size_t>(t)]);
    X_out_.row(t) = X_.row(transitions_.out[static_cast<std::size_t>(t)]);
  }
  V_.resize(static_cast<Eigen::Index>(dynamics_transitions_.size()), d_);
  for (std::size_t k = 0; k < dynamics_transitions_.size(); ++k) V_.row(static_cast<Eigen::Index>(k)) = X_in_.row(dynamics_transitions_[k]);

  const dense::Implementation& impl = dense::best_implementation();
  const int inner = threads_ > 2 ? threads_ - 1 : 1;
  dense::SparseTermArgs rec;
  rec.X = X_.data();
  rec.n = n;
  rec.d = d_;
  rec.U = U_.data();
  rec.m = U_.rows();
  rec.T = T_.data();
  rec.c = D;
  rec.kernel = dense::KernelParams{dense::KernelKind::kRbf, beta.beta1, beta.beta2, 0.0, beta.noise_variance()};
  rec.uu_jitter = uu_jitter_;
  rec.gradient = want;
  rec.threads = threads_ > 1 ? inner : 1;
  dense::SparseTermArgs dyn = rec;
  dyn.X = X_in_.data();
  dyn.n = np;
  dyn.U = V_.data();
  dyn.m = V_.rows();
  dyn.T = X_out_.data();
  dyn.c = d_;
  dyn.kernel = dense::KernelParams{dense::KernelKind::kLinearRbf, alpha.alpha1, alpha.alpha2, alpha.alpha3,
                                   alpha.noise_variance()};
  dyn.weight = lambda_;
  dyn.threads = 1;
  dense::SparseTermResult rr, rd;
  if (want) {
    J_X_rec_.resize(n, d_);
    J_U_rec_.resize(rec.m, d_);
    J_T_rec_.resize(n, D);
    rr.J_X = J_X_rec_.data();
    rr.J_U = J_U_rec_.data();
    rr.J_T = J_T_rec_.data();
    J_X_dyn_.resize(np, d_);
    J_U_dyn_.resize(dyn.m, d_);
    J_T_dyn_.resize(np, d_);
    rd.J_X = J_X_dyn_.data();
    rd.J_U = J_U_dyn_.data();
    rd.J_T = J_T_dyn_.data();
  }
  ws_rec_.resize(static_cast<Eigen::Index>(dense::sparse_term_workspace(n, d_, rec.m, D)));
  ws_dyn_.resize(static_cast<Eigen::Index>(dense::sparse_term_workspace(np, d_, dyn.m, d_)));
  bool ok_rec = false, ok_dyn = false;
  auto run_rec = [&] { ok_rec = impl.sparse_term(rec, ws_rec_.data(), rr); };
  auto run_dyn = [&] { ok_dyn = impl.sparse_term(dyn, ws_dyn_.data(), rd); };
  if (threads_ > 1) {
    if (!pair_) pair_ = std::make_unique<detail::PairRunner>();
    pair_->run(run_rec, run_dyn);
  } else {
    run_rec();
    run_dyn();
  }
  if (!ok_rec || !ok_dyn) return false;

  for (int s : transitions_.starts) f += 0.5 * X_.row(s).squaredNorm();
  f += rr.value - static_cast<double>(n) * w.array().log().sum();
  if (w_prior_variance_ > 0) f += 0.5 * w.squaredNorm() / w_prior_variance_;
  f += rd.value;
  if (!std::isfinite(f)) return false;
  *value = f;
  if (!want) return true;

  Eigen::Map<Eigen::VectorXd> g(gradient, num_parameters());
  J_X_.setZero(n, d_);
  for (int s : transitions_.starts) J_X_.row(s) += X_.row(s);
  J_X_ += J_X_rec_;
  for (std::size_t i = 0; i < pose_rows_.size(); ++i) J_X_.row(pose_rows_[i]) += J_U_rec_.row(static_cast<Eigen::Index>(i));
  for (Eigen::Index t = 0; t < np; ++t) {
    J_X_.row(transitions_.in[static_cast<std::size_t>(t)]) += J_X_dyn_.row(t);
    J_X_.row(transitions_.out[static_cast<std::size_t>(t)]) += J_T_dyn_.row(t);
  }
  for (std::size_t k = 0; k < dynamics_transitions_.size(); ++k)
    J_X_.row(transitions_.in[static_cast<std::size_t>(dynamics_transitions_[k])]) += J_U_dyn_.row(static_cast<Eigen::Index>(k));
  g.head(n * d_) = Eigen::Map<const Eigen::VectorXd>(J_X_.data(), n * d_);
  g[o] = 1.0 + rr.J_log_params[0];
  g[o + 1] = 1.0 + rr.J_log_params[1];
  g[o + 2] = 1.0 + rr.J_log_params[3];
  for (int i = 0; i < kAlpha; ++i) g[o + kBeta + i] = 1.0 + rd.J_log_params[i];
  for (Eigen::Index j = 0; j < D; ++j) {
    double gj = J_T_rec_.col(j).dot(T_.col(j)) - static_cast<double>(n);
    if (w_prior_variance_ > 0) gj += w[j] * w[j] / w_prior_variance_;
    g[o + kBeta + kAlpha + j] = gj;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// The learned model over the inducing points

Gpdm Gpdm::from_inducing(const TrainingSet& data, const Eigen::MatrixXd& X, const std::vector<int>& transitions,
                         const RbfKernel& pose_kernel, const LinearRbfKernel& dynamics_kernel, const Eigen::VectorXd& W,
                         double dynamics_weight, double w_prior_variance, double uu_jitter) {
  if (X.rows() != data.Y.rows())
    throw InvalidArgument("sparse GPDM: expected one latent position per training pose (" +
                          std::to_string(data.Y.rows()) + "), found " + std::to_string(X.rows()));
  const Transitions t = make_transitions(data.sequence_lengths);
  for (int k : transitions)
    if (k < 0 || k >= static_cast<int>(t.in.size()))
      throw InvalidArgument("sparse GPDM: inducing transition " + std::to_string(k) + " outside the transitions");
  const std::vector<int> rows = inducing_rows(t, transitions);
  Gpdm m;
  m.data_.Y = rows_of(data.Y, rows);
  m.data_.mean = data.mean;
  m.data_.sequence_lengths.assign(transitions.size(), 2);
  for (int r : rows) {
    m.data_.source_rows.push_back(data.source_rows.empty() ? r : data.source_rows[static_cast<std::size_t>(r)]);
    m.data_.replica.push_back(data.replica.empty() ? false : static_cast<bool>(data.replica[static_cast<std::size_t>(r)]));
  }
  m.X_ = rows_of(X, rows);
  m.lambda_ = dynamics_weight;
  m.w_prior_variance_ = w_prior_variance;
  m.sparse_training_size_ = static_cast<int>(data.Y.rows());
  const Eigen::Index n = X.rows(), d = X.cols(), M = m.X_.rows(), D = data.Y.cols();
  const Eigen::MatrixXd Xc = X, Yc = data.Y;
  dense::SparseTermArgs a;
  a.X = Xc.data();
  a.n = n;
  a.d = d;
  a.U = m.X_.data();
  a.m = M;
  a.T = Yc.data();
  a.c = D;
  a.kernel = dense::KernelParams{dense::KernelKind::kRbf, pose_kernel.beta1, pose_kernel.beta2, 0.0,
                                 pose_kernel.noise_variance()};
  a.uu_jitter = uu_jitter;
  Eigen::MatrixXd A(M, D), Q(M, M);
  if (!dense::sparse_predictive(a, A.data(), Q.data()))
    throw Error("sparse GPDM: the inducing kernel matrix could not be factorised");
  m.pose_ = PosePrior::from_precomputed(m.X_, m.data_.Y, m.data_.mean, W, pose_kernel, std::move(Q), std::move(A), 0.0);
  const Transitions mt = make_transitions(m.data_.sequence_lengths);
  m.dynamics_ = DynamicsPrior(detail::gather_rows(m.X_, mt.in), detail::gather_rows(m.X_, mt.out), dynamics_kernel);
  return m;
}

namespace detail {

Gpdm learn_sparse_gpdm(const TrainingSet& data, Eigen::MatrixXd X, const RbfKernel& pose_kernel,
                       const LinearRbfKernel& dynamics_kernel, double dynamics_weight, const GpdmOptions& options,
                       LearnSummary* summary) {
  const int K = options.inducing / 2;
  const std::vector<int> transitions = select_inducing_transitions(data.sequence_lengths, std::max(1, K));
  const Transitions t = make_transitions(data.sequence_lengths);
  constexpr double kUuJitter = 1e-6;
  SparseGpdmObjective objective(data.Y, data.sequence_lengths, options.latent_dim, dynamics_weight,
                                options.w_prior_variance, inducing_rows(t, transitions), transitions, kUuJitter);
  objective.set_threads(options.threads);
  Eigen::VectorXd p = objective.pack(X, pose_kernel, dynamics_kernel, Eigen::VectorXd::Ones(data.Y.cols()));
  *summary = minimize(objective, p, options.optimizer);
  require_usable(*summary, p.allFinite(), "sparse GPDM");
  RbfKernel beta;
  LinearRbfKernel alpha;
  Eigen::VectorXd w;
  objective.unpack(p, &X, &beta, &alpha, &w);
  summary->message = "sparse (" + std::to_string(2 * transitions.size()) + " inducing points of " +
                     std::to_string(data.Y.rows()) + "): " + summary->message;
  return Gpdm::from_inducing(data, X, transitions, beta, alpha, w, dynamics_weight, options.w_prior_variance, kUuJitter);
}

}  // namespace detail
}  // namespace priortrack::gp
