// priortrack info FILE [--asf SKEL] [--json] — what a motion file holds.
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "command_registry.h"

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

void run_info(const InfoOptions& o) {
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
  auto* sub = app.add_subcommand("info", "Summarise a motion file (skeleton, DOFs, frames, rate)");
  sub->add_option("file", opts->file, "motion file (.amc, .bvh, .asf), optionally FILE:START:END")->required();
  sub->add_flag("--json", opts->json, "print one JSON object");
  opts->input.add_to(sub);
  sub->callback([opts] { run_info(*opts); });
}

}  // namespace
PRIORTRACK_COMMAND("info", 10, add_info);
}  // namespace priortrack::cli
