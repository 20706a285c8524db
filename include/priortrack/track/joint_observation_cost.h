// priortrack/track/joint_observation_cost.h — the 2D joint observation term: 2 residuals sqrt(c) / sigma_e (P(p_k) - m)
// of one observed joint in one view, wrt [z, phi, y|x] (+ the calibration block l).
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "priortrack/body/camera.h"
#include "priortrack/track/body_model.h"

namespace priortrack::costs {

class JointObservationCost final : public ceres::CostFunction {
 public:
  /// `index`: position of the joint in frame->joints(); weight = sqrt(confidence) / sigma_e.
  /// With `with_proportions`, a fourth parameter block holds the log proportions. `camera`: the
  /// view of the measurement (null: the body's camera); it must outlive the cost.
  JointObservationCost(FrameKinematics* frame, int index, Eigen::Vector2d measurement, double weight,
                       bool with_proportions = false, const PinholeCamera* camera = nullptr);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  FrameKinematics* frame_;
  int index_;
  Eigen::Vector2d m_;
  double w_;
  bool with_proportions_;
  const PinholeCamera* camera_;
};

}  // namespace priortrack::costs
