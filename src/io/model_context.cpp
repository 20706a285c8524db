#include "priortrack/io/model_context.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"
#include "priortrack/io/skeleton_json.h"

namespace priortrack {

std::string model_context_skeleton_json(const ModelContext& c) {
  if (c.skeleton.num_joints() == 0) return "";
  return skeleton_to_json(c.skeleton);
}

std::string model_context_layout_json(const ModelContext& c) {
  nlohmann::json j;
  j["format"] = "priortrack-model-context";
  j["version"] = 1;
  j["layout"] = c.layout ? c.layout->to_json_string() : std::string();
  j["template_dofs"] = std::vector<double>(c.template_dofs.data(), c.template_dofs.data() + c.template_dofs.size());
  j["fps"] = c.fps;
  j["training_files"] = c.training_files;
  j["sequence_lengths"] = c.sequence_lengths;
  j["learn_seconds"] = c.learn_seconds;
  j["extra"] = nlohmann::json::parse(c.extra_json.empty() ? "{}" : c.extra_json);
  return j.dump();
}

ModelContext decode_model_context(const std::string& layout_json, const std::string& skeleton_json, const std::string& source) {
  ModelContext c;
  if (!skeleton_json.empty()) c.skeleton = skeleton_from_json(skeleton_json, source + " (skeleton)");
  if (layout_json.empty()) return c;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(layout_json);
  } catch (const nlohmann::json::exception& e) {
    throw json_parse_error(layout_json, source, e, "a model context JSON document");
  }
  if (j.value("format", std::string()) != "priortrack-model-context")
    throw ParseError(source, 0, "a priortrack-model-context document", priortrack::quoted(j.value("format", std::string())));
  try {
    const std::string layout = j.value("layout", std::string());
    if (!layout.empty()) {
      if (c.skeleton.num_joints() == 0) throw ParseError(source, 0, "a skeleton for the pose layout", "none");
      c.layout = PoseLayout::from_json_string(layout, c.skeleton, source + " (layout)");
    }
    const auto t = j.value("template_dofs", std::vector<double>());
    c.template_dofs = Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
    if (c.skeleton.num_joints() > 0 && c.template_dofs.size() != c.skeleton.num_dofs())
      throw ParseError(source, 0, std::to_string(c.skeleton.num_dofs()) + " template DOF values",
                       std::to_string(c.template_dofs.size()));
    c.fps = j.value("fps", 0.0);
    c.training_files = j.value("training_files", std::vector<std::string>());
    c.sequence_lengths = j.value("sequence_lengths", std::vector<int>());
    c.learn_seconds = j.value("learn_seconds", 0.0);
    c.extra_json = j.contains("extra") ? j["extra"].dump() : "{}";
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(source, 0, "a valid model context", e.what());
  }
  return c;
}

TrainingPoses encode_training_motions(const std::vector<Motion>& motions, Parameterization parameterization,
                                      int max_pose_dims) {
  if (max_pose_dims < 0)
    throw InvalidArgument("training motions: the pose vector's size limit must be >= 0 (0: every varying entry), found " +
                          std::to_string(max_pose_dims));
  if (motions.empty()) throw InvalidArgument("training motions: expected at least one motion, found none");
  const Skeleton& skeleton = motions.front().skeleton;
  const auto label = [](const Motion& m, size_t i) {
    return m.source.empty() ? "training motion " + std::to_string(i) : m.source;
  };
  for (size_t i = 0; i < motions.size(); ++i) {
    const Motion& m = motions[i];
    std::string difference;
    if (!skeleton.same_structure(m.skeleton, &difference))
      throw InvalidArgument(label(m, i) + ": expected the skeleton of " + label(motions.front(), 0) + " (" +
                            std::to_string(skeleton.num_joints()) + " joints, " + std::to_string(skeleton.num_dofs()) +
                            " DOFs), found " + std::to_string(m.skeleton.num_joints()) + " joints, " +
                            std::to_string(m.skeleton.num_dofs()) + " DOFs (" + difference +
                            "): transfer it first (io/convert.h)");
    if (m.num_frames() < 1) throw InvalidArgument(label(m, i) + ": expected at least one frame, found none");
  }
  PoseLayoutOptions options;
  options.parameterization = parameterization;
  PoseLayout layout(skeleton, options);
  std::vector<Eigen::MatrixXd> blocks;
  std::vector<int> lengths;
  Eigen::Index total = 0;
  for (const Motion& m : motions) {
    blocks.push_back(layout.encode_full(m));
    total += blocks.back().rows();
    lengths.push_back(m.num_frames());
  }
  Eigen::MatrixXd full(total, layout.full_size());
  Eigen::Index row = 0;
  for (const Eigen::MatrixXd& b : blocks) {
    full.middleRows(row, b.rows()) = b;
    row += b.rows();
  }
  layout.fit(full);
  if (max_pose_dims > 0 && layout.size() > max_pose_dims) {
    // Rank the kept rotation entries by their training variance; drop the smallest at their mean.
    const Eigen::MatrixXd kept = layout.reduce_rows(full);
    const Eigen::RowVectorXd mean = kept.colwise().mean();
    const Eigen::RowVectorXd variance = (kept.rowwise() - mean).colwise().squaredNorm() / static_cast<double>(kept.rows());
    std::vector<int> rotations;
    for (int i = 0; i < layout.size(); ++i)
      if (layout.entry(i).kind == EntryKind::Rotation) rotations.push_back(i);
    std::stable_sort(rotations.begin(), rotations.end(), [&](int a, int b) { return variance(a) > variance(b); });
    const int translations = layout.size() - static_cast<int>(rotations.size());
    const size_t keep = static_cast<size_t>(std::max(0, max_pose_dims - translations));
    std::vector<std::pair<int, double>> dropped;  // (full index, value)
    for (size_t r = keep; r < rotations.size(); ++r)
      dropped.emplace_back(layout.kept()[static_cast<size_t>(rotations[r])], mean(rotations[r]));
    for (const auto& [full_index, value] : dropped) layout.drop(full_index, value);
    layout.set_mean(layout.reduce_rows(full).colwise().mean().transpose());
  }
  TrainingPoses out;
  out.poses = layout.reduce_rows(full);
  out.context.skeleton = skeleton;
  out.context.layout = std::move(layout);
  out.context.template_dofs = motions.front().frame(0);
  out.context.fps = motions.front().fps();
  out.context.sequence_lengths = std::move(lengths);
  for (const Motion& m : motions)
    if (!m.source.empty()) out.context.training_files.push_back(m.source);
  return out;
}

}  // namespace priortrack
