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
/// The up vector given the pose: a training pelvis sways within each cycle (a walk rolls and
/// pitches it with the legs), so its lean is better predicted from the pose than by one mean.
/// g_t ~ N(mean + gain (y_t - pose_mean), residual_covariance), y_t the pose vector of frame t
/// (the prior's layout); gain from a principal-component regression on the first few principal
/// components of the training poses (noise in the other directions does not enter).
struct RootUpGivenPose {
  Eigen::VectorXd pose_mean;                                     ///< D
  Eigen::MatrixXd gain = Eigen::MatrixXd::Zero(3, 0);            ///< 3 x D
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();                ///< at the mean pose
  Eigen::Matrix3d residual_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of g over the training frames (the one-mean spread)
  int samples = 0;
  int components = 0;  ///< principal components regressed on
  /// The statistics of g at pose y (size D; InvalidArgument otherwise). The pose's shift of the
  /// mean, gain (y - pose_mean), is shortened to at most `max_sd` training standard deviations
  /// (Mahalanobis in `covariance`, floored at 0.01; max_sd <= 0: not at all): a pose outside the
  /// training set, or a poor estimate of it, must not predict a lean the training pelvis never
  /// had. Measured (docs/results/generalise.md, video.md): 2 changes the synthetic walks by at
  /// most 0.6 mm and keeps real monocular phone views (pitched cameras, poorly seen poses) from
  /// the leans an unbounded shift predicted.
  RootFrameStatistics at(const Eigen::VectorXd& y, double max_sd = 2.0) const;
};
/// From the motions and their poses (row t of `poses`: frame t of the motions in order, in the
/// prior's layout), `components` (>= 1) principal components at most. Empty when the
/// rows do not match the frames, with fewer than components + 3 frames, or constant poses.
std::optional<RootUpGivenPose> root_up_given_pose(const std::vector<Motion>& motions, const Eigen::MatrixXd& poses,
                                                  const Eigen::Vector3d& up, int components = 6);
/// {"pose_mean": [D], "gain": [[D] x 3], "mean": [3], "residual_covariance": [[3] x 3],
///  "covariance": [[3] x 3], "samples": n, "components": k}.
std::string root_up_given_pose_json(const RootUpGivenPose& model);
/// The member "root_up_given_pose" of a model file's "extra"; nullopt when absent. Throws
/// ParseError naming `source` when malformed, non-finite, or of another pose size than `pose_dim`.
std::optional<RootUpGivenPose> parse_root_up_given_pose(const std::string& extra_json, int pose_dim, const std::string& source);

/// The model-file members of a training set: ("root_velocity", json), ("root_up", json) and
/// ("root_turn", json), each when its statistics exist (`up`: the motions' world up axis).
std::vector<std::pair<std::string, std::string>> root_statistics_members(const std::vector<Motion>& motions,
                                                                         const Eigen::Vector3d& up);
/// The same and, with the motions' poses in the prior's layout (see root_up_given_pose),
/// ("root_up_given_pose", json).
std::vector<std::pair<std::string, std::string>> root_statistics_members(const std::vector<Motion>& motions,
                                                                         const Eigen::Vector3d& up, const Eigen::MatrixXd& poses);
/// The member `key` ("root_velocity", "root_up", "root_turn"; root_statistics_json) of a model file's
/// "extra" object; nullopt when absent (files learned before it, or without root translation).
/// Throws ParseError naming `source` on a malformed or non-finite object.
std::optional<RootFrameStatistics> parse_root_statistics(const std::string& extra_json, const std::string& key,
                                                         const std::string& source);

}  // namespace priortrack
