// priortrack/track/joint_limit_cost.h — soft joint limits: a one-sided quadratic penalty on the
// entries of one parameter block that leave their range [l_i, u_i] (native angles, radians):
//
//   r_i = (x_i - u_i) / sigma   if x_i > u_i
//         (x_i - l_i) / sigma   if x_i < l_i
//         0                     otherwise
//
// One residual per entry of the block; an entry without limits (infinite bounds) keeps r_i = 0.
// The cost r^2 / 2 is continuously differentiable, so Levenberg-Marquardt sees the limits as a
// stiff wall instead of a box that projects (and shortens) its steps: with Ceres' parameter
// bounds, a step that pushed a pose out of the box lowered the cost by so little that the
// solve stopped on the function tolerance far from the minimum (TrackerOptions::joint_limit_sigma).
#pragma once

#include <ceres/ceres.h>

#include <vector>

namespace priortrack::costs {

class JointLimitCost final : public ceres::CostFunction {
 public:
  /// `lower` and `upper` hold the bounds of each entry of the block (the block's size);
  /// sigma > 0 (radians past the limit that cost one unit).
  JointLimitCost(std::vector<double> lower, std::vector<double> upper, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::vector<double> lower_, upper_;
  double inv_sigma_;
};

struct PosePieces;

/// Adds the limits [lower_i, upper_i] of the pose entries y_i (D each; infinite: none) to
/// `problem`: with sigma > 0 one JointLimitCost per parameter block of y (the joint pieces of
/// `pieces`, or y itself when null), with sigma = 0 Ceres' parameter bounds. Blocks that are not
/// in the problem are left out.
void add_joint_limits(ceres::Problem* problem, const PosePieces* pieces, double* y, const std::vector<double>& lower,
                      const std::vector<double>& upper, double sigma);

}  // namespace priortrack::costs
