// priortrack concat A B [C ...] --out OUT.bvh [--asf SKEL] — one motion from several of the
// same skeleton family, each continuing where the previous ended (motion/concatenate.h), e.g.
// a walk, a jog and a jump for `track --prior WALK --prior RUN --prior JUMP`. Inputs accept
// FILE:START:END (e.g. to skip the T-pose frame of the iClone files).
#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/body/camera.h"
#include "priortrack/io/convert.h"
#include "priortrack/motion/concatenate.h"

namespace priortrack::cli {
namespace {

struct ConcatOptions {
  std::vector<std::string> inputs;
  std::string out;
  MotionInputOptions input;
};

void run_concat(const ConcatOptions& o) {
  std::vector<Motion> parts;
  for (const std::string& in : o.inputs) {
    Motion m = canonicalize_root(o.input.load(in));
    if (!parts.empty() && !m.skeleton.same_structure(parts[0].skeleton)) m = transfer_to_skeleton(m, parts[0].skeleton);
    parts.push_back(std::move(m));
  }
  const Eigen::VectorXd first = parts[0].frame(0);
  const Eigen::Vector3d up = estimate_up_axis(parts[0].skeleton, &first);
  const Motion out = concatenate_motions(parts, up);
  save_motion(o.out, out);
  progress("wrote " + o.out + " (" + std::to_string(out.num_frames()) + " frames from " + std::to_string(parts.size()) +
           " motions)");
}

void add_concat(CLI::App& app) {
  auto o = std::make_shared<ConcatOptions>();
  auto* sub = app.add_subcommand("concat", "Join motions of one skeleton, each continuing where the previous ended");
  sub->add_option("inputs", o->inputs, "motion files (FILE:START:END accepted), in order")->required()->expected(2, -1);
  sub->add_option("--out", o->out, "output motion (.bvh)")->required();
  o->input.add_to(sub);
  sub->callback([o] { run_concat(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("concat", 25, add_concat);
}  // namespace priortrack::cli
