// priortrack convert IN OUT [--asf SKEL] — AMC <-> BVH by file extension, keeping every
// joint's world position.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/convert.h"

namespace priortrack::cli {
namespace {

struct ConvertOptions {
  std::string in, out;
  MotionInputOptions input;
};

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void run_convert(const ConvertOptions& o) {
  const std::string in_ext = extension_of(parse_motion_spec(o.in).file.string());
  const std::string out_ext = extension_of(o.out);
  Motion m = o.input.load(o.in);
  const bool onto_asf = out_ext == ".amc" && in_ext == ".bvh" && !o.input.asf.empty();
  std::string why;
  if (out_ext == ".amc" && !onto_asf && !is_asf_compatible(m.skeleton, &why))
    throw InvalidArgument("writing '" + o.out + "' needs an ASF skeleton with the same joint names (" + why +
                          "): pass --asf SKEL.asf");
  if (onto_asf) {
    // BVH -> AMC: the motion goes onto the given ASF skeleton (same joint names).
    const Skeleton target = read_asf(o.input.asf);
    double residual = 0.0;
    m = transfer_to_skeleton(m, target, &residual);
    if (residual > 1e-6)
      std::cerr << "priortrack: warning: the ASF DOFs cannot represent every rotation exactly (largest misfit "
                << residual * 180.0 / std::numbers::pi << " deg)\n";
  }
  save_motion(o.out, m);
  std::cerr << "wrote " << o.out << " (" << m.num_frames() << " frames, " << m.skeleton.num_dofs() << " DOFs)\n";
}

void add_convert(CLI::App& app) {
  auto opts = std::make_shared<ConvertOptions>();
  auto* sub = app.add_subcommand("convert", "Convert between AMC and BVH (by extension), preserving joint positions");
  sub->add_option("in", opts->in, "input motion (.amc or .bvh), optionally FILE:START:END")->required();
  sub->add_option("out", opts->out, "output motion (.bvh or .amc; an .asf is written beside an .amc)")->required();
  opts->input.add_to(sub);
  sub->callback([opts] { run_convert(*opts); });
}

}  // namespace
PRIORTRACK_COMMAND("convert", 20, add_convert);
}  // namespace priortrack::cli
