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

/// The two metadata strings of a model file.
std::string model_context_layout_json(const ModelContext& context);
std::string model_context_skeleton_json(const ModelContext& context);
/// Rebuilds the context; both strings empty (a plain-matrix model) gives an empty skeleton and
/// no layout. Throws ParseError naming `source`.
ModelContext decode_model_context(const std::string& layout_json, const std::string& skeleton_json, const std::string& source);

}  // namespace priortrack
