// priortrack/motion/root_statistics.h — how a motion's root moves, leans and turns, in its own frame.
//
// Three vectors per frame t of a motion, all expressed in the root's own frame (R_t =
// world_R_root and p_t = world position of the root joint, from the skeleton's forward
// kinematics):
//   velocity  u_t = R_t^T (p_t - p_{t-1})   mm per frame (pairs of consecutive frames)
//   up        g_t = R_t^T up                the world's up axis (unit), seen from the root
//   turn      w_t = log(R_{t-1}^T R_t)      rad per frame: the root's angular velocity
// Their mean and covariance over a training set are statistics a learned prior carries: for a
// walk, u points forward in the body with a small spread (people face where they walk) and g
// stays within a few degrees of the pelvis's own vertical (people walk upright); for a punch
// or a dance in place u is near zero; a straight walk barely turns (w near zero). The velocity
// and turn statistics are invariant to the world frame (a rotation of the world rotates R_t and
// p_t alike); the up statistics need the tracking world's up axis. The tracker's root terms
// (track/root_direction_cost.h) use them to couple the global orientation with the global
// motion, with gravity and with its own rate of turn (thesis ch. 8.2).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "priortrack/motion/motion.h"

namespace priortrack {

/// Mean and covariance of a vector expressed in the root's frame.
struct RootFrameStatistics {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  int samples = 0;
  /// True when the vector has a direction: |mean| is at least `ratio` times the standard
  /// deviation along the mean (the velocity of a walk or a run, not of a punch; any up).
  bool directed(double ratio = 2.0) const;
};

/// The velocity statistics of consecutive frames of every motion (all at one frame rate: per
/// frame of that rate). Empty (nullopt) when the root has no translation channels or fewer than
/// 2 frame pairs exist. Throws InvalidArgument on non-finite DOFs.
std::optional<RootFrameStatistics> root_velocity_statistics(const std::vector<Motion>& motions);
/// The up statistics of every frame, `up` the motions' world up axis (need not be unit; not
/// zero). Empty with fewer than 2 frames. Throws InvalidArgument on non-finite DOFs or up = 0.
std::optional<RootFrameStatistics> root_up_statistics(const std::vector<Motion>& motions, const Eigen::Vector3d& up);

/// The turn statistics of consecutive frames (rad per frame). Empty with fewer than 2 pairs.
/// Throws InvalidArgument on non-finite DOFs.
std::optional<RootFrameStatistics> root_turn_statistics(const std::vector<Motion>& motions);

/// {"mean": [3], "covariance": [[3], [3], [3]], "samples": n} (model files' "extra").
std::string root_statistics_json(const RootFrameStatistics& stats);
/// The model-file members of a training set: ("root_velocity", json), ("root_up", json) and
/// ("root_turn", json), each when its statistics exist (`up`: the motions' world up axis).
std::vector<std::pair<std::string, std::string>> root_statistics_members(const std::vector<Motion>& motions,
                                                                         const Eigen::Vector3d& up);
/// The member `key` ("root_velocity", "root_up", "root_turn"; root_statistics_json) of a model file's
/// "extra" object; nullopt when absent (files learned before it, or without root translation).
/// Throws ParseError naming `source` on a malformed or non-finite object.
std::optional<RootFrameStatistics> parse_root_statistics(const std::string& extra_json, const std::string& key,
                                                         const std::string& source);

}  // namespace priortrack
