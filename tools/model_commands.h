// tools/model_commands.h — options of the subcommands that several model families share
// (learn, sample, eval-prior, track), and the entry points each family implements.
//
// cmd_learn.cpp / cmd_sample.cpp / cmd_eval_prior.cpp (GP priors) parse these options and
// dispatch on the model type; the PCA motion model's implementations live in
// tools/cmd_pca_*.cpp; cmd_track.cpp dispatches pca-motion models to track_pca_motion().
#pragma once

#include "cli_common.h"
#include "cue_options.h"
#include "pca_options.h"
#include "priortrack/track/viewer.h"
#include "priortrack/track/tracker.h"

#include <string>
#include <vector>

namespace priortrack::cli {

struct LearnArgs {
  std::string model;                 ///< sgplvm | gpdm | bgpdm | pca-motion
  std::vector<std::string> files;    ///< motion files (FILE[:START:END])
  MotionInputOptions input;          ///< --asf, --bvh-unit-mm
  std::string out;                   ///< model file to write
  std::string report;                ///< LEARN.json (seconds, iterations, objective, converged)
  /// expmap | quat | euler | cossin | position; empty: the model family's default (GPs:
  /// PoseLayoutOptions, pca-motion: pca::MotionDatabaseOptions).
  std::string param;
  // GP models
  int latent_dim = 3;
  int active_set = 0;                ///< 0 = all points
  std::string init = "pca";          ///< pca | isomap | lle | laplacian | circle
  int subsample = 1;
  int iters = 1000;
  std::string matrix;                ///< plain numeric matrix instead of motion files
  std::string sequence_lengths;      ///< "n1,n2,..." for --matrix
  bool replicate_first = false;      ///< cyclic sequences: first pose appended at the end (ch. 6.1.3)
  std::string close_cycles = "auto";  ///< gp/training_data.h: auto | always | never
  bool cycles_only = false;          ///< learn from the detected gait cycles only
  std::string optimizer = "scg";     ///< scg (default, as the reference code) | lbfgs
  int sparse = 0;                    ///< gpdm/bgpdm: M inducing points (0 = full GP)
  int threads = 1;                   ///< gpdm/bgpdm: learning threads (results identical for any count)
  int pose_dims = 0;                 ///< > 0: keep the pose vector's pose_dims highest-variance rotation entries (thesis 20D)
  // PCA motion models
  PcaModelCliOptions pca_model;            ///< --samples, --variance, --dims (the --param above)
  std::string labels;                ///< CSV file,label
  std::string speeds;                ///< CSV file,speed (motion parameter) overrides
};

struct SampleArgs {
  std::string model, out;
  int frames = 300;
  unsigned long long seed = 1;
  std::string mode = "fair";         ///< fair | mean (GPDM dynamics)
  double sigma = 1.0;                ///< PCA: distance from the origin in standard deviations (0 = mean motion)
};

struct EvalPriorArgs {
  std::string model;
  std::vector<std::string> files;
  MotionInputOptions input;  ///< --asf, --bvh-unit-mm
  bool json = false;
};

struct TrackArgs {
  std::string prior, skeleton, obs, out, report, mode = "full", robust = "none";
  MotionInputOptions input;  ///< --asf, --bvh-unit-mm (of --skeleton and --init-motion)
  double sigma_e = 0.0;  ///< px; 0 = automatic (track/noise_estimate.h)
  std::vector<double> sigma_e_per_view;  ///< px, one per --obs (--sigma-e A,B,...); empty: sigma_e
  int window = 3;
  bool fixed_proportions = false;
  std::string view;      ///< viewer page; empty: beside the BVH (track_view_path)
  bool no_view = false;  ///< --no-view
  /// pca-motion: initial phases (pca/phase_init.h) linear, key-postures (legs-together frames from
  /// the ankles' image distance) or silhouettes (from the masks' leg width, needs --silhouettes).
  std::string phase_init = "linear";
  /// The image terms' weights (--silhouette-weight ... --stereo-points); the PCA tracker uses the
  /// stereo ones.
  CueWeightOptions weights;
  /// The root terms' weights (--root-velocity-weight, --root-up-weight, --root-turn-weight; -1:
  /// automatic) and --world-up X,Y,Z (empty: the cameras' image-up). The PCA tracker has up
  /// and turn.
  double root_velocity = TrackerOptions{}.root_velocity_weight;
  double root_up = TrackerOptions{}.root_up_weight;
  double root_turn = TrackerOptions{}.root_turn_weight;
  double root_turn_cauchy = TrackerOptions{}.root_turn_cauchy;
  std::string world_up;
  bool root_up_one_mean = false;  ///< --root-up-one-mean: the up term without its pose regression
};

/// Writes the viewer page of a tracking run (track/viewer.h) where `args` says, unless
/// --no-view; a build without three.js prints a note and goes on. Returns the path written
/// ("" when none).
std::string write_track_view(const TrackArgs& args, const ViewerInput& input);

/// PCA motion model entry points (tools/cmd_pca_*.cpp).
void learn_pca_motion(const LearnArgs& args);
void sample_pca_motion(const SampleArgs& args);
void eval_prior_pca_motion(const EvalPriorArgs& args);
/// `cues`: the image terms of the one view (silhouette, flow, stereo) that join the joints;
/// `phase_masks`: the view's masks for --phase-init silhouettes (nullptr: not given).
void track_pca_motion(const TrackArgs& args, const ImageCues& cues = {}, const SilhouetteSequence* phase_masks = nullptr);

}  // namespace priortrack::cli
