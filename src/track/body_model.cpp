#include "priortrack/track/body_model.h"

#include <cmath>
#include <cstring>

#include "cost_support.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack::costs {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using detail::all_finite;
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
  // Only the chains of the evaluated joints are decoded (their FK reads nothing else).
  const Skeleton& skeleton = body.layout->skeleton();
  decoded_.assign(static_cast<size_t>(skeleton.num_joints()), 0);
  for (int j : joints_) {
    if (j < 0 || j >= skeleton.num_joints())
      throw InvalidArgument("frame kinematics: joint " + std::to_string(j) + " is not a joint of skeleton '" + skeleton.name + "'");
    for (int a = j; a >= 0 && !decoded_[static_cast<size_t>(a)]; a = skeleton.joint(a).parent) decoded_[static_cast<size_t>(a)] = 1;
  }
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

void FrameKinematics::decode_pose(const double* pose, bool need_jacobian, const double* log_proportions) {
  const int n = body_->pose_block_size();
  const bool with_props = log_proportions != nullptr;
  const PoseLayout& layout = *body_->layout;
  Eigen::Map<const Eigen::VectorXd> p(pose, n);
  if (body_->mean_pose_prior) {
    body_->mean_pose_prior->mean(p, *gp_ws_, y_, need_jacobian ? &J_mean_x_ : nullptr);
  } else {
    y_ = p;
  }
  layout.decode_with_jacobian(y_, body_->template_dofs, &states_, &generators_, &decoded_);
  const int L = layout.size();
  if (with_props) {
    const Skeleton& skeleton = layout.skeleton();
    for (int j = 1; j < skeleton.num_joints(); ++j) {
      if (!decoded_[static_cast<size_t>(j)]) continue;  // off the evaluated chains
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
      if (!decoded_[static_cast<size_t>(j)]) continue;
      const double* d = log_proportions + kNumProportionParams + 3 * i;
      states_[static_cast<size_t>(j)].translation += Eigen::Vector3d(d[0], d[1], d[2]);
      if (need_jacobian)
        for (int a = 0; a < 3; ++a)
          generators_.push_back(JointGenerator{j, L + kNumProportionParams + 3 * static_cast<int>(i) + a, Eigen::Vector3d::Zero(),
                                               Eigen::Vector3d::Unit(a)});
    }
  }
  pose_jacobian_ = need_jacobian;
}

bool FrameKinematics::update(const double* z, const double* phi, const double* pose, bool need_jacobian,
                             const double* log_proportions) {
  const int n = body_->pose_block_size();
  const bool with_props = log_proportions != nullptr;
  const int K = with_props ? body_->calibration_size() : 0;
  // The pose part (decode, proportions) is kept when only the root (z, phi, Q_ref) moves.
  const bool same_pose = have_values_ && have_proportions_ == with_props &&
                         std::memcmp(cached_.data() + 6, pose, static_cast<size_t>(n) * sizeof(double)) == 0 &&
                         (!with_props ||
                          std::memcmp(cached_.data() + 6 + n, log_proportions, static_cast<size_t>(K) * sizeof(double)) == 0);
  const bool same = same_pose && cached_Q_ref_ == *Q_ref_ && std::memcmp(cached_.data(), z, 3 * sizeof(double)) == 0 &&
                    std::memcmp(cached_.data() + 3, phi, 3 * sizeof(double)) == 0;
  if (same && (have_jacobian_ || !need_jacobian)) return P_.allFinite();
  if (!all_finite(z, 3) || !all_finite(phi, 3) || !all_finite(pose, n)) return false;
  if (with_props && !all_finite(log_proportions, K)) return false;
  const bool keep_pose = same_pose && (pose_jacobian_ || !need_jacobian);
  std::memcpy(cached_.data(), z, 3 * sizeof(double));
  std::memcpy(cached_.data() + 3, phi, 3 * sizeof(double));
  std::memcpy(cached_.data() + 6, pose, static_cast<size_t>(n) * sizeof(double));
  if (with_props) std::memcpy(cached_.data() + 6 + n, log_proportions, static_cast<size_t>(K) * sizeof(double));
  cached_Q_ref_ = *Q_ref_;
  have_values_ = false;  // until the new values are computed (an exception leaves no stale cache)
  const int L = body_->layout->size();
  if (!keep_pose) decode_pose(pose, need_jacobian, log_proportions);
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
  have_values_ = true;
  have_jacobian_ = need_jacobian;
  have_proportions_ = with_props;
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

}  // namespace priortrack::costs
