// bench/bench_tracking.cpp — speed of sliding-window MAP tracking (thesis ch. 6.2) on one core.
//
// Setup (once): a Balanced GPDM (d = 3, exp-map poses) learned from the subject-07 walks 07_01,
// 07_02, 07_09, 07_10 at 30 Hz (every 4th frame: ~315 training poses, the size the issue asks
// for), and synthetic thesis9 observations of the held-out walk 07_11 (1 px noise, no global
// motion, 30 Hz). Each benchmark iteration tracks the whole sequence with track() — the same
// code path as `priortrack track` — and the counter `frames/s` is tracked frames per second.
// BM_TrackNone tracks the same input with the `none` prior (same skeleton, same solver) as the
// in-process baseline of the ratio. BM_TrackJointsRendered / BM_TrackSilhouette track the
// rendered 07_11 walk (render_motion: automatic camera, 6 points — knees, ankles, head, left
// wrist — 1 px noise, 30 Hz) with the B-GPDM, joints only and joints + the silhouette term
// (the true masks; TrackerOptions defaults for the term): their frames/s ratio is the cost of
// the image cue. BM_TrackStereo tracks the left view of the same walk rendered as a rectified
// pair (300 mm baseline) with joints + the stereo term, clouds from StereoSGBM
// (video/stereo.h, the joints' box region); BM_TrackJointsStereoLeft is its joints-only
// baseline on the same view. BM_TrackFlow tracks the rendered walk with joints + the
// correspondence (optical-flow) term on the grey frames of its cam.mp4 (TrackerOptions defaults:
// Lucas-Kanade on up to flow_points corners per frame); its ratio to BM_TrackJointsRendered is the
// cost of that cue. Skips when PRIORTRACK_DATA is missing.
//
// BM_TrackBalancedGpdm and the others but *Defaults run one pass at sigma_e = 1 px with the
// prior's skeleton and mean pose (no proportion or style estimate): the sliding-window tracker
// itself; BM_TrackBalancedGpdmDefaults runs the user's defaults (calibration pass, proportion
// batch, style, final pass) on the same input.
// BM_TrackBalancedGpdmWholeBlock tracks as BM_TrackBalancedGpdm with the pose as one parameter
// block (TrackerOptions::pose_pieces = false: the Schur solver of the earlier tracker), the
// in-process baseline of the per-joint blocks (track/pose_pieces.h). BM_TrackBalancedGpdmEarlierSolver
// adds Algorithm 1's alternation (alternations = 1: latents-only, full, latents-only solves per
// window): the solver configuration of the tracker when issue 14 was filed (with today's kernels),
// the in-process baseline of the ratio. BM_TrackLargeSparsePrior
// tracks with a large-N prior: a sparse B-GPDM (150 inducing points) of every iClone motion at
// 60 Hz but the held-out 007_11 (about 6,800 poses, 202-D poses of the 141-joint skeleton), on
// synthetic thesis9 observations of 007_11 at 60 Hz; BM_TrackLargeSparsePriorWholeBlock is its
// one-block baseline on the first 30 frames. Their model is learned on first use (50 SCG
// iterations, 2 threads: about a minute).
//
// Run: build/bench/bench_tracking [--benchmark_repetitions=3]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <optional>

#include "priortrack/core/allocator.h"
#include "priortrack/core/data_path.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/io/training_set.h"
#include "priortrack/render/renderer.h"
#include "priortrack/track/silhouettes.h"
#include <filesystem>
#include <unistd.h>
#include "priortrack/track/prior_file.h"
#include "priortrack/track/synth.h"
#include "priortrack/track/tracker.h"
#include "priortrack/video/grey_frames.h"
#include "priortrack/video/stereo.h"

namespace {
using namespace priortrack;

struct Setup {
  TrackingPrior bgpdm, none;
  ObservationSequence obs;
  ObservationSequence rendered_obs;
  std::vector<SilhouetteSequence> silhouettes;
  std::vector<GreyFrames> frames;  ///< of the rendered cam.mp4, for the flow term
  ObservationSequence stereo_left_obs;
  std::vector<StereoSequence> stereo;
  int training_poses = 0;
  bool ok = false;
};

const Setup& setup() {
  static const std::unique_ptr<Setup> s = [] {
    auto s = std::make_unique<Setup>();
    configure_allocator_for_solvers();
    std::vector<Motion> train;
    for (const char* f : {"cmu/07/07_01.amc", "cmu/07/07_02.amc", "cmu/07/07_09.amc", "cmu/07/07_10.amc"}) {
      const auto path = find_data(f);
      if (!path) return s;
      train.push_back(subsample_motion(load_motion(path->string()), 4));
    }
    const auto test = find_data("cmu/07/07_11.amc");
    if (!test) return s;
    const TrainingPoses training = encode_training_motions(train, Parameterization::ExpMap);
    gp::GpdmOptions go;
    go.balanced = true;
    go.optimizer.max_iterations = 300;
    const gp::Gpdm model = gp::Gpdm::learn(training.poses, training.context.sequence_lengths, go);
    s->bgpdm = make_tracking_prior(training.context, model);
    s->none = make_none_prior(train[0].skeleton, train[0].frame(0));
    s->training_poses = model.size();
    SynthOptions so;
    so.joints = "thesis9";
    so.noise_px = 1.0;
    so.no_global_motion = true;
    so.subsample = 4;
    s->obs = synthesize_observations(load_motion(test->string()), so);
    {
      RenderOptions ro;
      ro.synth.joints = "left_knee,right_knee,left_ankle,right_ankle,head,left_wrist";
      ro.synth.noise_px = 1.0;
      ro.synth.subsample = 4;
      const auto dir = std::filesystem::temp_directory_path() / ("pt_bench_render_" + std::to_string(::getpid()));
      render_motion(load_motion(test->string()), ro, dir);
      s->rendered_obs = read_observations(dir / "cam.obs.json");
      s->silhouettes.push_back(read_silhouette_folder(dir / "cam_silhouette"));
      s->frames.push_back(video::read_grey_frames(dir / "cam.mp4", s->rendered_obs.num_frames()));
      std::filesystem::remove_all(dir);
      ro.stereo_baseline_mm = 300.0;
      render_motion(load_motion(test->string()), ro, dir);
      s->stereo_left_obs = read_observations(dir / "left.obs.json");
      const ObservationSequence right = read_observations(dir / "right.obs.json");
      s->stereo.push_back(video::stereo_clouds_from_videos(dir / "left.mp4", dir / "right.mp4", s->stereo_left_obs.camera,
                                                           right.camera, {}, &s->stereo_left_obs,
                                                           s->stereo_left_obs.num_frames()));
      std::filesystem::remove_all(dir);
    }
    s->ok = true;
    return s;
  }();
  return *s;
}

struct LargeSetup {
  TrackingPrior sparse;
  ObservationSequence obs, obs_head;
  int training_poses = 0;
  bool ok = false;
};

const LargeSetup& large_setup() {
  static const std::unique_ptr<LargeSetup> s = [] {
    auto s = std::make_unique<LargeSetup>();
    configure_allocator_for_solvers();
    std::vector<std::string> train;
    std::optional<Motion> test;
    for (const char* subject : {"02", "03", "05", "07"}) {
      const auto dir = find_data(std::string("cmu-bvh-iclone/") + subject);
      if (!dir) return s;
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(*dir))
        if (e.path().extension() == ".bvh") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        if (f.filename() == "007_11.bvh") test = load_motion(f.string());
        else train.push_back(f.string());
      }
    }
    if (!test || train.empty()) return s;
    // As `priortrack learn`: roots canonicalised, other subjects transferred onto the first one's skeleton.
    const TrainingPoses training = encode_training_motions(load_training_set(train, {}).motions(), Parameterization::ExpMap);
    gp::GpdmOptions go;
    go.balanced = true;
    go.optimizer.max_iterations = 50;
    go.inducing = 150;
    go.threads = 2;
    const gp::Gpdm model = gp::Gpdm::learn(training.poses, training.context.sequence_lengths, go);
    s->sparse = make_tracking_prior(training.context, model);
    s->training_poses = static_cast<int>(training.poses.rows());
    SynthOptions so;
    so.joints = "thesis9";
    so.noise_px = 1.0;
    so.no_global_motion = true;
    s->obs = synthesize_observations(*test, so);
    s->obs_head = synthesize_observations(test->slice(0, 30), so);
    s->ok = true;
    return s;
  }();
  return *s;
}

/// Marks the benchmark skipped when its data were not found.
bool skipped(benchmark::State& state, bool ok, const char* data) {
  if (!ok) state.SkipWithError(("PRIORTRACK_DATA with " + std::string(data) + " not found").c_str());
  return !ok;
}

/// How a benchmark configures the tracker.
struct RunMode {
  /// The user's defaults: automatic sigma_e, estimated proportions and style (a calibration
  /// pass, a proportion batch, the final pass). Otherwise one pass at sigma_e = 1 px on the
  /// prior's skeleton and mean pose: the speed of the sliding-window tracker itself.
  bool defaults = false;
  bool pose_pieces = true;
  int alternations = 0;
};

void run(benchmark::State& state, const TrackingPrior& prior, const ObservationSequence& obs, RunMode mode = {},
         const ImageCues& cues = {}) {
  TrackerOptions o;
  o.pose_pieces = mode.pose_pieces;
  o.alternations = mode.alternations;
  if (!mode.defaults) {
    o.sigma_e = 1.0;
    o.estimate_proportions = false;
    o.estimate_style = false;
  }
  int frames = 0, iterations = 0;
  for (auto _ : state) {
    const TrackResult r = track(prior, std::span<const ObservationSequence>(&obs, 1), cues, o);
    frames += static_cast<int>(r.frames.size());
    iterations += static_cast<int>(r.mean_iterations() * r.frames.size());
    benchmark::DoNotOptimize(r.motion.frames.data());
  }
  state.counters["frames/s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["iterations/frame"] = frames ? static_cast<double>(iterations) / frames : 0.0;
}

void BM_TrackBalancedGpdm(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  state.counters["training_poses"] = s.training_poses;
  run(state, s.bgpdm, s.obs);
}

void BM_TrackBalancedGpdmWholeBlock(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  state.counters["training_poses"] = s.training_poses;
  run(state, s.bgpdm, s.obs, {false, false, 0});
}

void BM_TrackBalancedGpdmEarlierSolver(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  state.counters["training_poses"] = s.training_poses;
  run(state, s.bgpdm, s.obs, {false, false, 1});
}

void BM_TrackLargeSparsePrior(benchmark::State& state) {
  const LargeSetup& s = large_setup();
  if (skipped(state, s.ok, "cmu-bvh-iclone")) return;
  state.counters["training_poses"] = s.training_poses;
  run(state, s.sparse, s.obs);
}

void BM_TrackLargeSparsePriorWholeBlock(benchmark::State& state) {
  const LargeSetup& s = large_setup();
  if (skipped(state, s.ok, "cmu-bvh-iclone")) return;
  state.counters["training_poses"] = s.training_poses;
  run(state, s.sparse, s.obs_head, {false, false, 0});
}

void BM_TrackNone(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  run(state, s.none, s.obs);
}

void BM_TrackBalancedGpdmDefaults(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  run(state, s.bgpdm, s.obs, {true, true, 0});
}

void BM_TrackJointsRendered(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  run(state, s.bgpdm, s.rendered_obs);
}

void BM_TrackSilhouette(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  ImageCues cues;
  cues.silhouettes = s.silhouettes;
  run(state, s.bgpdm, s.rendered_obs, {}, cues);
}

void BM_TrackFlow(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  ImageCues cues;
  cues.frames = s.frames;
  run(state, s.bgpdm, s.rendered_obs, {}, cues);
}

void BM_TrackJointsStereoLeft(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  run(state, s.bgpdm, s.stereo_left_obs);
}

void BM_TrackStereo(benchmark::State& state) {
  const Setup& s = setup();
  if (skipped(state, s.ok, "cmu/07")) return;
  ImageCues cues;
  cues.stereo = s.stereo;
  run(state, s.bgpdm, s.stereo_left_obs, {}, cues);
}

BENCHMARK(BM_TrackJointsRendered)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackSilhouette)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackFlow)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackJointsStereoLeft)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackStereo)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackBalancedGpdm)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackBalancedGpdmDefaults)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackBalancedGpdmWholeBlock)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackBalancedGpdmEarlierSolver)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackLargeSparsePrior)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrackLargeSparsePriorWholeBlock)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_TrackNone)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
