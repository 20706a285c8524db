// priortrack/track/root_direction_cost.h — the root terms: learned couplings of the global
// orientation with the global motion, with gravity and with its own rate of turn (thesis ch.
// 8.2 future work), by Ceres autodiff. The direction terms (velocity, up) are below; the turn
// term is make_root_turn_cost at the end.
//
// A prior learned from motions knows how a world vector looks from the root's own frame
// (motion/root_statistics.h): the root's velocity (for a walk or a run: forward, with a small
// spread) and the world's up axis (within a few degrees of the pelvis's vertical: people walk
// upright). For tracked frame t (parameter block phi_t; o_t = exp(phi_t) Q_t) and a world
// vector v, a constant:
//
//   u   = o_t^T v / n                             v in the root's frame (n: a unit: model frames
//                                                 per tracked step for a displacement, 1 for up)
//   r_0, r_1 = L^-1 [e_1 e_2]^T u                 across the mean direction d, whitened by the
//                                                 training covariance in the plane normal to d
//                                                 (P = [e_1 e_2]^T Sigma [e_1 e_2] + s0^2 I = L L^T)
//   r_2 = min(0, d^T u) / sd_d                    pointing backwards (walking backwards; upside down)
//
// each scaled by sqrt(weight). The across residuals are zero for u along d at any length, so
// only the direction matters: the velocity term does not push a body standing still (u = 0: a
// treadmill walk, or one with the root's motion removed) and does not care about the speed,
// which varies from person to person.
//
// Velocity: the tracker takes v from the window's fixed history (the mean displacement of the
// last few final frames), so the term turns the body towards where it has been going and never
// moves the root: with z free, the solve met the term more cheaply by sending the root along
// the line of sight (depth, which one camera hardly sees) than by turning the body, and the
// world error grew by metres. One camera hardly sees a body turning about the vertical while
// its 2D joints stay put (legs together, one arm observed).
// Up: v is the tracking world's up axis; one camera hardly sees the whole body pitching
// towards it or away either (a 30-degree lean was measured at the start of a left-out walk).
// The tracker applies the velocity term under a Cauchy loss (a turn, a sidestep: what the
// training walk did not have) and the up term as it is (track/tracker.h says why).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "priortrack/motion/root_statistics.h"

namespace priortrack::costs {

/// The whitening of one prior's statistics, computed once per run.
struct RootDirectionModel {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();     ///< d (unit, root frame)
  Eigen::Matrix<double, 2, 3> across = Eigen::Matrix<double, 2, 3>::Zero();  ///< L^-1 [e_1 e_2]^T
  double inv_sd_along = 0;                                  ///< 1 / sd_d
  /// From the statistics, with s0 (units of the vector) a floor on every standard deviation.
  /// Throws InvalidArgument for statistics that are not directed() or s0 <= 0.
  static RootDirectionModel from(const RootFrameStatistics& stats, double min_sd);
  /// The up term's model at `pose` (the prior's pose regression, motion/root_statistics.h):
  /// from(regression.at(pose)) when the pose is finite, of the regression's size, and the
  /// prediction is directed(); else `one_mean` (the training's one-mean model). Both trackers
  /// use it, once per frame and window.
  static RootDirectionModel at_pose(const RootDirectionModel& one_mean, const RootUpGivenPose& regression,
                                    const Eigen::VectorXd& pose, double min_sd);
};

/// The cost of frame t on block [phi_t] (3), 3 residuals, for the world vector `v` (a
/// constant) divided by `unit`; `Q_t` is read through the pointer at every evaluation and must
/// outlive the cost.
ceres::CostFunction* make_root_direction_cost(const RootDirectionModel& model, const Eigen::Matrix3d* Q_t,
                                              const Eigen::Vector3d& v, double unit, double weight);

/// The whitening of the turn statistics, computed once per run: Sigma + s0^2 I = L L^T.
struct RootTurnModel {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();       ///< rad per model frame, root frame
  Eigen::Matrix3d inv_L = Eigen::Matrix3d::Identity();  ///< L^-1
  /// Throws InvalidArgument for s0 <= 0 or statistics whose covariance is not positive.
  static RootTurnModel from(const RootFrameStatistics& stats, double min_sd);
};

/// The turn term of frames (t - 1, t) on blocks [phi_{t-1}, phi_t] (3 each), 3 residuals:
///   r = sqrt(weight) L^-1 (log(o_{t-1}^T o_t) / n - mean)
/// with n model frames per tracked step. A constant angular velocity costs nothing in the
/// orientation's smoothness term; this one holds the rate itself near the training motion's
/// (a straight walk barely turns; the tracker puts it under a Cauchy loss, track/tracker.h).
/// `Q_prev`, `Q_t` are read at every evaluation and must outlive the cost. Throws
/// InvalidArgument for n <= 0 or a negative weight.
ceres::CostFunction* make_root_turn_cost(const RootTurnModel& model, const Eigen::Matrix3d* Q_prev, const Eigen::Matrix3d* Q_t,
                                         double unit, double weight);

}  // namespace priortrack::costs
