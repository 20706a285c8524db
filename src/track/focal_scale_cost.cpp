#include "priortrack/track/focal_scale_cost.h"

#include <cmath>

#include "priortrack/core/error.h"

namespace priortrack::costs {

FocalScaleCost::FocalScaleCost(std::unique_ptr<ceres::CostFunction> inner, double weight, Eigen::Vector2d principal,
                               Eigen::Vector2d measurement)
    : inner_(std::move(inner)), offset_(weight * (principal - measurement)) {
  if (!inner_ || inner_->num_residuals() != 2)
    throw InvalidArgument("focal scale cost: the wrapped cost must have 2 residuals (a keypoint's pixel residual)");
  set_num_residuals(2);
  *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
  mutable_parameter_block_sizes()->push_back(1);
}

bool FocalScaleCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const size_t n = inner_->parameter_block_sizes().size();
  const double log_a = parameters[n][0];
  if (!std::isfinite(log_a)) return false;
  const double a = std::exp(log_a);
  double r0[2];
  if (!inner_->Evaluate(parameters, r0, jacobians)) return false;
  for (int i = 0; i < 2; ++i) residuals[i] = a * r0[i] + (1.0 - a) * offset_[i];
  if (!jacobians) return true;
  for (size_t b = 0; b < n; ++b) {
    if (!jacobians[b]) continue;
    const int size = inner_->parameter_block_sizes()[b];
    for (int k = 0; k < 2 * size; ++k) jacobians[b][k] *= a;
  }
  if (jacobians[n])
    for (int i = 0; i < 2; ++i) jacobians[n][i] = a * (r0[i] - offset_[i]);
  return true;
}

}  // namespace priortrack::costs
