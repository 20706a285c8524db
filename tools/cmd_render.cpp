// priortrack render --mocap M [--asf A] (--camera CAM.json | --cameras CALIB.toml [--camera-names a,b] | --auto-camera)
//   --out DIR [--background IMG|VIDEO] [--seed s] [--joints all|thesis9|KEYPOINT,...] [--noise-px s] [--drop-prob p]
//   [--no-global-motion] [--subsample k]
//   [--width W --height H] [--volume BODY.json] [--volume-out BODY.json]
//   [--other M2 --other-offset X,Y,Z [--other-start F] [--other-turn DEG] ...]
// — synthetic videos of the volumetric body with ground truth (render/renderer.h): per camera
// NAME.mp4, NAME.obs.json, NAME_silhouette/, NAME_depth/, and truth.bvh.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/calibration/calibration.h"
#include "priortrack/core/error.h"
#include "priortrack/render/renderer.h"

namespace priortrack::cli {
namespace {

struct RenderCliOptions {
  std::string mocap, camera, cameras, camera_names, out, background, volume, volume_out;
  bool auto_camera = false;
  int width = 0, height = 0;
  RenderOptions render;
  MotionInputOptions input;
  std::vector<std::string> others, other_offsets;  ///< --other, --other-offset (one per --other)
  std::vector<int> other_starts;                  ///< --other-start (default 0)
  std::vector<double> other_turns;                ///< --other-turn (default 0)
};

// The camera at another image size: intrinsics scaled with the image.
PinholeCamera resized(PinholeCamera c, int width, int height) {
  if (width <= 0 && height <= 0) return c;
  const double sx = width > 0 ? static_cast<double>(width) / c.width : static_cast<double>(height) / c.height;
  const double sy = height > 0 ? static_cast<double>(height) / c.height : sx;
  c.fx *= sx;
  c.cx *= sx;
  c.fy *= sy;
  c.cy *= sy;
  c.width = width > 0 ? width : static_cast<int>(std::lround(c.width * sx));
  c.height = height > 0 ? height : static_cast<int>(std::lround(c.height * sy));
  return c;
}

void run_render(RenderCliOptions& o) {
  if (o.out.empty()) throw InvalidArgument("render: --out is empty");
  const Motion m = o.input.load(o.mocap);
  if (!o.camera.empty()) {
    o.render.cameras.push_back({"cam", resized(read_camera(o.camera), o.width, o.height)});
  } else if (!o.cameras.empty()) {
    const std::vector<CalibratedCamera> all = read_calibration(o.cameras);
    std::vector<std::string> wanted;
    std::stringstream ss(o.camera_names);
    for (std::string n; std::getline(ss, n, ',');)
      if (!n.empty()) wanted.push_back(n);
    std::string names;
    for (const auto& c : all) names += (names.empty() ? "" : ", ") + c.name;
    if (wanted.empty())
      for (const auto& c : all) wanted.push_back(c.name);
    for (const std::string& n : wanted) {
      const auto it = std::find_if(all.begin(), all.end(), [&](const CalibratedCamera& c) { return c.name == n; });
      if (it == all.end())
        throw InvalidArgument("render: camera '" + n + "' is not in '" + o.cameras + "' (cameras: " + names + ")");
      if (!it->distortion.is_zero())
        std::cerr << "render: camera '" << n << "': lens distortion not rendered (ideal pinhole images)\n";
      o.render.cameras.push_back({n, resized(it->camera, o.width, o.height)});
    }
  } else {
    if (o.width > 0) o.render.synth.camera_options.width = o.width;
    if (o.height > 0) o.render.synth.camera_options.height = o.height;
  }
  if (!o.background.empty()) o.render.background = o.background;
  if (!o.volume.empty()) o.render.volume = read_body_volume(o.volume, m.skeleton);
  if (o.other_offsets.size() != o.others.size())
    throw InvalidArgument("render: give one --other-offset X,Y,Z per --other (" + std::to_string(o.others.size()) + "), found " +
                          std::to_string(o.other_offsets.size()));
  if (o.other_turns.size() > o.others.size())
    throw InvalidArgument("render: more --other-turn (" + std::to_string(o.other_turns.size()) + ") than --other (" +
                          std::to_string(o.others.size()) + ")");
  if (o.other_starts.size() > o.others.size())
    throw InvalidArgument("render: more --other-start (" + std::to_string(o.other_starts.size()) + ") than --other (" +
                          std::to_string(o.others.size()) + ")");
  for (size_t i = 0; i < o.others.size(); ++i) {
    ScenePerson p;
    p.motion = load_motion(o.others[i], std::nullopt, o.input.bvh());
    p.offset_mm = cli::parse_xyz(o.other_offsets[i], "--other-offset", "in mm");
    p.first_frame = i < o.other_starts.size() ? o.other_starts[i] : 0;
    p.turn_deg = i < o.other_turns.size() ? o.other_turns[i] : 0.0;
    o.render.others.push_back(std::move(p));
  }
  const int frames = (m.num_frames() + o.render.synth.subsample - 1) / o.render.synth.subsample;
  const RenderSummary s = render_motion(m, o.render, o.out, [&](int f, int n) {
    if (n >= 100 && (f + 1) % 100 == 0) progress("render: frame " + std::to_string(f + 1) + " / " + std::to_string(n));
  });
  for (const std::string& w : s.warnings) std::cerr << "render: warning: " << w << "\n";
  if (!o.volume_out.empty())
    write_body_volume(o.volume_out, o.render.volume ? *o.render.volume : default_body_volume(m.skeleton), m.skeleton);
  std::cerr << "wrote " << o.out << ": " << s.frames << " frames (of " << frames << ") x " << s.cameras.size() << " camera(s) (";
  for (size_t k = 0; k < s.cameras.size(); ++k)
    std::cerr << (k ? ", " : "") << s.cameras[k].name << " " << s.cameras[k].camera.width << "x" << s.cameras[k].camera.height;
  std::cerr << "), " << 1e3 * s.seconds_per_frame << " ms per camera frame to render\n";
}

void add_render(CLI::App& app) {
  auto o = std::make_shared<RenderCliOptions>();
  auto* sub = app.add_subcommand("render", "Render the volumetric body of a mocap file: videos, 2D joints, silhouettes, depth");
  sub->add_option("--mocap", o->mocap, "motion file, optionally FILE:START:END")->required();
  auto* cam = sub->add_option("--camera", o->camera, "camera JSON (docs/camera_format.md), named 'cam'");
  auto* cams = sub->add_option("--cameras", o->cameras, "calibration with named cameras (Pose2Sim TOML, OpenCV YAML)");
  sub->add_option("--camera-names", o->camera_names, "comma list of the calibration's cameras to render (default: all)")->needs(cams);
  auto* autoc = sub->add_flag("--auto-camera", o->auto_camera, "the synth camera (thesis 7.2.1), named 'cam' (default)");
  auto* stereo = sub->add_option("--stereo-baseline", o->render.stereo_baseline_mm,
                                 "with the automatic camera: a rectified pair 'left'/'right' this far apart (mm)")
                     ->check(CLI::PositiveNumber);
  stereo->excludes(cam)->excludes(cams);
  cam->excludes(cams)->excludes(autoc);
  cams->excludes(autoc);
  sub->add_option("--out", o->out, "output folder")->required();
  sub->add_option("--background", o->background, "background: an image, or a video (its first frame, e.g. a real empty scene); default: generated clutter");
  sub->add_option("--seed", o->render.synth.seed, "random seed (noise, texture, clutter)");
  sub->add_option("--joints", o->render.synth.joints,
                  "2D joints: all (default), thesis9, coco17, body25, mediapipe33, or a comma list of common keypoints");
  sub->add_option("--noise-px", o->render.synth.noise_px, "Gaussian noise of the 2D joints per coordinate (px)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-global-motion", o->render.synth.no_global_motion, "hold the root's horizontal position (treadmill)");
  sub->add_option("--drop-prob", o->render.synth.drop_prob, "probability that a 2D joint is missing")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--subsample", o->render.synth.subsample, "keep every k-th mocap frame (4: 120 Hz -> 30 Hz)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--width", o->width, "image width (px; auto camera: its size, else the camera is rescaled)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--height", o->height, "image height (px)")->check(CLI::PositiveNumber);
  sub->add_option("--other", o->others,
                  "another person in view: a motion file (FILE[:START:END], an AMC finds its ASF beside it); repeat it "
                  "for several. Drawn tinted, occluding by depth; the outputs' 2D joints, silhouettes and truth stay the "
                  "main person's");
  sub->add_option("--other-offset", o->other_offsets,
                  "X,Y,Z mm, one per --other: its start, from the main person's root where it enters (world axes)");
  sub->add_option("--other-start", o->other_starts, "frame where each --other enters (default 0; it leaves after its last frame)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--other-turn", o->other_turns,
                  "degrees about the vertical through its start, one per --other (180: it walks the other way; default 0)");
  sub->add_option("--volume", o->volume, "body volume JSON (metaball sizes, body/volume.h); default from the bones");
  sub->add_option("--volume-out", o->volume_out, "also write the body volume used, as JSON, to edit");
  o->input.add_to(sub);
  sub->callback([o] { run_render(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("render", 62, add_render);
}  // namespace priortrack::cli
