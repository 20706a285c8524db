#include "priortrack/track/joint_observation_cost.h"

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
  // The kinematic Jacobian is needed only for the pose and calibration blocks (z and phi come
  // from the positions): a constant pose block (the initialisation's global fits) skips it.
  const bool need_kinematic_jacobian = jacobians && (jacobians[2] || (with_proportions_ && jacobians[3]));
  if (!frame_->update(parameters[0], parameters[1], parameters[2], need_kinematic_jacobian,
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

}  // namespace priortrack::costs
