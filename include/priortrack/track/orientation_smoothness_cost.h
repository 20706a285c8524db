// priortrack/track/orientation_smoothness_cost.h — the global orientation's smoothness (constant angular velocity, or
// hold) over three frames wrt [phi_a, phi_b, phi_c], by Ceres autodiff.
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

namespace priortrack::costs {

/// log(o_c (o_b o_a^T o_b)^T) / sigma with o_k = exp(phi_k) Q_k (constant angular velocity);
/// with hold = true, log(o_c o_b^T) / sigma (no rotation expected: used for frames without
/// observations, where extrapolating the last angular velocity would spin the body).
struct OrientationSmoothnessFunctor {
  const Eigen::Matrix3d* Q_a;
  const Eigen::Matrix3d* Q_b;
  const Eigen::Matrix3d* Q_c;
  double inv_sigma;
  bool hold = false;
  template <typename T>
  bool operator()(const T* phi_a, const T* phi_b, const T* phi_c, T* residual) const;
};
ceres::CostFunction* make_orientation_smoothness(const Eigen::Matrix3d* Q_a, const Eigen::Matrix3d* Q_b,
                                                 const Eigen::Matrix3d* Q_c, double sigma, bool hold = false);

}  // namespace priortrack::costs
