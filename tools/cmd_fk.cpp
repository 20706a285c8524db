// priortrack fk FILE [--asf SKEL] --out joints.csv [--joints common|all|coco17|body25|mediapipe33|thesis9]
// — world joint positions in mm, one row per frame.
#include <iomanip>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack::cli {
namespace {

struct FkOptions {
  std::string file, out, joints = "common";
  MotionInputOptions input;
};

void run_fk(const FkOptions& o) {
  const Motion m = o.input.load(o.file);
  std::vector<int> indices;
  std::vector<std::string> names;
  if (o.joints == "all") {
    for (int j = 0; j < m.skeleton.num_joints(); ++j) {
      indices.push_back(j);
      names.push_back(m.skeleton.joint(j).name);
    }
  } else {
    const JointSet& set = joint_set_by_name(o.joints);
    const std::vector<int> mapped = map_keypoints_to_joints(m.skeleton, set);
    for (int i = 0; i < set.size(); ++i) {
      if (mapped[static_cast<size_t>(i)] < 0) continue;
      indices.push_back(mapped[static_cast<size_t>(i)]);
      names.push_back(set.keypoint_names[static_cast<size_t>(i)]);
    }
    if (indices.empty())
      throw InvalidArgument("'" + o.file + "': no joint of skeleton '" + m.skeleton.name + "' maps to the " + set.name + " set");
  }
  const Kinematics fk(m.skeleton);
  FkWorkspace ws;
  Eigen::Matrix3Xd p;
  write_file_atomic(o.out, [&](std::ostream& out) {
    out << "frame,time_s";
    for (const auto& n : names) out << "," << n << "_x," << n << "_y," << n << "_z";
    out << "\n" << std::setprecision(10);
    for (int f = 0; f < m.num_frames(); ++f) {
      fk.positions(m.frames.row(f).transpose(), indices, &ws, &p);
      out << f << "," << f * m.frame_time;
      for (Eigen::Index c = 0; c < p.cols(); ++c) out << "," << p(0, c) << "," << p(1, c) << "," << p(2, c);
      out << "\n";
    }
  });
  std::cerr << "wrote " << o.out << " (" << m.num_frames() << " frames x " << indices.size() << " joints, mm)\n";
}

void add_fk(CLI::App& app) {
  auto opts = std::make_shared<FkOptions>();
  auto* sub = app.add_subcommand("fk", "World joint positions (mm) per frame, as CSV");
  sub->add_option("file", opts->file, "motion file, optionally FILE:START:END")->required();
  sub->add_option("--out", opts->out, "output CSV")->required();
  sub->add_option("--joints", opts->joints, "common (default), all, coco17, body25, mediapipe33 or thesis9");
  opts->input.add_to(sub);
  sub->callback([opts] { run_fk(*opts); });
}

}  // namespace
PRIORTRACK_COMMAND("fk", 30, add_fk);
}  // namespace priortrack::cli
