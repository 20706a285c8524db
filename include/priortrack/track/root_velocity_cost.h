// priortrack/track/root_velocity_cost.h — the root-velocity term: a learned coupling of the
// global orientation with the global motion (thesis ch. 8.2 future work), by Ceres autodiff.
//
// A prior learned from a directed motion (a walk, a run: RootVelocityStatistics::directed())
// knows that the root moves along a fixed direction d of its own frame (forward) with a small
// spread. For tracked frame t (parameter block phi_t; o_t = exp(phi_t) Q_t) and the root's
// displacement v per tracked step, a constant:
//
//   u   = o_t^T v / n                             mm per model frame in the root's frame
//                                                 (n = model frames per tracked step)
//   r_0, r_1 = L^-1 [e_1 e_2]^T u                 across the direction of travel, whitened by
//                                                 the training covariance in the plane normal
//                                                 to d (P = [e_1 e_2]^T Sigma [e_1 e_2] + s0^2 I = L L^T)
//   r_2 = min(0, d^T u) / sd_d                    moving backwards
//
// each scaled by sqrt(weight). The tracker takes v from the window's fixed history (the mean
// displacement of the last few final frames), so the term turns the body towards where it has
// been going and never moves the root: with z free, the solve met the term more cheaply by
// sending the root along the line of sight (depth, which one camera hardly sees) than by
// turning the body, and the world error grew by metres. One camera hardly sees a body turning about the vertical while
// its 2D joints stay put (legs together, one arm observed): without this term the constant
// angular-velocity prediction can spin the body by 100 degrees over a second of walk while
// its root goes straight. The term is zero for a body standing still (u = 0), so a walk on a
// treadmill, or with the root's motion removed, is not pushed forward; only the direction
// matters, not the speed, which varies from person to person. The tracker applies it under a
// Cauchy loss (a turn, a sidestep: motions the training walk did not have).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "priortrack/motion/root_velocity.h"

namespace priortrack::costs {

/// The whitening of one prior's statistics, computed once per run.
struct RootVelocityModel {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();     ///< d (unit, root frame)
  Eigen::Matrix<double, 2, 3> across = Eigen::Matrix<double, 2, 3>::Zero();  ///< L^-1 [e_1 e_2]^T
  double inv_sd_along = 0;                                  ///< 1 / sd_d
  /// From the statistics, with s0 (mm per frame) a floor on every standard deviation. Throws
  /// InvalidArgument for statistics that are not directed() or s0 <= 0.
  static RootVelocityModel from(const RootVelocityStatistics& stats, double min_sd);
};

/// The cost of frame t on block [phi_t] (3), 3 residuals, for the root displacement
/// z_t - z_{t-1} = `displacement` (world mm per tracked step, a constant: see below); `Q_t` is
/// read through the pointer at every evaluation and must outlive the cost.
ceres::CostFunction* make_root_velocity_cost(const RootVelocityModel& model, const Eigen::Matrix3d* Q_t,
                                             const Eigen::Vector3d& displacement, double frames_per_step, double weight);

}  // namespace priortrack::costs
