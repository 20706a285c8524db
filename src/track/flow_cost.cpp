#include "priortrack/track/flow_cost.h"

#include <algorithm>
#include <cmath>

#include "cost_support.h"

namespace priortrack::costs {

using detail::add_volume_row;
using detail::cauchy_psi;
using detail::zero_frame_jacobians;

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
}  // namespace

bool FlowCostOptions::IsValid(std::string* error) const {
  return detail::valid_robust_term(weight, sigma_px, cauchy_scale, "sigma_px", error);
}

FlowCost::FlowCost(FrameKinematics* frame, const PinholeCamera* camera, std::vector<FlowPoint> points,
                   const FlowCostOptions& options)
    : frame_(frame), camera_(camera), points_(std::move(points)), opt_(options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("flow term: " + why);
  const int N = static_cast<int>(points_.size());
  scale_ = N > 0 ? std::sqrt(opt_.weight / N) : 0.0;
  set_num_residuals(std::max(1, 2 * N));
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(frame->body().pose_block_size());
}

bool FlowCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  if (!frame_->update(parameters[0], parameters[1], parameters[2], jacobians != nullptr)) return false;
  const int N = static_cast<int>(points_.size());
  const int R = std::max(1, 2 * N);
  const int n = frame_->body().pose_block_size();
  const int P = 6 + n;
  zero_frame_jacobians(jacobians, R, n);
  if (N == 0) {
    residuals[0] = 0;
    return true;
  }
  frame_->world_frames(&frames_);
  if (jacobians) frame_->joint_twists(&twists_);
  const double inv_sigma = 1.0 / opt_.sigma_px;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_p(3, P);
  Eigen::Matrix<double, 2, Eigen::Dynamic> J_r(2, P);
  for (int i = 0; i < N; ++i) {
    const FlowPoint& fp = points_[static_cast<size_t>(i)];
    const Eigen::Isometry3d& T = frames_[static_cast<size_t>(fp.joint)];
    const Eigen::Vector3d p = T * fp.joint_p_point;
    residuals[2 * i] = residuals[2 * i + 1] = 0.0;
    if (!camera_->in_front(p, 1.0)) continue;  // lost behind the camera: no evidence
    Eigen::Matrix<double, 2, 3> J_pix;
    const Eigen::Vector2d e = camera_->project(p, jacobians ? &J_pix : nullptr) - fp.measurement;
    const double len = e.norm();
    const double s = len * inv_sigma;
    double dpsi = 1.0;
    const double psi = cauchy_psi(s, opt_.cauchy_scale, &dpsi);
    // r = scale psi(s) u; near e = 0, psi(s) / |e| -> 1 / sigma.
    const double ratio = s > 1e-9 ? psi / len : inv_sigma;
    const Eigen::Vector2d r = scale_ * ratio * e;
    residuals[2 * i] = r.x();
    residuals[2 * i + 1] = r.y();
    if (!jacobians) continue;
    Eigen::Matrix2d A = scale_ * ratio * Eigen::Matrix2d::Identity();
    if (s > 1e-9) {
      const Eigen::Vector2d u = e / len;
      A += scale_ * (dpsi * inv_sigma - ratio) * (u * u.transpose());
    }
    // dp = v_j + omega x (p - p_j) = v_j - [p - p_j]_x omega.
    const Eigen::Vector3d lever = p - T.translation();
    const int j = fp.joint;
    Eigen::Matrix3d cross;
    cross << 0, -lever.z(), lever.y(), lever.z(), 0, -lever.x(), -lever.y(), lever.x(), 0;
    J_p.noalias() = twists_.middleRows(6 * j + 3, 3);
    J_p.noalias() -= cross * twists_.middleRows(6 * j, 3);
    J_r.noalias() = (A * J_pix) * J_p;
    if (jacobians[0]) Eigen::Map<RowMatrix>(jacobians[0], R, 3).middleRows(2 * i, 2) = J_r.leftCols(3);
    if (jacobians[1]) Eigen::Map<RowMatrix>(jacobians[1], R, 3).middleRows(2 * i, 2) = J_r.middleCols(3, 3);
    if (jacobians[2]) Eigen::Map<RowMatrix>(jacobians[2], R, n).middleRows(2 * i, 2) = J_r.rightCols(n);
  }
  return true;
}

}  // namespace priortrack::costs
