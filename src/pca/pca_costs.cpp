#include "pca/pca_costs.h"

#include <cmath>
#include <cstring>

namespace priortrack::pca::detail {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
}

FramePose::FramePose(const MotionPca& model) : model_(&model), cached_(static_cast<size_t>(model.dims() + 1), 0.0) {}

bool FramePose::update(const double* x, double mu, bool need_jacobian) {
  const int d = model_->dims();
  const bool same = have_values_ && cached_[0] == mu && std::memcmp(cached_.data() + 1, x, static_cast<size_t>(d) * sizeof(double)) == 0;
  if (same && (have_jacobian_ || !need_jacobian)) return true;
  if (!std::isfinite(mu)) return false;
  for (int i = 0; i < d; ++i)
    if (!std::isfinite(x[i])) return false;
  cached_[0] = mu;
  std::memcpy(cached_.data() + 1, x, static_cast<size_t>(d) * sizeof(double));
  have_values_ = true;
  have_jacobian_ = need_jacobian;
  model_->components_at(mu, &components_, need_jacobian ? &derivatives_ : nullptr);
  const Eigen::Map<const Eigen::VectorXd> xv(x, d);
  pose_ = components_.col(0) + components_.rightCols(d) * xv;
  if (need_jacobian) {
    dmu_ = derivatives_.col(0) + derivatives_.rightCols(d) * xv;
    dx_ = components_.rightCols(d);
  }
  return pose_.allFinite();
}

namespace {
/// eq. 4.9: d r / d x = (d r / d psi) Theta(mu) into jacobians[0], d r / d mu = (d r / d psi) d psi / d mu into jacobians[1].
template <class M>
void chain_pose(const M& J_psi, const FramePose& pose, double** jacobians, int rows, int d) {
  if (jacobians[0]) Eigen::Map<RowMatrix>(jacobians[0], rows, d).noalias() = J_psi * pose.dpose_dx();
  if (jacobians[1]) Eigen::Map<Eigen::VectorXd>(jacobians[1], rows).noalias() = J_psi * pose.dpose_dmu();
}
}  // namespace

PcaJointObservationCost::PcaJointObservationCost(FramePose* pose, priortrack::costs::FrameKinematics* frame, int index,
                                                 const Eigen::Vector2d& measurement, double weight)
    : pose_(pose), inner_(frame, index, measurement, weight), d_(pose->model().dims()) {
  set_num_residuals(2);
  mutable_parameter_block_sizes()->push_back(d_);
  mutable_parameter_block_sizes()->push_back(1);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(3);
  J_psi_.resize(2, pose->model().pose_size());
}

bool PcaJointObservationCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const bool want_pose = jacobians && (jacobians[0] || jacobians[1]);
  if (!pose_->update(parameters[0], parameters[1][0], want_pose)) return false;
  const double* inner_params[3] = {parameters[2], parameters[3], pose_->pose().data()};
  if (!jacobians) return inner_.Evaluate(inner_params, residuals, nullptr);
  double* inner_jac[3] = {jacobians[2], jacobians[3], want_pose ? J_psi_.data() : nullptr};
  if (!inner_.Evaluate(inner_params, residuals, inner_jac)) return false;
  chain_pose(J_psi_, *pose_, jacobians, 2, d_);
  return true;
}

PcaChainCost::PcaChainCost(FramePose* pose, std::unique_ptr<ceres::CostFunction> inner)
    : pose_(pose), inner_(std::move(inner)), d_(pose->model().dims()) {
  set_num_residuals(inner_->num_residuals());
  mutable_parameter_block_sizes()->push_back(d_);
  mutable_parameter_block_sizes()->push_back(1);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(3);
  J_psi_.resize(inner_->num_residuals(), pose->model().pose_size());
}

bool PcaChainCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const bool want_pose = jacobians && (jacobians[0] || jacobians[1]);
  if (!pose_->update(parameters[0], parameters[1][0], want_pose)) return false;
  const double* inner_params[3] = {parameters[2], parameters[3], pose_->pose().data()};
  if (!jacobians) return inner_->Evaluate(inner_params, residuals, nullptr);
  double* inner_jac[3] = {jacobians[2], jacobians[3], want_pose ? J_psi_.data() : nullptr};
  if (!inner_->Evaluate(inner_params, residuals, inner_jac)) return false;
  chain_pose(J_psi_, *pose_, jacobians, num_residuals(), d_);
  return true;
}

CoefficientCost::CoefficientCost(const Eigen::VectorXd& target, const Eigen::VectorXd& lambda, double sigma)
    : target_(target), scale_((sigma * lambda.array().sqrt()).inverse().matrix()) {
  set_num_residuals(static_cast<int>(target.size()));
  mutable_parameter_block_sizes()->push_back(static_cast<int>(target.size()));
}

bool CoefficientCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Index d = target_.size();
  for (Eigen::Index i = 0; i < d; ++i) residuals[i] = scale_[i] * (parameters[0][i] - target_[i]);
  if (jacobians && jacobians[0]) {
    Eigen::Map<RowMatrix> J(jacobians[0], d, d);
    J.setZero();
    J.diagonal() = scale_;
  }
  return true;
}

}  // namespace priortrack::pca::detail
