// priortrack info FILE [--asf SKEL] [--json] — what a motion file or a learned model file holds.
//
// A model file (gp/model_file.h envelope: sgplvm, gpdm, bgpdm, pca-motion) gives its type, its
// training data (files, sequence lengths, rate, skeleton) from the model context
// (io/model_context.h), the latent dimension and sizes (N poses, D pose entries), the learned
// hyperparameters and the learning options.
#include <algorithm>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/sgplvm.h"
#include "priortrack/io/model_context.h"
#include "priortrack/pca/motion_pca.h"

namespace priortrack::cli {
namespace {

struct InfoOptions {
  std::string file;
  bool json = false;
  MotionInputOptions input;
};

int count_bones(const Skeleton& s) {
  int n = 0;
  for (const Joint& j : s.joints()) n += j.is_end_site ? 0 : 1;
  return n;
}

const char* source_name(SkeletonSource s) {
  switch (s) {
    case SkeletonSource::Asf: return "asf";
    case SkeletonSource::Bvh: return "bvh";
    default: return "unknown";
  }
}

// A regular file that is not a motion file and starts like a model envelope (the CBOR map's
// first entry is "format": "priortrack-model").
bool is_model_file(const std::string& argument) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(argument, ec)) return false;
  std::string ext = std::filesystem::path(argument).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".amc" || ext == ".bvh" || ext == ".asf") return false;
  std::ifstream in(argument, std::ios::binary);
  std::string head(64, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  return head.find(gp::kModelFormatName) != std::string::npos;
}

void model_info(const InfoOptions& o) {
  const gp::ModelEnvelope env = gp::read_model_file(o.file);
  nlohmann::json j;
  j["file"] = o.file;
  j["model_type"] = env.model_type;
  j["format_version"] = env.format_version;
  j["file_bytes"] = std::filesystem::file_size(o.file);
  j["payload_bytes"] = env.payload.size();
  // The training context is present for models learned from motions (not from a plain matrix).
  if (env.model_type != pca::kPcaModelType && (!env.metadata.layout.empty() || !env.metadata.skeleton.empty())) {
    try {
      const ModelContext c = decode_model_context(env.metadata.layout, env.metadata.skeleton, o.file);
      j["training_files"] = c.training_files;
      j["sequence_lengths"] = c.sequence_lengths;
      j["fps"] = c.fps;
      j["learn_seconds"] = c.learn_seconds;
      j["skeleton"] = {{"name", c.skeleton.name}, {"joints", c.skeleton.num_joints()}, {"dofs", c.skeleton.num_dofs()}};
      if (c.layout) j["pose_layout"] = {{"entries", c.layout->size()}, {"full_entries", c.layout->full_size()}};
      const nlohmann::json extra = nlohmann::json::parse(c.extra_json, nullptr, false);
      if (extra.is_object()) {
        nlohmann::json options;
        for (const char* key : {"param", "latent_dim", "init", "subsample", "iters", "optimizer", "replicate_first", "cycles_only",
                                "active_set", "jumps", "source_fps"})
          if (extra.contains(key)) options[key] = extra[key];
        j["learning"] = options;
      }
    } catch (const Error& e) {
      j["context_error"] = e.what();
    }
  }
  if (env.model_type == pca::kPcaModelType) {
    // The PCA motion model carries its own metadata: its cycles, layout and skeleton.
    const pca::MotionPca m = pca::read_motion_pca(o.file);
    std::vector<std::string> sources;
    for (const pca::MotionVectorInfo& v : m.training_info())
      if (std::find(sources.begin(), sources.end(), v.source) == sources.end()) sources.push_back(v.source);
    j["training_files"] = sources;
    j["N"] = m.training_info().size();
    j["D"] = m.pose_size();
    j["latent_dim"] = m.dims();
    j["samples"] = m.samples();
    j["kind"] = m.kind() == pca::MotionKind::Cyclic ? "cyclic" : "acyclic";
    j["variance_retained"] = m.q_of_d(m.dims());
    j["fps"] = m.frame_time() > 0 ? 1.0 / m.frame_time() : 0.0;
    j["skeleton"] = {{"name", m.skeleton().name}, {"joints", m.skeleton().num_joints()}, {"dofs", m.skeleton().num_dofs()}};
    j["pose_layout"] = {{"entries", m.layout().size()}, {"full_entries", m.layout().full_size()}};
    j["root_statistics"] = m.root_statistics() != "{}" && !m.root_statistics().empty();
  }
  if (env.model_type == "gpdm" || env.model_type == "bgpdm") {
    const gp::Gpdm m = gp::Gpdm::load(o.file);
    j["N"] = m.size();
    j["D"] = m.pose_dim();
    j["latent_dim"] = m.latent_dim();
    j["sequence_lengths"] = m.sequence_lengths();
    j["closed_sequences"] = std::vector<bool>(m.closed_sequences());
    const gp::RbfKernel& b = m.pose_kernel();
    const gp::LinearRbfKernel& k = m.dynamics_kernel();
    j["pose_kernel"] = {{"beta1", b.beta1}, {"beta2", b.beta2}, {"beta3", b.beta3}};
    j["dynamics_kernel"] = {{"alpha1", k.alpha1}, {"alpha2", k.alpha2}, {"alpha3", k.alpha3}, {"alpha4", k.alpha4}};
    j["dynamics_weight"] = m.dynamics_weight();
  } else if (env.model_type == "sgplvm") {
    const gp::Sgplvm m = gp::Sgplvm::load(o.file);
    j["N"] = m.size();
    j["D"] = m.pose_dim();
    j["latent_dim"] = m.latent_dim();
    j["active_set"] = m.active_set().size();
    j["sequence_lengths"] = m.sequence_lengths();
    j["pose_kernel"] = {{"beta1", m.kernel().beta1}, {"beta2", m.kernel().beta2}, {"beta3", m.kernel().beta3}};
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "file:         " << o.file << " (" << j["file_bytes"].get<std::uintmax_t>() << " bytes, format version "
            << env.format_version << ")\n"
            << "model type:   " << env.model_type << "\n";
  if (j.contains("samples"))
    std::cout << "sizes:        N = " << j["N"] << " training motions (" << j["kind"].get<std::string>() << ", M = " << j["samples"]
              << " poses each), D = " << j["D"] << " pose entries, d = " << j["latent_dim"] << " eigen-motions ("
              << 100 * j["variance_retained"].get<double>() << "% of the variance)\n";
  else if (j.contains("N"))
    std::cout << "sizes:        N = " << j["N"] << " training poses, D = " << j["D"] << " pose entries, latent dimension d = "
              << j["latent_dim"] << "\n";
  if (j.contains("sequence_lengths")) std::cout << "sequences:    " << j["sequence_lengths"].dump() << "\n";
  if (j.contains("closed_sequences")) {
    int closed = 0;
    for (const auto& c : j["closed_sequences"]) closed += c.get<bool>() ? 1 : 0;
    std::cout << "closed:       " << closed << " of " << j["closed_sequences"].size() << " sequences loop back to their start\n";
  }
  if (j.contains("training_files")) {
    std::cout << "training data:";
    for (const auto& f : j["training_files"]) std::cout << " " << f.get<std::string>();
    std::cout << "\n";
  }
  if (j.contains("fps")) std::cout << "pose rate:    " << j["fps"] << " Hz\n";
  if (j.contains("skeleton"))
    std::cout << "skeleton:     " << j["skeleton"]["name"].get<std::string>() << " (" << j["skeleton"]["joints"] << " joints, "
              << j["skeleton"]["dofs"] << " dofs)\n";
  if (j.contains("pose_layout"))
    std::cout << "pose layout:  " << j["pose_layout"]["entries"] << " of " << j["pose_layout"]["full_entries"] << " entries\n";
  if (j.contains("pose_kernel")) std::cout << "pose kernel:  " << j["pose_kernel"].dump() << "\n";
  if (j.contains("dynamics_kernel")) std::cout << "dynamics:     " << j["dynamics_kernel"].dump() << ", weight " << j["dynamics_weight"] << "\n";
  if (j.contains("learning")) std::cout << "learning:     " << j["learning"].dump() << ", " << j["learn_seconds"] << " s\n";
}

void run_info(const InfoOptions& o) {
  if (is_model_file(o.file)) {
    model_info(o);
    return;
  }
  const Motion m = o.input.load(o.file);
  const Skeleton& s = m.skeleton;
  const Eigen::Matrix3Xd rest = s.rest_positions();
  const Eigen::Vector3d extent = rest.rowwise().maxCoeff() - rest.rowwise().minCoeff();
  if (o.json) {
    nlohmann::json j;
    j["file"] = o.file;
    j["skeleton"] = s.name;
    j["format"] = source_name(s.source);
    j["bones"] = count_bones(s);
    j["joints"] = s.num_joints();
    j["end_sites"] = s.num_joints() - count_bones(s);
    j["dofs"] = s.num_dofs();
    j["frames"] = m.num_frames();
    j["fps"] = m.fps();
    j["frame_time"] = m.frame_time;
    j["duration"] = m.duration();
    j["length_unit_mm"] = s.source_length_unit_mm;
    j["root"] = s.joint(0).name;
    j["rest_extent_mm"] = {extent.x(), extent.y(), extent.z()};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "file:        " << o.file << "\n"
            << "skeleton:    " << s.name << " (" << source_name(s.source) << ", root " << s.joint(0).name << ")\n"
            << "bones:       " << count_bones(s) << " (+" << s.num_joints() - count_bones(s) << " end sites)\n"
            << "dofs:        " << s.num_dofs() << "\n"
            << "frames:      " << m.num_frames() << "\n"
            << "frame rate:  " << m.fps() << " Hz\n"
            << "duration:    " << m.duration() << " s\n"
            << "length unit: " << s.source_length_unit_mm << " mm\n"
            << "rest extent: " << extent.x() << " x " << extent.y() << " x " << extent.z() << " mm\n";
}

void add_info(CLI::App& app) {
  auto opts = std::make_shared<InfoOptions>();
  auto* sub = app.add_subcommand("info", "Summarise a motion file (skeleton, DOFs, frames, rate) or a model file (type, training data, sizes)");
  sub->add_option("file", opts->file, "motion file (.amc, .bvh, .asf), optionally FILE:START:END, or a model file")->required();
  sub->add_flag("--json", opts->json, "print one JSON object");
  opts->input.add_to(sub);
  sub->callback([opts] { run_info(*opts); });
}

}  // namespace
PRIORTRACK_COMMAND("info", 10, add_info);
}  // namespace priortrack::cli
