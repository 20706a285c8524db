// priortrack/motion/root_velocity.h — how a motion's root moves relative to where it faces.
//
// For every pair of consecutive frames of a motion, u_t = R_t^T (p_t - p_{t-1}): the root's
// displacement (mm per frame) expressed in the root's own frame at t (R_t = world_R_root,
// p_t = world position of the root joint, both from the skeleton's forward kinematics). Its
// mean and covariance over a training set are the root-velocity statistics a learned prior
// carries: for a walk, u points forward in the body with a small spread (people face where they
// walk), for a punch or a dance in place it is near zero. They are invariant to the world frame
// (a rotation of the world rotates R_t and p_t alike), so a prior learned in one world tracks in
// any calibrated frame. The tracker's root-velocity term (track/root_velocity_cost.h) uses them
// to couple the global orientation with the global motion (thesis ch. 8.2: coupling the global
// motion with the pose).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/motion/motion.h"

namespace priortrack {

struct RootVelocityStatistics {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        ///< mm per frame, in the root's frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< (mm per frame)^2
  int samples = 0;                                       ///< frame pairs
  /// True when the motion has a direction of travel: |mean| is at least `ratio` times the
  /// standard deviation along the mean (a walk or a run; not a punch or a dance in place).
  bool directed(double ratio = 2.0) const;
};

/// The statistics of consecutive frames of every motion (all at one frame rate: per frame of
/// that rate). Empty (nullopt) when the root has no translation channels or fewer than 2
/// frame pairs exist. Throws InvalidArgument on non-finite DOFs.
std::optional<RootVelocityStatistics> root_velocity_statistics(const std::vector<Motion>& motions);

/// {"mean": [3], "covariance": [[3], [3], [3]], "samples": n} (model files' "extra").
std::string root_velocity_json(const RootVelocityStatistics& stats);
/// The "root_velocity" member (root_velocity_json) of a model file's "extra" object; nullopt when
/// absent (files learned before it, or without root translation). Throws
/// ParseError naming `source` on a malformed or non-finite object.
std::optional<RootVelocityStatistics> parse_root_velocity(const std::string& extra_json, const std::string& source);

}  // namespace priortrack
