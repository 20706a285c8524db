// priortrack synth --mocap FILE [--asf SKEL] [--camera CAM.json | --auto-camera] [--joints all|thesis9|KEYPOINT,...]
//   [--noise-px s] [--drop-prob p] [--occlude START:END[:JOINTS]]... [--no-global-motion] [--seed s]
//   --out OBS.json — synthetic 2D joint tracks from mocap (thesis ch. 7.2.1).
#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/track/synth.h"

namespace priortrack::cli {
namespace {

struct SynthCliOptions {
  std::string mocap, camera, out, truth_out;
  bool auto_camera = false;
  std::vector<std::string> occlusions;
  SynthOptions synth;
  MotionInputOptions input;
};

void run_synth(SynthCliOptions& o) {
  const Motion m = o.input.load(o.mocap);
  if (!o.camera.empty()) o.synth.camera = read_camera(o.camera);
  for (const auto& text : o.occlusions) o.synth.occlusions.push_back(parse_occlusion(text));
  Motion truth;
  const ObservationSequence obs = synthesize_observations(m, o.synth, &truth);
  write_observations(o.out, obs);
  if (!o.truth_out.empty()) save_motion(o.truth_out, truth);
  int observed = 0;
  for (int f = 0; f < obs.num_frames(); ++f)
    for (int k = 0; k < obs.num_joints(); ++k) observed += obs.observed(f, k);
  std::cerr << "wrote " << o.out << ": " << obs.num_frames() << " frames x " << obs.num_joints() << " joints ("
            << obs.joint_set << "), " << observed << " points observed, camera fx " << obs.camera.fx << " px\n";
}

void add_synth(CLI::App& app) {
  auto o = std::make_shared<SynthCliOptions>();
  auto* sub = app.add_subcommand("synth", "Synthesise 2D joint observations from mocap (thesis 7.2.1 camera)");
  sub->add_option("--mocap", o->mocap, "motion file, optionally FILE:START:END")->required();
  auto* cam = sub->add_option("--camera", o->camera, "camera JSON (docs/camera_format.md)");
  sub->add_flag("--auto-camera", o->auto_camera, "640x480 camera with every joint in view, root at the centre (default)")
      ->excludes(cam);
  sub->add_option("--joints", o->synth.joints,
                  "all (every common keypoint, default), thesis9, coco17, body25, mediapipe33, or a comma list of common "
                  "keypoints (left_knee,right_knee,left_ankle,right_ankle,head,left_wrist)");
  sub->add_option("--noise-px", o->synth.noise_px, "Gaussian noise per coordinate (px)")->check(CLI::NonNegativeNumber);
  sub->add_option("--drop-prob", o->synth.drop_prob, "probability that a point is missing")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--occlude", o->occlusions, "START:END[:JOINT,...] frames with the joints (default all) missing");
  sub->add_flag("--no-global-motion", o->synth.no_global_motion, "hold the root's horizontal position (treadmill)");
  sub->add_option("--seed", o->synth.seed, "random seed");
  sub->add_option("--subsample", o->synth.subsample, "keep every k-th mocap frame (4: 120 Hz -> 30 Hz)")->check(CLI::PositiveNumber);
  sub->add_option("--out", o->out, "observation JSON to write")->required();
  sub->add_option("--truth-out", o->truth_out, "also write the projected motion (after --no-global-motion) as BVH/AMC");
  o->input.add_to(sub);
  sub->callback([o] { run_synth(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("synth", 60, add_synth);
}  // namespace priortrack::cli
