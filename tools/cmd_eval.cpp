// priortrack eval --truth FILE [--asf SKEL] --result RESULT.bvh [--obs OBS.json] [--csv FRAMES.csv] [--json]
// — 3D joint error (mm, root-aligned, common joints), 2D reprojection error (px), angle error (rad).
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/synth.h"
#include "priortrack/track/visualize.h"

namespace priortrack::cli {
namespace {

struct EvalCliOptions {
  std::string truth, result, obs, csv, plot, overlay;
  bool json = false;
  bool no_global_motion = false;
  MotionInputOptions input;
};

void run_eval(const EvalCliOptions& o) {
  Motion truth = o.input.load(o.truth);
  if (o.no_global_motion) truth = remove_global_motion(truth);
  const Motion result = load_motion(o.result, std::nullopt, o.input.bvh());
  std::optional<ObservationSequence> obs;
  EvaluationOptions eo;
  if (!o.obs.empty()) {
    obs = read_observations(o.obs);
    eo.observations = &*obs;
  }
  const Evaluation e = evaluate_motion(truth, result, eo);
  if (!o.csv.empty()) write_file_atomic(o.csv, evaluation_csv(e));
  if (!o.plot.empty()) {
    std::vector<double> per_frame;
    for (const auto& f : e.per_frame) per_frame.push_back(f.mpjpe_mm);
    // Shade the frames without any observation (occlusions).
    std::vector<std::pair<int, int>> shaded;
    if (obs) {
      for (int f = 0; f < obs->num_frames();) {
        int g = f;
        while (g < obs->num_frames() && obs->confidence.row(g).maxCoeff() <= 0) ++g;
        if (g > f) shaded.emplace_back(f, g), f = g;
        else ++f;
      }
    }
    write_series_png(o.plot, per_frame, shaded, "3D joint error per frame (" + std::filesystem::path(o.result).filename().string() + ")", "mm");
  }
  if (!o.overlay.empty()) {
    if (!obs) throw InvalidArgument("--overlay needs --obs (the camera and the 2D points)");
    OverlayOptions ov;
    ov.truth = &truth;
    write_overlay_png(o.overlay, *obs, result, ov);
  }
  if (o.json) {
    std::cout << evaluation_json(e) << "\n";
    return;
  }
  std::cout << "frames:        " << e.frames << "\n"
            << "joints:        " << e.joints.size() << " common keypoints\n"
            << "3D error (mm): mean " << e.mpjpe_mm << ", median " << e.median_mm << ", min " << e.min_mm << ", max " << e.max_mm
            << "\n"
            << "Procrustes:    " << e.procrustes_mm << " mm (per-frame similarity alignment)\n";
  if (e.depth_mm)
    std::cout << "along / across the line of sight (mm): " << *e.depth_mm << " / " << *e.image_plane_mm << "\n";
  if (e.reproj_px) std::cout << "2D error (px): " << *e.reproj_px << "\n";
  if (e.angle_rad) std::cout << "angle error:   " << *e.angle_rad << " rad over " << e.angle_dofs << " DOFs\n";
}

void add_eval(CLI::App& app) {
  auto o = std::make_shared<EvalCliOptions>();
  auto* sub = app.add_subcommand("eval", "Errors of a tracked motion against the truth (mm, px, rad)");
  sub->add_option("--truth", o->truth, "true motion, optionally FILE:START:END")->required();
  sub->add_option("--result", o->result, "tracked motion (BVH)")->required();
  sub->add_option("--obs", o->obs, "observations used (camera, for the 2D error)");
  sub->add_option("--csv", o->csv, "write per-frame errors as CSV");
  sub->add_option("--plot", o->plot, "write a PNG of the 3D error per frame (occlusions shaded when --obs is given)");
  sub->add_option("--overlay", o->overlay, "write a PNG of six frames: observations, truth (green), result (red); needs --obs");
  sub->add_flag("--no-global-motion", o->no_global_motion, "the observations were made with synth --no-global-motion");
  sub->add_flag("--json", o->json, "print JSON (mpjpe_mm, median_mm, max_mm, reproj_px, angle_rad, frames, procrustes_mm, depth_mm, ...)");
  o->input.add_to(sub);
  sub->callback([o] { run_eval(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("eval", 80, add_eval);
}  // namespace priortrack::cli
