// priortrack/track/pose_prior_cost.h — L(x, y) of eq. 5.11 (the GP pose prior of the tracker) as one block
// wrt [x, y]: W (y - mu_Y(x)) / sigma(x), then LatentTermCost's residuals.
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "priortrack/gp/pose_prior.h"

namespace priortrack::costs {

/// L(x, y) of eq. 5.11 as one block: the D whitened residuals W (y - mu_Y(x)) / sigma(x), then
/// the d + 1 residuals of LatentTermCost, from one kernel evaluation (PosePrior::predict).
class PosePriorCost final : public ceres::CostFunction {
 public:
  explicit PosePriorCost(const gp::PosePrior& prior);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const gp::PosePrior* prior_;
  double log_var_min_;
  mutable gp::PosePrior::Workspace ws_;
  mutable Eigen::VectorXd mean_, J_var_;
  mutable Eigen::MatrixXd J_mean_;
};

}  // namespace priortrack::costs
