// priortrack track --prior MODEL|none [--skeleton SKEL] --obs OBS.json [--obs OBS2.json ...] --out RESULT.bvh [--sigma-e px|auto]
//   [--fixed-proportions] [--refine-focal]
//   [--window n] [--mode full|mean-pose] [--robust none|huber|cauchy] [--init-motion FILE]
//   [--report REPORT.json] [--view VIEW.html | --no-view]
//   [--cues joints,silhouette,stereo,flow --silhouettes DIR ... --stereo CLOUDS.ply --video V.mp4 ...] — sliding-window MAP tracking (thesis ch. 5.2, 6.2).
//   Writes a 3D viewer page beside the BVH (RESULT.view.html) unless told otherwise.
#include <cmath>
#include <iomanip>
#include <initializer_list>
#include <sstream>
#include <string>
#include <tuple>

#include "cli_common.h"
#include "cue_options.h"
#include "command_registry.h"
#include "model_commands.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/io/convert.h"
#include "priortrack/track/prior_file.h"
#include "priortrack/track/multi_prior.h"
#include "priortrack/track/tracker.h"
#include "priortrack/track/viewer.h"
#include "priortrack/video/background_subtraction.h"
#include "priortrack/video/grey_frames.h"

namespace priortrack::cli {
namespace {

struct TrackCliOptions {
  TrackArgs args;
  std::vector<std::string> priors;
  std::vector<std::string> obs;  ///< --obs, one per camera
  std::vector<std::string> silhouettes;  ///< --silhouettes, one per --obs
  std::vector<std::string> stereo;  ///< --stereo, clouds files (any number of rigs)
  std::vector<std::string> videos;  ///< --video, one per --obs (the flow term)
  std::string cues = "joints";
  std::string background = "median";  ///< --background: for --silhouettes VIDEO
  int segment_frames = 30;
  double switch_margin = 0.1;
  bool fixed_style = false, refine_focal = false;
  double focal_sigma_log = TrackerOptions{}.focal_sigma_log;
  double dynamics_lambda = 0.5;
  double dynamics_step_ratio = TrackerOptions{}.dynamics_step_ratio;
  double robust_prior = TrackerOptions{}.robust_prior_scale;
  double proportion_sigma_scale = TrackerOptions{}.proportion_sigma_scale;
  double proportion_sigma_segment = TrackerOptions{}.proportion_sigma_segment;
  int proportion_frames = TrackerOptions{}.proportion_frames;
  std::string keypoint_offsets = "auto";
  double keypoint_offset_sigma = TrackerOptions{}.keypoint_offset_sigma_mm;
  std::string init_motion, latent_csv;
  int alternations = 0, max_iterations = 30, frame_step = 0;
  double joint_limit_sigma = TrackerOptions{}.joint_limit_sigma;
  bool whole_pose_block = false;
  double sigma_z = 20.0, sigma_o = 0.05, sigma_y = 0.2;
  bool quiet = false;
};

}  // namespace

std::string write_track_view(const TrackArgs& a, const ViewerInput& input) {
  if (a.no_view) return "";
  if (!viewer_available()) {
    progress("note: no viewer page (this build has no three.js: run npm ci in viewer/ and rebuild)");
    return "";
  }
  const std::filesystem::path path = a.view.empty() ? track_view_path(a.out) : std::filesystem::path(a.view);
  write_viewer_html(path, input);
  return path.string();
}

namespace {

void run_track(TrackCliOptions& o) {
  TrackArgs& a = o.args;
  a.prior = o.priors.front();
  a.obs = o.obs.front();
  const bool multi_view = o.obs.size() > 1;
  TrackingPrior prior;
  bool pca_motion = false;
  if (a.prior == "none") {
    if (a.skeleton.empty()) throw InvalidArgument("--prior none needs --skeleton SKEL (.asf, .bvh or a motion file)");
    // A motion file's first frame is the initial pose; a bare ASF starts from zero angles.
    Motion m = canonicalize_root(a.input.load(a.skeleton));
    prior = make_none_prior(m.skeleton, m.frame(0));
  } else {
    pca_motion = gp::model_file_type(a.prior) == "pca-motion";
    if (pca_motion && multi_view) throw InvalidArgument("track: a pca-motion prior tracks one view; give one --obs");
    if (pca_motion && o.refine_focal) throw InvalidArgument("track: --refine-focal is for the GP priors and none, not pca-motion");
    if (!pca_motion) prior = load_tracking_prior(a.prior);
  }
  std::vector<ObservationSequence> views;
  for (const std::string& file : o.obs) views.push_back(read_observations(file));
  const ObservationSequence& obs = views.front();
  // --cues: joints (always), silhouette (needs --silhouettes, one folder per --obs) and stereo
  // (needs --stereo, clouds files).
  const CueSelection selected = parse_cues(o.cues, "track");
  const bool use_silhouettes = selected.silhouette, use_stereo = selected.stereo, use_flow = selected.flow;
  std::vector<StereoSequence> stereo;
  if (use_stereo) {
    if (o.stereo.empty()) throw InvalidArgument("track: --cues stereo needs --stereo CLOUDS.ply (from `priortrack stereo`)");
    for (const std::string& f : o.stereo) {
      stereo.push_back(read_stereo_clouds(f));
      check_stereo_clouds(stereo.back(), obs);
    }
  } else if (!o.stereo.empty()) {
    throw InvalidArgument("track: --stereo given without --cues joints,stereo");
  }
  std::vector<SilhouetteSequence> silhouettes;
  const bool phase_masks = pca_motion && a.phase_init == "silhouettes";
  if (phase_masks && o.silhouettes.empty())
    throw InvalidArgument("track: --phase-init silhouettes needs --silhouettes DIR|VIDEO (the view's masks)");
  if (use_silhouettes || phase_masks) {
    if (o.silhouettes.size() != o.obs.size())
      throw InvalidArgument("track: --cues silhouette needs one --silhouettes DIR per --obs (" + std::to_string(o.obs.size()) +
                            " --obs, " + std::to_string(o.silhouettes.size()) + " --silhouettes)");
    for (size_t i = 0; i < o.silhouettes.size(); ++i) {
      if (std::filesystem::is_regular_file(o.silhouettes[i])) {
        // A video: masks by background subtraction (--background median|mog2|knn|IMAGE).
        video::BackgroundSubtractionOptions bo = background_options(o.background);
        bo.folder_fps = views[i].fps;
        silhouettes.push_back(video::silhouettes_from_video(o.silhouettes[i], bo));
      } else {
        silhouettes.push_back(read_silhouette_folder(o.silhouettes[i]));
      }
      check_silhouettes(silhouettes.back(), views[i]);
    }
  } else if (!o.silhouettes.empty() && !(pca_motion && a.phase_init == "silhouettes")) {
    throw InvalidArgument("track: --silhouettes given without --cues joints,silhouette");
  }
  // flow: one --video per --obs (grey frames for Lucas-Kanade; frame f = observation frame f).
  std::vector<GreyFrames> frames;
  if (use_flow) {
    if (o.videos.size() != o.obs.size())
      throw InvalidArgument("track: --cues flow needs one --video V.mp4 per --obs (" + std::to_string(o.obs.size()) +
                            " --obs, " + std::to_string(o.videos.size()) + " --video)");
    for (size_t i = 0; i < o.videos.size(); ++i) {
      frames.push_back(video::read_grey_frames(o.videos[i], views[i].num_frames(), views[i].fps));
      check_grey_frames(frames.back(), views[i]);
    }
  } else if (!o.videos.empty()) {
    throw InvalidArgument("track: --video given without --cues joints,flow");
  }
  ImageCues cues;
  cues.silhouettes = silhouettes;
  cues.stereo = stereo;
  cues.frames = frames;
  if (pca_motion) {
    if (!use_silhouettes) cues.silhouettes = {};  // masks for the phase initialisation only
    track_pca_motion(a, cues, phase_masks ? &silhouettes.front() : nullptr);
    return;
  }
  TrackerOptions t;
  t.sigma_e = a.sigma_e;
  t.sigma_e_per_view = a.sigma_e_per_view;
  t.estimate_proportions = !a.fixed_proportions;
  t.estimate_style = !o.fixed_style;
  t.refine_focal = o.refine_focal;
  t.focal_sigma_log = o.focal_sigma_log;
  t.dynamics_lambda = o.dynamics_lambda;
  t.dynamics_step_ratio = o.dynamics_step_ratio;
  t.robust_prior_scale = o.robust_prior;
  t.root_turn_cauchy = a.root_turn_cauchy;
  t.root_velocity_weight = a.root_velocity;
  t.root_up_weight = a.root_up;
  t.root_turn_weight = a.root_turn;
  t.root_up_given_pose = !a.root_up_one_mean;
  if (!a.world_up.empty()) t.world_up = cli::parse_xyz(a.world_up, "--world-up", "(the world's up direction)");
  t.proportion_sigma_scale = o.proportion_sigma_scale;
  t.proportion_sigma_segment = o.proportion_sigma_segment;
  t.proportion_frames = o.proportion_frames;
  t.keypoint_offsets = o.keypoint_offsets == "auto" ? -1 : o.keypoint_offsets == "on" ? 1 : 0;
  t.keypoint_offset_sigma_mm = o.keypoint_offset_sigma;
  t.window = a.window;
  t.mode = a.mode == "mean-pose" ? TrackMode::MeanPose : TrackMode::Full;
  t.robust = a.robust == "huber" ? RobustLoss::Huber : a.robust == "cauchy" ? RobustLoss::Cauchy : RobustLoss::None;
  t.alternations = o.alternations;
  t.pose_pieces = !o.whole_pose_block;
  t.max_solver_iterations = o.max_iterations;
  t.joint_limit_sigma = o.joint_limit_sigma;
  t.frame_step = o.frame_step;
  t.sigma_z = o.sigma_z;
  t.sigma_o = o.sigma_o;
  t.sigma_y = o.sigma_y;
  a.weights.apply(&t);
  if (!o.init_motion.empty()) {
    t.initial_motion = a.input.load(o.init_motion);
  }
  if (o.priors.size() > 1) {
    if (multi_view) throw InvalidArgument("track: several priors track one view; give one --obs (or one --prior)");
    if (use_silhouettes || use_stereo || use_flow)
      throw InvalidArgument("track: the silhouette, stereo and flow cues need one --prior (several priors track joints only)");
    std::vector<TrackingPrior> priors{prior};
    std::vector<std::string> names{std::filesystem::path(o.priors[0]).stem().string()};
    for (size_t i = 1; i < o.priors.size(); ++i) {
      if (o.priors[i] == "none" || gp::model_file_type(o.priors[i]) == "pca-motion")
        throw InvalidArgument("--prior " + o.priors[i] + ": several priors must all be GP model files (sgplvm, gpdm, bgpdm)");
      priors.push_back(load_tracking_prior(o.priors[i]));
      names.push_back(std::filesystem::path(o.priors[i]).stem().string());
    }
    MultiPriorOptions mo;
    mo.segment_frames = o.segment_frames;
    mo.switch_margin = o.switch_margin;
    if (!o.quiet)
      progress("tracking " + std::to_string(obs.num_frames()) + " frames with " + std::to_string(priors.size()) +
               " priors, segments of " + std::to_string(o.segment_frames) + " frames");
    const MultiPriorResult mr = track_multi(priors, obs, t, mo);
    save_motion(a.out, mr.result.motion);
    if (!a.report.empty()) write_file_atomic(a.report, multi_track_report_json(mr, priors, names, t));
    const std::string view =
        write_track_view(a, track_viewer_input(mr.result, priors[static_cast<size_t>(mr.segments.empty() ? 0 : mr.segments.front().model)],
                                               obs, std::filesystem::path(a.out).filename().string()));
    std::ostringstream sum;
    sum << "tracked " << mr.result.frames.size() << " frames in " << std::setprecision(3) << mr.result.seconds << " s;";
    for (const MultiPriorSegment& s : mr.segments) sum << " [" << s.start << "," << s.end << "):" << names[static_cast<size_t>(s.model)];
    sum << "; wrote " << a.out << (view.empty() ? "" : " and " + view);
    progress(sum.str());
    return;
  }
  if (!o.quiet)
    progress("tracking " + std::to_string(obs.num_frames()) + " frames" +
             (multi_view ? " of " + std::to_string(views.size()) + " views" : std::string()) + " with the " + prior.model_type + " prior (" +
             std::to_string(prior.pose_dim()) + "-D pose" +
             (prior.latent_dim() ? ", " + std::to_string(prior.latent_dim()) + "-D latent" : std::string()) + "), sigma_e " +
             (a.sigma_e > 0 ? std::to_string(a.sigma_e) + " px" : a.sigma_e_per_view.empty() ? std::string("automatic") : std::string("given per view")) +
             (a.fixed_proportions ? ", fixed proportions" : ", proportions estimated") + ", window " + std::to_string(a.window));
  const auto every = std::max(1, obs.num_frames() / 10);
  const TrackResult r = track(prior, views, cues, t, [&](int f, int n, const FrameReport& rep) {
    if (o.quiet || (f % every != 0 && !rep.failed)) return;
    std::ostringstream line;
    line << "  frame " << f << "/" << n << ": cost " << std::setprecision(4) << rep.cost << ", reprojection "
         << rep.reprojection_px << " px, " << rep.iterations << " iterations" << (rep.failed ? " [FAILED: " + rep.message + "]" : "");
    progress(line.str());
  });
  save_motion(a.out, r.motion);
  if (!a.report.empty()) write_file_atomic(a.report, track_report_json(r, prior, t));
  const std::string view = write_track_view(a, track_viewer_input(r, prior, obs, std::filesystem::path(a.out).filename().string()));
  if (!o.latent_csv.empty() && r.latent.size() > 0) {
    write_file_atomic(o.latent_csv, [&](std::ostream& out) {
      out << "frame";
      for (int c = 0; c < r.latent.cols(); ++c) out << ",x" << c;
      out << "\n" << std::setprecision(10);
      for (int f = 0; f < r.latent.rows(); ++f) {
        out << f;
        for (int c = 0; c < r.latent.cols(); ++c) out << "," << r.latent(f, c);
        out << "\n";
      }
    });
  }
  std::ostringstream sum;
  sum << "tracked " << r.frames.size() << " frames in " << std::setprecision(3) << r.seconds << " s (" << r.fps()
      << " frames/s, " << r.mean_iterations() << " iterations/frame, " << r.failed_frames << " failed); sigma_e "
      << r.sigma_e << " px";
  if (r.sigma_e_per_view.size() > 1) {
    sum << " (per view";
    for (double s : r.sigma_e_per_view) sum << " " << s;
    sum << ")";
  }
  if (!a.fixed_proportions) sum << ", body scale " << r.proportions.scale;
  if (r.leading_frames > 0)
    sum << "; nobody seen in the first " << r.leading_frames << " frames: tracked from frame " << r.leading_frames
        << ", the frames before hold its pose";
  for (size_t v = 0; v < r.focal_scale.size(); ++v) sum << (v ? " " : ", focal scale ") << r.focal_scale[v];
  sum << "; wrote " << a.out << (view.empty() ? "" : " and " + view);
  progress(sum.str());
}

void add_track(CLI::App& app) {
  auto o = std::make_shared<TrackCliOptions>();
  TrackArgs& a = o->args;
  auto* sub = app.add_subcommand("track", "Track 3D motion from 2D joint observations with a learned prior");
  sub->add_option("--prior", o->priors,
                  "model file (sgplvm, gpdm, bgpdm, pca-motion) or 'none'; repeat it to track with several GP priors at "
                  "once (the best-explaining one per segment)")
      ->required();
  sub->add_option("--segment-frames", o->segment_frames, "several priors: frames per model decision")->check(CLI::Range(2, 100000));
  sub->add_option("--switch-margin", o->switch_margin, "several priors: relative improvement needed to switch models")
      ->check(CLI::Range(0.0, 0.99));
  sub->add_option("--skeleton", a.skeleton, "body for --prior none (.asf, .bvh, or a motion whose first frame starts it)");
  sub->add_option("--obs", o->obs,
                  "observation JSON (docs/observation_format.md); repeat it for several calibrated cameras tracked together "
                  "(each file's camera, one world frame; same frames and rate)")
      ->required();
  sub->add_option("--silhouettes", o->silhouettes,
                  "folder of PNG foreground masks (one per frame, file-name order; e.g. render's cam_silhouette/), or a "
                  "video of a static camera (masks by background subtraction, --background); one per --obs in order");
  sub->add_option("--background", o->background,
                  "for a --silhouettes VIDEO: background subtraction by median (default), mog2, knn, or a background IMAGE");
  sub->add_option("--stereo", o->stereo,
                  "3D clouds per frame in the cameras' world frame (PLY from `priortrack stereo`); repeat for several rigs");
  sub->add_option("--video", o->videos,
                  "the video of each --obs, in order (frame f = observation frame f; the camera's size), for --cues ...,flow");
  sub->add_option("--cues", o->cues,
                  "image terms: joints (default), joints,silhouette (needs --silhouettes), joints,stereo (needs --stereo), "
                  "joints,flow (needs --video), or any combination");
  sub->add_option("--phase-init", a.phase_init,
                  "pca-motion: initial phases linear (default), key-postures (legs-together frames from the ankles) or "
                  "silhouettes (from the masks' leg width, thesis 4.3.4.1; needs --silhouettes)")
      ->check(CLI::IsMember({"linear", "key-postures", "silhouettes"}));
  a.weights.add_to(sub);
  sub->add_option("--out", a.out, "tracked motion (.bvh)")->required();
  sub->add_option_function<std::string>(
         "--sigma-e",
         [&a](const std::string& v) {
           a.sigma_e = 0.0;
           a.sigma_e_per_view.clear();
           if (v == "auto") return;
           const std::optional<std::vector<double>> values = cli::parse_number_list(v);
           if (!values || !std::all_of(values->begin(), values->end(), [](double x) { return x > 0; }))
             throw CLI::ValidationError("--sigma-e", "expected a positive number of pixels, one per --obs separated by "
                                                     "commas, or 'auto', found '" + v + "'");
           if (values->size() == 1) a.sigma_e = values->front();
           else a.sigma_e_per_view = *values;
         },
         "image noise, px: one value, one per --obs (A,B,...: each camera's own), or 'auto' (default: estimated "
         "from the observations and a first pass, per view with several; thesis: 3 or 10)")
      ->type_name("PX[,PX...]|auto");
  sub->add_flag("--fixed-style", o->fixed_style,
                "GP priors: keep the prior's mean pose (default: shift it by the person's mean deviation from a first pass)");
  sub->add_option("--robust-prior", o->robust_prior,
                  "GP priors: each joint's pose-prior residuals under a Cauchy loss of this scale (whitened units; "
                  "0: the thesis's Gaussian prior; default: 3 for GPDM / B-GPDM priors, 0 for SGPLVM)")
      ->check(CLI::NonNegativeNumber);
  // The root terms' weights (track/root_direction_cost.h), each >= 0.
  const std::string views_default = "(default: 1 with one view, 0 with several; 0: off)";
  for (const auto& [name, weight, help] : std::initializer_list<std::tuple<const char*, double*, std::string>>{
           {"--root-velocity-weight", &a.root_velocity,
            "priors learned from a walk or a run: weight of the term that keeps the root moving along the body's "
            "forward direction, as in the training motion (default 0: off; 1: the training spread)"},
           {"--root-up-weight", &a.root_up,
            "priors learned from motions: weight of the term that keeps the body as upright as the training pelvis " +
                views_default},
           {"--root-turn-weight", &a.root_turn,
            "priors learned from motions: weight of the term that holds the root's angular velocity near the training "
            "motion's " + views_default}})
    sub->add_option(name, *weight, help)->check(CLI::NonNegativeNumber);
  sub->add_option("--root-turn-cauchy", a.root_turn_cauchy,
                  "scale of the turn term's Cauchy loss, whitened units (default 3: quadratic within 3 training "
                  "standard deviations, logarithmic beyond)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--root-up-one-mean", a.root_up_one_mean,
                "the upright term with the training pelvis's one mean lean (default: the lean the training poses predict "
                "for each frame's pose, when the model has that regression)");
  sub->add_option("--world-up", a.world_up,
                  "X,Y,Z: the world's up direction, for the upright term and the initial facing search (default: the "
                  "cameras' image-up axis, exact for level cameras)");
  sub->add_option("--dynamics-step-ratio", o->dynamics_step_ratio,
                  "further annealing of overconfident dynamics: the exponent is at most sigma_noise^2 / (r s)^2, s the "
                  "median training latent step (default 0.25; 0: the plain --dynamics-lambda)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--dynamics-lambda", o->dynamics_lambda, "annealing exponent of the GPDM dynamics (thesis ch. 6.2: 0.5)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--fixed-proportions", a.fixed_proportions,
                "keep the skeleton's proportions as given (default: estimate a global scale and segment lengths)");
  sub->add_flag("--refine-focal", o->refine_focal,
                "refine each camera's focal length (fx, fy by one factor) in the calibration batch; for a camera whose "
                "field of view is only a guess (reported as focal_scale_per_view)");
  sub->add_option("--focal-sigma-log", o->focal_sigma_log, "prior sd of the log focal factor of --refine-focal (default 0.3)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--proportion-sigma-scale", o->proportion_sigma_scale,
                  "prior sd of the body's global log scale (default 0.03)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--proportion-sigma-segment", o->proportion_sigma_segment,
                  "prior sd of each segment's log length factor (default 0.10)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--proportion-frames", o->proportion_frames, "frames of the first pass in the proportion batch (default 60)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--keypoint-offsets", o->keypoint_offsets,
                  "with the proportions, also correct where each observed keypoint sits on the body: auto (default: with "
                  "two or more views that see both hips and both shoulders), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  sub->add_option("--keypoint-offset-sigma", o->keypoint_offset_sigma, "prior sd of each keypoint offset correction, mm (default 25)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--window", a.window, "frames optimised together, tau + 1 (default 3)")->check(CLI::Range(1, 50));
  sub->add_option("--mode", a.mode, "full (default) or mean-pose (y = mu_Y(x))")->check(CLI::IsMember({"full", "mean-pose"}));
  sub->add_option("--robust", a.robust, "none (default), huber or cauchy loss on the 2D residuals")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  sub->add_option("--report", a.report, "REPORT.json: fps, seconds, frames, failed_frames, per-frame figures");
  sub->add_option("--view", a.view, "3D viewer page of the result (default: beside the BVH, RESULT.view.html)");
  sub->add_flag("--no-view", a.no_view, "write no viewer page");
  sub->add_option("--init-motion", o->init_motion, "start from this motion's first frames instead of the automatic initialisation");
  sub->add_option("--latent-csv", o->latent_csv, "write the tracked latent trajectory");
  sub->add_option("--alternations", o->alternations, "latents-only/full alternations of Algorithm 1 per window (0: one full solve, latents included)");
  sub->add_option("--max-iterations", o->max_iterations, "Levenberg-Marquardt iterations per solve");
  sub->add_option("--joint-limit-sigma", o->joint_limit_sigma,
                  "prior none: radians past a joint limit that cost one unit, a soft wall (default 0.02); 0: hard bounds")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--whole-pose-block", o->whole_pose_block,
                "solve each window with the pose as one parameter block (the earlier, O(D^3) solver; default: one block per joint)");
  sub->add_option("--frame-step", o->frame_step, "track every k-th frame (0: from the frame rates)");
  sub->add_option("--sigma-z", o->sigma_z, "global translation acceleration, mm/frame^2");
  sub->add_option("--sigma-o", o->sigma_o, "global rotation acceleration, rad/frame^2");
  sub->add_option("--sigma-y", o->sigma_y, "pose acceleration, rad/frame^2 (none, sgplvm)");
  a.input.add_to(sub, "AMC --skeleton / --init-motion files");
  sub->add_flag("--quiet", o->quiet, "no progress output");
  sub->callback([o] { run_track(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("track", 70, add_track);
}  // namespace priortrack::cli
