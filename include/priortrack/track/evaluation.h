// priortrack/track/evaluation.h — tracking errors as in thesis ch. 7.2 (figs. 7.16, 7.22, 7.30):
// the 3D location of the joints (mm), their 2D projections (pixels) and the joint angles
// (radians).
//
// * 3D: per frame, both skeletons' common keypoints (body/joint_sets.h) are taken relative to
//   their pelvis (root-aligned, as for the synthetic sequences of ch. 7.2.1, which have no
//   global motion); the error of a joint is the Euclidean distance. Truth and result may be
//   different skeletons: only keypoints both have are compared.
// * 2D: the result's joints projected with the observation camera against the noise-free
//   projections of the observation file when it has them ("clean"), else against the
//   observed points; only joints both the observations and the result skeleton have.
// * World frame: the same joints without alignment (world_mpjpe_mm), and the pelvis alone.
// * Procrustes: per frame, the result's joints (pelvis included) aligned to the truth's by the
//   similarity (rotation, translation, scale) of least squares (Eigen::umeyama), as PA-MPJPE in
//   the monocular literature: what is left is the articulation, not the body's orientation,
//   position or size.
// * Depth against image plane (with the observations' camera): each root-aligned error vector
//   split into its component along the camera's line of sight through the true joint (depth_mm,
//   mean absolute value) and the rest (image_plane_mm, mean length). One camera sees the second
//   directly and the first only through foreshortening and the prior.
// * Segments: each body segment's length in both skeletons (body/proportions.h).
// * Angles: mean absolute (wrapped) difference of the native rotation channels that both
//   skeletons have under the same DOF name, root excluded; absent when they share none.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "priortrack/motion/motion.h"
#include "priortrack/track/observations.h"

namespace priortrack {

struct FrameError {
  double mpjpe_mm = 0.0;                 ///< mean over the frame's common joints
  double max_mm = 0.0;
  std::optional<double> reproj_px;
  std::optional<double> angle_rad;
};

/// Length of one body segment (body/proportions.h) in the truth's and the result's skeleton.
struct SegmentError {
  std::string name;
  double truth_mm = 0.0, result_mm = 0.0;
};

struct Evaluation {
  double mpjpe_mm = 0.0;   ///< mean over all frames and common joints
  double median_mm = 0.0;  ///< median over all (frame, joint) errors
  double min_mm = 0.0;
  double max_mm = 0.0;
  std::optional<double> reproj_px;
  std::optional<double> angle_rad;
  int frames = 0;
  std::vector<std::string> joints;           ///< common keypoints compared (3D)
  std::vector<double> per_joint_mm;          ///< mean error per joint in `joints`
  std::vector<FrameError> per_frame;
  int angle_dofs = 0;                        ///< DOFs compared for the angle error
  /// World frame (no alignment): mean distance over frames of the common joints and the
  /// pelvis, so depth and global-position errors count; root_mm is the pelvis alone.
  double world_mpjpe_mm = 0.0;
  double root_mm = 0.0;
  double procrustes_mm = 0.0;                ///< mean over frames and joints after a per-frame similarity alignment
  std::optional<double> depth_mm;            ///< mean |error along the line of sight| (needs observations' camera)
  std::optional<double> image_plane_mm;      ///< mean |error across the line of sight|
  std::vector<double> per_joint_depth_mm;    ///< per joint in `joints` (empty without a camera)
  std::vector<SegmentError> segments;        ///< bone-length comparison (proportions)
};

struct EvaluationOptions {
  const ObservationSequence* observations = nullptr;  ///< for the 2D error (camera, points)
  int first_frame = 0;  ///< evaluate frames [first_frame, last_frame) of the result
  int last_frame = -1;  ///< < 0 = to the end
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

/// Compares `result` with `truth` frame by frame (frame i of both). Throws InvalidArgument if
/// the result has more frames than the truth or the skeletons share no keypoint.
Evaluation evaluate_motion(const Motion& truth, const Motion& result, const EvaluationOptions& options = {});

/// Per-frame CSV (frame, mpjpe_mm, max_mm, reproj_px, angle_rad) and JSON with the keys
/// mpjpe_mm, median_mm, min_mm, max_mm, reproj_px, angle_rad, frames, joints, per_joint_mm,
/// world_mpjpe_mm, root_mm, procrustes_mm, depth_mm, image_plane_mm, per_joint_depth_mm (null / empty
/// without a camera), segments ({name: {truth_mm, result_mm, error_mm}}).
std::string evaluation_csv(const Evaluation& e);
std::string evaluation_json(const Evaluation& e);

}  // namespace priortrack
