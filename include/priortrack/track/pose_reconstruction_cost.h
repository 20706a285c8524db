// priortrack/track/pose_reconstruction_cost.h — the D residuals W (y - mu_Y(x)) / sigma(x) of the GP pose prior wrt [x, y].
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "priortrack/gp/pose_prior.h"

namespace priortrack::costs {

class PoseReconstructionCost final : public ceres::CostFunction {
 public:
  explicit PoseReconstructionCost(const gp::PosePrior& prior);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const gp::PosePrior* prior_;
  mutable gp::PosePrior::Workspace ws_;
  mutable Eigen::VectorXd r_, J_r_y_;
  mutable Eigen::MatrixXd J_r_x_;
};

}  // namespace priortrack::costs
