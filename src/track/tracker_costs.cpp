#include "tracker_costs.h"

#include <ceres/rotation.h>

#include <cmath>
#include <cstring>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack::detail {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
}  // namespace

// ---- BodyModel ---------------------------------------------------------------------------

BodyModel::BodyModel(const PoseLayout& layout_in, const Eigen::VectorXd& template_in, const PinholeCamera& camera_in,
                     const gp::PosePrior* mean_pose)
    : layout(&layout_in),
      template_dofs(template_in),
      camera(&camera_in),
      mean_pose_prior(mean_pose),
      fk(layout_in.skeleton()),
      root_C(layout_in.skeleton().joint(0).dof_frame),
      root_offset(layout_in.skeleton().joint(0).offset),
      segments(segment_map(layout_in.skeleton())) {}

int BodyModel::pose_block_size() const { return mean_pose_prior ? mean_pose_prior->latent_dim() : layout->size(); }
int BodyModel::calibration_size() const { return kNumProportionParams + 3 * static_cast<int>(offset_joints.size()); }

// ---- FrameKinematics ---------------------------------------------------------------------

FrameKinematics::FrameKinematics(const BodyModel& body, std::vector<int> joints, const Eigen::Matrix3d* Q_ref)
    : body_(&body), joints_(std::move(joints)), Q_ref_(Q_ref) {
  cached_.assign(static_cast<size_t>(6 + body.pose_block_size() + body.calibration_size()), 0.0);
  if (body.mean_pose_prior) {
    gp_ws_ = std::make_unique<gp::PosePrior::Workspace>(*body.mean_pose_prior);
    y_.resize(body.layout->size());
    J_mean_x_.resize(body.layout->size(), body.mean_pose_prior->latent_dim());
  }
}

void FrameKinematics::root_state(const BodyModel& body, const Eigen::Matrix3d& Q_ref, const double* z, const double* phi,
                                 JointState* state, Eigen::Matrix3d* world_R_root, Eigen::Matrix3d* J_left) {
  const Eigen::Matrix3d R = so3_exp(Eigen::Vector3d(phi[0], phi[1], phi[2]), J_left) * Q_ref;
  state->dof_rotation = body.root_C.transpose() * R * body.root_C;
  state->translation = Eigen::Vector3d(z[0], z[1], z[2]) - body.root_offset;
  if (world_R_root) *world_R_root = R;
}

bool FrameKinematics::update(const double* z, const double* phi, const double* pose, bool need_jacobian,
                             const double* log_proportions) {
  const int n = body_->pose_block_size();
  const bool with_props = log_proportions != nullptr;
  const int K = with_props ? body_->calibration_size() : 0;
  const bool same = have_values_ && have_proportions_ == with_props && cached_Q_ref_ == *Q_ref_ &&
                    std::memcmp(cached_.data(), z, 3 * sizeof(double)) == 0 &&
                    std::memcmp(cached_.data() + 3, phi, 3 * sizeof(double)) == 0 &&
                    std::memcmp(cached_.data() + 6, pose, static_cast<size_t>(n) * sizeof(double)) == 0 &&
                    (!with_props ||
                     std::memcmp(cached_.data() + 6 + n, log_proportions, static_cast<size_t>(K) * sizeof(double)) == 0);
  if (same && (have_jacobian_ || !need_jacobian)) return P_.allFinite();
  if (!all_finite(z, 3) || !all_finite(phi, 3) || !all_finite(pose, n)) return false;
  if (with_props && !all_finite(log_proportions, K)) return false;
  std::memcpy(cached_.data(), z, 3 * sizeof(double));
  std::memcpy(cached_.data() + 3, phi, 3 * sizeof(double));
  std::memcpy(cached_.data() + 6, pose, static_cast<size_t>(n) * sizeof(double));
  if (with_props) std::memcpy(cached_.data() + 6 + n, log_proportions, static_cast<size_t>(K) * sizeof(double));
  cached_Q_ref_ = *Q_ref_;
  have_values_ = true;
  have_jacobian_ = need_jacobian;
  have_proportions_ = with_props;

  const PoseLayout& layout = *body_->layout;
  Eigen::Map<const Eigen::VectorXd> p(pose, n);
  if (body_->mean_pose_prior) {
    body_->mean_pose_prior->mean(p, *gp_ws_, y_, need_jacobian ? &J_mean_x_ : nullptr);
  } else {
    y_ = p;
  }
  layout.decode_with_jacobian(y_, body_->template_dofs, &states_, &generators_);
  const int L = layout.size();
  if (with_props) {
    const Skeleton& skeleton = layout.skeleton();
    for (int j = 1; j < skeleton.num_joints(); ++j) {
      const int seg = body_->segments.segment_of_joint[static_cast<size_t>(j)];
      const double m = std::exp(log_proportions[0] + (seg >= 0 ? log_proportions[1 + seg] : 0.0));
      const Eigen::Vector3d& offset = skeleton.joint(j).offset;
      states_[static_cast<size_t>(j)].translation += (m - 1.0) * offset;
      if (need_jacobian) {
        generators_.push_back(JointGenerator{j, L, Eigen::Vector3d::Zero(), m * offset});
        if (seg >= 0) generators_.push_back(JointGenerator{j, L + 1 + seg, Eigen::Vector3d::Zero(), m * offset});
      }
    }
    // Offset corrections: a translation of joint j (and its subtree) in its parent's frame.
    for (size_t i = 0; i < body_->offset_joints.size(); ++i) {
      const int j = body_->offset_joints[i];
      const double* d = log_proportions + kNumProportionParams + 3 * i;
      states_[static_cast<size_t>(j)].translation += Eigen::Vector3d(d[0], d[1], d[2]);
      if (need_jacobian)
        for (int a = 0; a < 3; ++a)
          generators_.push_back(JointGenerator{j, L + kNumProportionParams + 3 * static_cast<int>(i) + a, Eigen::Vector3d::Zero(),
                                               Eigen::Vector3d::Unit(a)});
    }
  }
  root_state(*body_, *Q_ref_, z, phi, &states_[0], nullptr, &J_left_);
  z_ = Eigen::Vector3d(z[0], z[1], z[2]);
  body_->fk.positions_and_jacobian(states_, generators_, L + K, joints_, &ws_, &P_, need_jacobian ? &J_y_ : nullptr);
  if (need_jacobian) {
    if (with_props) {
      J_prop_ = J_y_.rightCols(K);
      if (body_->mean_pose_prior) J_.noalias() = J_y_.leftCols(L) * J_mean_x_;
      else J_ = J_y_.leftCols(L);
    } else if (body_->mean_pose_prior) {
      J_.noalias() = J_y_ * J_mean_x_;
    } else {
      J_ = J_y_;
    }
  }
  return P_.allFinite();
}

Eigen::Matrix3d FrameKinematics::J_phi(int i) const {
  // o = exp(phi) Q: d o = [J_l dphi]x o, so every joint turns about the root: dp = (J_l dphi) x (p - z).
  return -skew(P_.col(i) - z_) * J_left_;
}

void FrameKinematics::world_frames(std::vector<Eigen::Isometry3d>* out) const {
  const int nj = body_->layout->skeleton().num_joints();
  out->assign(static_cast<size_t>(nj), Eigen::Isometry3d::Identity());
  for (int i : ws_.evaluated) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = ws_.world_R_joint[static_cast<size_t>(i)];
    T.translation() = ws_.world_p_joint[static_cast<size_t>(i)];
    (*out)[static_cast<size_t>(i)] = T;
  }
}

void FrameKinematics::joint_twists(Eigen::MatrixXd* T_out) const {
  const Skeleton& skeleton = body_->layout->skeleton();
  const int nj = skeleton.num_joints();
  const int L = body_->layout->size();
  const int n = body_->pose_block_size();
  // Pose columns in y space first.
  Eigen::MatrixXd Ty = Eigen::MatrixXd::Zero(6 * nj, L);
  for (const JointGenerator& g : generators_) {
    if (g.param < 0 || g.param >= L) continue;  // calibration parameters: not included
    const int j = g.joint;
    const int parent = skeleton.joint(j).parent;
    const Eigen::Vector3d a = ws_.world_R_dof[static_cast<size_t>(j)] * g.omega;
    const Eigen::Vector3d vel =
        parent >= 0 ? Eigen::Vector3d(ws_.world_R_joint[static_cast<size_t>(parent)] * g.velocity) : g.velocity;
    const Eigen::Vector3d& pj = ws_.world_p_joint[static_cast<size_t>(j)];
    for (int i : ws_.evaluated) {
      if (!body_->fk.is_ancestor_or_self(j, i)) continue;
      Ty.block<3, 1>(6 * i, g.param) += a;
      Ty.block<3, 1>(6 * i + 3, g.param) += a.cross(ws_.world_p_joint[static_cast<size_t>(i)] - pj) + vel;
    }
  }
  Eigen::MatrixXd& T = *T_out;
  T.setZero(6 * nj, 6 + n);
  if (body_->mean_pose_prior) T.rightCols(n).noalias() = Ty * J_mean_x_;
  else T.rightCols(n) = Ty;
  for (int i : ws_.evaluated) {
    const Eigen::Vector3d r = ws_.world_p_joint[static_cast<size_t>(i)] - z_;
    for (int c = 0; c < 3; ++c) {
      T(6 * i + 3 + c, c) = 1.0;
      const Eigen::Vector3d a = J_left_.col(c);
      T.block<3, 1>(6 * i, 3 + c) = a;
      T.block<3, 1>(6 * i + 3, 3 + c) = a.cross(r);
    }
  }
}

// ---- JointObservationCost ----------------------------------------------------------------

JointObservationCost::JointObservationCost(FrameKinematics* frame, int index, Eigen::Vector2d measurement, double weight,
                                           bool with_proportions, const PinholeCamera* camera)
    : frame_(frame),
      index_(index),
      m_(std::move(measurement)),
      w_(weight),
      with_proportions_(with_proportions),
      camera_(camera ? camera : frame->body().camera) {
  set_num_residuals(2);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(frame->body().pose_block_size());
  if (with_proportions) mutable_parameter_block_sizes()->push_back(frame->body().calibration_size());
}

bool JointObservationCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  if (!frame_->update(parameters[0], parameters[1], parameters[2], jacobians != nullptr,
                      with_proportions_ ? parameters[3] : nullptr))
    return false;
  const Eigen::Vector3d p = frame_->positions().col(index_);
  const PinholeCamera& cam = *camera_;
  const Eigen::Vector3d pc = cam.to_camera(p);
  if (!(pc.z() > 1.0)) {
    // Behind (or in) the focal plane: a large, smooth penalty that pushes the point forward,
    // instead of a mirrored projection.
    residuals[0] = w_ * 1e3 * (1.0 - pc.z() / 1000.0);
    residuals[1] = 0.0;
    if (jacobians) {
      const Eigen::RowVector3d dz_dp = cam.camera_R_world.row(2);
      const Eigen::RowVector3d g = -w_ * dz_dp;
      if (jacobians[0]) {
        Eigen::Map<RowMatrix> J(jacobians[0], 2, 3);
        J.row(0) = g;
        J.row(1).setZero();
      }
      if (jacobians[1]) {
        Eigen::Map<RowMatrix> J(jacobians[1], 2, 3);
        J.row(0) = g * frame_->J_phi(index_);
        J.row(1).setZero();
      }
      if (jacobians[2]) {
        const int n = frame_->body().pose_block_size();
        Eigen::Map<RowMatrix> J(jacobians[2], 2, n);
        J.row(0) = g * frame_->J_pose().middleRows(3 * index_, 3);
        J.row(1).setZero();
      }
      if (with_proportions_ && jacobians[3]) {
        Eigen::Map<RowMatrix> J(jacobians[3], 2, frame_->body().calibration_size());
        J.row(0) = g * frame_->J_proportions().middleRows(3 * index_, 3);
        J.row(1).setZero();
      }
    }
    return true;
  }
  Eigen::Matrix<double, 2, 3> J_px;
  const Eigen::Vector2d px = cam.project(p, jacobians ? &J_px : nullptr);
  residuals[0] = w_ * (px.x() - m_.x());
  residuals[1] = w_ * (px.y() - m_.y());
  if (jacobians) {
    const Eigen::Matrix<double, 2, 3> A = w_ * J_px;
    if (jacobians[0]) Eigen::Map<RowMatrix>(jacobians[0], 2, 3) = A;
    if (jacobians[1]) Eigen::Map<RowMatrix>(jacobians[1], 2, 3) = A * frame_->J_phi(index_);
    if (jacobians[2]) {
      const int n = frame_->body().pose_block_size();
      Eigen::Map<RowMatrix>(jacobians[2], 2, n) = A * frame_->J_pose().middleRows(3 * index_, 3);
    }
    if (with_proportions_ && jacobians[3])
      Eigen::Map<RowMatrix>(jacobians[3], 2, frame_->body().calibration_size()) =
          A * frame_->J_proportions().middleRows(3 * index_, 3);
  }
  return true;
}

// ---- PoseReconstructionCost --------------------------------------------------------------

PoseReconstructionCost::PoseReconstructionCost(const gp::PosePrior& prior)
    : prior_(&prior), ws_(prior), r_(prior.pose_dim()), J_r_y_(prior.pose_dim()), J_r_x_(prior.pose_dim(), prior.latent_dim()) {
  set_num_residuals(prior.pose_dim());
  mutable_parameter_block_sizes()->push_back(prior.latent_dim());
  mutable_parameter_block_sizes()->push_back(prior.pose_dim());
}

bool PoseReconstructionCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int d = prior_->latent_dim(), D = prior_->pose_dim();
  if (!all_finite(parameters[0], d) || !all_finite(parameters[1], D)) return false;
  Eigen::Map<const Eigen::VectorXd> x(parameters[0], d), y(parameters[1], D);
  prior_->whitened_residual(x, y, ws_, r_, jacobians && jacobians[0] ? &J_r_x_ : nullptr,
                            jacobians && jacobians[1] ? &J_r_y_ : nullptr);
  Eigen::Map<Eigen::VectorXd>(residuals, D) = r_;
  if (jacobians) {
    if (jacobians[0]) Eigen::Map<RowMatrix>(jacobians[0], D, d) = J_r_x_;
    if (jacobians[1]) {
      Eigen::Map<RowMatrix> J(jacobians[1], D, D);
      J.setZero();
      J.diagonal() = J_r_y_;
    }
  }
  return r_.allFinite();
}

// ---- PosePriorCost -----------------------------------------------------------------------

PosePriorCost::PosePriorCost(const gp::PosePrior& prior)
    : prior_(&prior),
      log_var_min_(std::log(prior.kernel().noise_variance())),
      ws_(prior),
      mean_(prior.pose_dim()),
      J_var_(prior.latent_dim()),
      J_mean_(prior.pose_dim(), prior.latent_dim()) {
  set_num_residuals(prior.pose_dim() + prior.latent_dim() + 1);
  mutable_parameter_block_sizes()->push_back(prior.latent_dim());
  mutable_parameter_block_sizes()->push_back(prior.pose_dim());
}

bool PosePriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int d = prior_->latent_dim(), D = prior_->pose_dim();
  if (!all_finite(parameters[0], d) || !all_finite(parameters[1], D)) return false;
  Eigen::Map<const Eigen::VectorXd> x(parameters[0], d), y(parameters[1], D);
  const bool want = jacobians != nullptr;
  const double var = prior_->predict(x, ws_, mean_, want ? &J_mean_ : nullptr, want ? &J_var_ : nullptr);
  const double sigma = std::sqrt(var);
  const Eigen::VectorXd& W = prior_->scales();
  Eigen::Map<Eigen::VectorXd> r(residuals, D);
  r = W.cwiseProduct(y - mean_) / sigma;
  const double arg = std::max(0.0, D * (std::log(var) - log_var_min_)) + LatentTermCost::kEpsilon;
  const double rho = std::sqrt(arg);
  residuals[D] = rho;
  for (int i = 0; i < d; ++i) residuals[D + 1 + i] = x[i];
  if (!std::isfinite(rho) || !r.allFinite()) return false;
  if (!want) return true;
  if (jacobians[0]) {
    Eigen::Map<RowMatrix> J(jacobians[0], D + d + 1, d);
    // r = W (y - mu) var^-1/2: dr/dx = -W dmu/dx / sigma - r / (2 var) dvar/dx.
    J.topRows(D) = -(W.asDiagonal() * J_mean_) / sigma - (r / (2.0 * var)) * J_var_.transpose();
    J.row(D) = (D / (2.0 * rho * var)) * J_var_.transpose();
    J.bottomRows(d).setIdentity();
  }
  if (jacobians[1]) {
    Eigen::Map<RowMatrix> J(jacobians[1], D + d + 1, D);
    J.setZero();
    J.topRows(D).diagonal() = W / sigma;
  }
  return true;
}

// ---- LatentTermCost ----------------------------------------------------------------------

LatentTermCost::LatentTermCost(const gp::PosePrior& prior)
    : prior_(&prior), log_var_min_(std::log(prior.kernel().noise_variance())), ws_(prior), J_var_(prior.latent_dim()) {
  set_num_residuals(prior.latent_dim() + 1);
  mutable_parameter_block_sizes()->push_back(prior.latent_dim());
}

bool LatentTermCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int d = prior_->latent_dim();
  const double D = prior_->pose_dim();
  if (!all_finite(parameters[0], d)) return false;
  Eigen::Map<const Eigen::VectorXd> x(parameters[0], d);
  const double var = prior_->variance(x, ws_, jacobians && jacobians[0] ? &J_var_ : nullptr);
  const double arg = std::max(0.0, D * (std::log(var) - log_var_min_)) + kEpsilon;
  const double rho = std::sqrt(arg);
  residuals[0] = rho;
  for (int i = 0; i < d; ++i) residuals[1 + i] = x[i];
  if (jacobians && jacobians[0]) {
    Eigen::Map<RowMatrix> J(jacobians[0], d + 1, d);
    J.row(0) = (D / (2.0 * rho * var)) * J_var_.transpose();
    J.bottomRows(d).setIdentity();
  }
  return std::isfinite(rho);
}

// ---- DynamicsWindowCost ------------------------------------------------------------------

DynamicsWindowCost::DynamicsWindowCost(const gp::DynamicsPrior& prior, int window, double lambda, const double* previous)
    : prior_(&prior), T_(window), d_(prior.latent_dim()), lambda_(lambda), previous_(previous) {
  if (window < 1) throw InvalidArgument("dynamics window needs at least one new latent point");
  // C = K_** - K_*^T K^-1 K_* >= I / alpha4, so ln|C| >= T ln(1/alpha4).
  log_det_min_ = T_ * std::log(prior.kernel().noise_variance());
  set_num_residuals(T_ * d_ + 1);
  if (previous_ == nullptr) mutable_parameter_block_sizes()->push_back(d_);
  for (int t = 0; t < T_; ++t) mutable_parameter_block_sizes()->push_back(d_);
}

void DynamicsWindowCost::residuals_at(const Eigen::VectorXd& x0, const Eigen::MatrixXd& X, double* r, Eigen::MatrixXd* J_r_X,
                                      Eigen::MatrixXd* J_ld_X) const {
  Eigen::VectorXd rv;
  const double ld = prior_->window_residuals_and_log_det(x0, X, lambda_, rv, J_r_X, J_ld_X);
  Eigen::Map<Eigen::VectorXd>(r, T_ * d_) = rv;
  // lambda d/2 ln|C| - its minimum, as 1/2 rho^2.
  const double arg = std::max(0.0, 2.0 * (ld - lambda_ * d_ / 2.0 * log_det_min_)) + kEpsilon;
  r[T_ * d_] = std::sqrt(arg);
}

bool DynamicsWindowCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int first = previous_ ? 0 : 1;
  Eigen::VectorXd x0(d_);
  for (int c = 0; c < d_; ++c) x0[c] = previous_ ? previous_[c] : parameters[0][c];
  Eigen::MatrixXd X(T_, d_);
  for (int t = 0; t < T_; ++t)
    for (int c = 0; c < d_; ++c) X(t, c) = parameters[first + t][c];
  if (!x0.allFinite() || !X.allFinite()) return false;
  const bool want = jacobians != nullptr;
  Eigen::MatrixXd J_r_X, J_ld_X;
  try {
    residuals_at(x0, X, residuals, want ? &J_r_X : nullptr, want ? &J_ld_X : nullptr);
  } catch (const Error&) {
    // Far from the training data the conditional covariance loses positive definiteness to
    // rounding (the linear kernel term grows with |x|^2): report the point as infeasible so
    // that the trust-region solver shrinks its step.
    return false;
  }
  const int n = T_ * d_ + 1;
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(residuals[i])) return false;
  if (!want) return true;
  const double rho = residuals[T_ * d_];
  for (int t = 0; t < T_; ++t) {
    double* Jb = jacobians[first + t];
    if (!Jb) continue;
    Eigen::Map<RowMatrix> J(Jb, n, d_);
    J.topRows(T_ * d_) = J_r_X.middleCols(t * d_, d_);
    for (int c = 0; c < d_; ++c) J(T_ * d_, c) = J_ld_X(t, c) / rho;  // d sqrt(2 v) = dv / rho
  }
  if (!previous_ && jacobians[0]) {
    // x_0 is free only in the first window of a sequence: central differences suffice there.
    Eigen::Map<RowMatrix> J(jacobians[0], n, d_);
    std::vector<double> rp(static_cast<size_t>(n)), rm(static_cast<size_t>(n));
    for (int c = 0; c < d_; ++c) {
      const double h = 1e-6 * std::max(1.0, std::abs(x0[c]));
      Eigen::VectorXd xp = x0, xm = x0;
      xp[c] += h;
      xm[c] -= h;
      try {
        residuals_at(xp, X, rp.data(), nullptr, nullptr);
        residuals_at(xm, X, rm.data(), nullptr, nullptr);
      } catch (const Error&) {
        return false;
      }
      for (int i = 0; i < n; ++i) J(i, c) = (rp[static_cast<size_t>(i)] - rm[static_cast<size_t>(i)]) / (2 * h);
    }
  }
  return true;
}

// ---- SecondDifferenceCost ----------------------------------------------------------------

SecondDifferenceCost::SecondDifferenceCost(int size, double sigma) : n_(size), inv_sigma_(1.0 / sigma) {
  set_num_residuals(size);
  for (int i = 0; i < 3; ++i) mutable_parameter_block_sizes()->push_back(size);
}

bool SecondDifferenceCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  for (int i = 0; i < n_; ++i)
    residuals[i] = inv_sigma_ * (parameters[2][i] - 2.0 * parameters[1][i] + parameters[0][i]);
  if (jacobians) {
    static constexpr double kCoefficient[3] = {1.0, -2.0, 1.0};
    for (int b = 0; b < 3; ++b) {
      if (!jacobians[b]) continue;
      Eigen::Map<RowMatrix> J(jacobians[b], n_, n_);
      J.setZero();
      J.diagonal().setConstant(kCoefficient[b] * inv_sigma_);
    }
  }
  return true;
}

// ---- OrientationSmoothness ---------------------------------------------------------------

template <typename T>
bool OrientationSmoothnessFunctor::operator()(const T* phi_a, const T* phi_b, const T* phi_c, T* residual) const {
  using M3 = Eigen::Matrix<T, 3, 3>;
  auto rotation = [](const T* phi, const Eigen::Matrix3d& Q) {
    T m[9];
    ceres::AngleAxisToRotationMatrix(phi, ceres::ColumnMajorAdapter3x3(m));
    M3 R;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) R(r, c) = m[c * 3 + r];
    return M3(R * Q.cast<T>());
  };
  const M3 a = rotation(phi_a, *Q_a), b = rotation(phi_b, *Q_b), c = rotation(phi_c, *Q_c);
  const M3 predicted = hold ? b : M3(b * a.transpose() * b);  // hold, or constant angular velocity
  const M3 e = c * predicted.transpose();
  T m[9];
  for (int cc = 0; cc < 3; ++cc)
    for (int r = 0; r < 3; ++r) m[cc * 3 + r] = e(r, cc);
  T aa[3];
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(static_cast<const T*>(m)), aa);
  for (int i = 0; i < 3; ++i) residual[i] = aa[i] * T(inv_sigma);
  return true;
}

ceres::CostFunction* make_orientation_smoothness(const Eigen::Matrix3d* Q_a, const Eigen::Matrix3d* Q_b,
                                                 const Eigen::Matrix3d* Q_c, double sigma, bool hold) {
  return new ceres::AutoDiffCostFunction<OrientationSmoothnessFunctor, 3, 3, 3, 3>(
      new OrientationSmoothnessFunctor{Q_a, Q_b, Q_c, 1.0 / sigma, hold});
}

}  // namespace priortrack::detail
