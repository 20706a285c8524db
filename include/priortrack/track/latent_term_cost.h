// priortrack/track/latent_term_cost.h — D/2 ln sigma^2(x) + |x|^2 / 2 of the GP pose prior (eq. 5.11) as d + 1
// residuals wrt [x] (the MeanPose mode's prior, y = mu_Y(x)).
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "priortrack/gp/pose_prior.h"

namespace priortrack::costs {

class PosePrediction;

/// D/2 ln sigma^2(x) + |x|^2 / 2 as residuals (see header of tracker.h); `weight` scales the
/// variance part (1 for eq. 5.11).
class LatentTermCost final : public ceres::CostFunction {
 public:
  explicit LatentTermCost(const gp::PosePrior& prior);
  /// Reads sigma^2(x) from a frame's shared prediction (track/pose_pieces.h) instead of its own.
  explicit LatentTermCost(PosePrediction* shared);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  static constexpr double kEpsilon = 1e-8;

 private:
  const gp::PosePrior* prior_;
  double log_var_min_;
  mutable gp::PosePrior::Workspace ws_;
  mutable Eigen::VectorXd J_var_;
  PosePrediction* shared_ = nullptr;
};

}  // namespace priortrack::costs
