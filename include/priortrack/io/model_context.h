// priortrack/io/model_context.h — what a learned prior model carries about its training data.
//
// A prior is useless without the body it was learned on: tracking uses "the prior's skeleton"
// and sampling writes BVH on it. Model files (gp/model_file.h envelope) therefore carry, in
// their two opaque JSON slots:
//   skeleton slot: io/skeleton_json.h of the (root-canonicalised) training skeleton;
//   layout slot:   {"format": "priortrack-model-context", "version": 1,
//                   "layout": <PoseLayout::to_json_string()>, "template_dofs": [...],
//                   "fps": training pose rate (Hz), "training_files": [...],
//                   "sequence_lengths": [...], "learn_seconds": s, "extra": {...}}
// `template_dofs` fills channels outside the layout (the root) when poses are decoded.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/body/skeleton.h"
#include "priortrack/motion/motion.h"
#include "priortrack/motion/parameterization.h"
#include "priortrack/motion/pose_layout.h"

namespace priortrack {

struct ModelContext {
  Skeleton skeleton;
  std::optional<PoseLayout> layout;   ///< absent for models learned from a plain matrix
  Eigen::VectorXd template_dofs;      ///< skeleton.num_dofs() values (zeros if unknown)
  double fps = 0.0;                   ///< rate of the training poses; 0 unknown
  std::vector<std::string> training_files;
  std::vector<int> sequence_lengths;
  double learn_seconds = 0.0;
  std::string extra_json = "{}";      ///< free-form JSON object (options, labels, ...)
};

/// Training poses of a prior and the context that goes with them.
struct TrainingPoses {
  ModelContext context;   ///< skeleton, layout (mean set), template DOFs, fps, sequence lengths
  Eigen::MatrixXd poses;  ///< reduced pose vectors of all motions, stacked (rows = frames)
};

/// Encodes motions that share one skeleton (same DOF count and joint names as the first) in
/// `parameterization`: the layout drops the entries that never vary over all motions (ch.
/// 5.1.2) and takes the mean of the kept ones (ch. 5.1.1); each motion is one sequence. The
/// context's template is the first frame of the first motion and its fps that motion's rate.
/// Throws InvalidArgument naming the motion that does not fit.
///
/// max_pose_dims > 0: a lower-dimensional pose vector (thesis sec. 7.2.2, its 20D models: "60D
/// were constants"): of the varying rotation entries, only the max_pose_dims of largest training
/// variance stay in the pose vector; the others are dropped at their training mean, so the prior
/// holds them there (translation entries, in mm, are always kept). 0: every varying entry.
TrainingPoses encode_training_motions(const std::vector<Motion>& motions, Parameterization parameterization,
                                      int max_pose_dims = 0);

/// The two metadata strings of a model file.
std::string model_context_layout_json(const ModelContext& context);
std::string model_context_skeleton_json(const ModelContext& context);
/// Rebuilds the context; both strings empty (a plain-matrix model) gives an empty skeleton and
/// no layout. Throws ParseError naming `source`.
ModelContext decode_model_context(const std::string& layout_json, const std::string& skeleton_json, const std::string& source);

}  // namespace priortrack
