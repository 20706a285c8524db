#include "priortrack/track/joint_limit_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "priortrack/core/error.h"
#include "priortrack/track/pose_pieces.h"

namespace priortrack::costs {

JointLimitCost::JointLimitCost(std::vector<double> lower, std::vector<double> upper, double sigma)
    : lower_(std::move(lower)), upper_(std::move(upper)), inv_sigma_(1.0 / sigma) {
  if (lower_.empty() || lower_.size() != upper_.size())
    throw InvalidArgument("JointLimitCost: expected as many lower as upper bounds (at least one), found " +
                          std::to_string(lower_.size()) + " and " + std::to_string(upper_.size()));
  if (!(sigma > 0) || !std::isfinite(sigma)) throw InvalidArgument("JointLimitCost: sigma must be positive and finite");
  for (size_t i = 0; i < lower_.size(); ++i)
    if (std::isnan(lower_[i]) || std::isnan(upper_[i]) || lower_[i] > upper_[i])
      throw InvalidArgument("JointLimitCost: entry " + std::to_string(i) + " has no valid range");
  set_num_residuals(static_cast<int>(lower_.size()));
  mutable_parameter_block_sizes()->push_back(static_cast<int>(lower_.size()));
}

bool JointLimitCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const size_t n = lower_.size();
  const double* x = parameters[0];
  if (jacobians && jacobians[0]) std::fill(jacobians[0], jacobians[0] + n * n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    double r = 0.0, d = 0.0;
    if (x[i] > upper_[i]) r = (x[i] - upper_[i]) * inv_sigma_, d = inv_sigma_;
    else if (x[i] < lower_[i]) r = (x[i] - lower_[i]) * inv_sigma_, d = inv_sigma_;
    residuals[i] = r;
    if (jacobians && jacobians[0]) jacobians[0][i * n + i] = d;
  }
  return std::all_of(residuals, residuals + n, [](double r) { return std::isfinite(r); });
}

void add_joint_limits(ceres::Problem* problem, const PosePieces* pieces, double* y, const std::vector<double>& lower,
                      const std::vector<double>& upper, double sigma) {
  if (lower.size() != upper.size()) throw InvalidArgument("add_joint_limits: expected as many lower as upper bounds");
  std::map<double*, std::pair<std::vector<double>, std::vector<double>>> walls;
  for (size_t i = 0; i < lower.size(); ++i) {
    const double lo = lower[i], hi = upper[i];
    if (!std::isfinite(lo) && !std::isfinite(hi)) continue;
    const auto [block, index] = piece_entry(pieces, y, static_cast<int>(i));
    if (!problem->HasParameterBlock(block)) continue;
    if (!(sigma > 0)) {
      if (std::isfinite(lo)) problem->SetParameterLowerBound(block, index, lo);
      if (std::isfinite(hi)) problem->SetParameterUpperBound(block, index, hi);
      continue;
    }
    auto& [l, u] = walls[block];
    if (l.empty()) {
      const auto n = static_cast<size_t>(problem->ParameterBlockSize(block));
      l.assign(n, -std::numeric_limits<double>::infinity());
      u.assign(n, std::numeric_limits<double>::infinity());
    }
    l[static_cast<size_t>(index)] = lo;
    u[static_cast<size_t>(index)] = hi;
  }
  for (auto& [block, bounds] : walls)
    problem->AddResidualBlock(new JointLimitCost(std::move(bounds.first), std::move(bounds.second), sigma), nullptr, block);
}

}  // namespace priortrack::costs
