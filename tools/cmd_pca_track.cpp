// track_pca_motion() — `priortrack track --prior MODEL.pca ...` for pca-motion model files
// (cmd_track.cpp dispatches here): sliding-window tracking with the PCA motion model (thesis
// ch. 4.2, 7.2.1.2). --mode full tracks style, phase and global pose; --mode mean-pose holds
// the style at the mean motion (the first step of ch. 4.4.3). --skeleton: the observed body's
// own bone lengths (a skeleton with the model's joint and DOF names). --phase-init key-postures
// or silhouettes (--silhouettes: the masks' leg width, thesis 4.3.4.1, fig. 4.14) starts the
// phases from the legs-together frames; --cues joints,silhouette / flow / stereo add the image terms
// (the GP tracker's, through psi(mu; x)).
#include <iostream>

#include "model_commands.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/track/silhouettes.h"

namespace priortrack::cli {

void track_pca_motion(const TrackArgs& a, const ImageCues& cues, const SilhouetteSequence* phase_masks) {
  pca::MotionPca model = pca::read_motion_pca(a.prior);
  if (!a.skeleton.empty()) {
    const Motion body = canonicalize_root(a.input.load(a.skeleton));
    model = pca::model_on_skeleton(model, body.skeleton);
  }
  const ObservationSequence obs = read_observations(a.obs);
  if (!a.sigma_e_per_view.empty())
    throw InvalidArgument("track: --sigma-e has " + std::to_string(a.sigma_e_per_view.size()) +
                          " values, one per view; a pca-motion prior tracks one view (--obs " + a.obs + "): give one value");
  pca::PcaTrackerOptions o;
  o.sigma_e = a.sigma_e;
  o.window = a.window;
  o.fix_coefficients = a.mode == "mean-pose";
  o.robust = a.robust == "huber" ? RobustLoss::Huber : a.robust == "cauchy" ? RobustLoss::Cauchy : RobustLoss::None;
  a.weights.apply(&o);
  // One view: the automatic weights (-1) are the GP tracker's single-view default.
  o.root_up_weight = TrackerOptions::single_view_default(a.root_up, 1);
  o.root_turn_weight = TrackerOptions::single_view_default(a.root_turn, 1);
  o.root_turn_cauchy = a.root_turn_cauchy;
  o.root_up_given_pose = !a.root_up_one_mean;
  if (!a.world_up.empty()) o.world_up = cli::parse_xyz(a.world_up, "--world-up", "(the world's up direction)");
  if (a.root_velocity > 0)
    throw InvalidArgument("track: the pca-motion tracker has the up and turn root terms, not --root-velocity-weight");
  if (a.phase_init != "linear") o.phase.method = pca::PhaseInitMethod::KeyPostures;
  if (a.phase_init == "silhouettes") {
    if (!phase_masks) throw InvalidArgument("track: --phase-init silhouettes needs --silhouettes DIR|VIDEO (the view's masks)");
    o.phase.leg_spread = silhouette_leg_widths(*phase_masks);
  }
  const pca::PcaTrackResult r = pca::track_pca(model, obs, cues, o, [](int t, int n, const pca::PcaFrameReport& f) {
    if ((t + 1) % 50 == 0 || t + 1 == n)
      std::cerr << "frame " << t + 1 << "/" << n << ": " << f.iterations << " iterations, cost " << f.cost << ", "
                << f.reprojection_px << " px\n";
  });
  save_motion(a.out, r.motion);
  if (!a.report.empty()) write_file_atomic(a.report, pca::pca_track_report_json(r, o) + "\n");
  ViewerInput view;
  view.motions.push_back({std::filesystem::path(a.out).filename().string(), r.motion, ""});
  view.observations = obs;
  view.title = "priortrack: " + view.motions.front().label + " (pca-motion prior)";
  const std::string page = write_track_view(a, view);
  std::cout << "tracked " << r.frames.size() << " frames with pca-motion (window " << o.window << "): " << r.fps() << " fps, "
            << r.mean_iterations() << " iterations/frame, " << 1000 * r.seconds_per_frame() << " ms/frame, cost/frame "
            << r.mean_cost() << ", failed " << r.failed_frames
            << (r.leading_frames > 0 ? "; nobody seen in the first " + std::to_string(r.leading_frames) +
                                           " frames: tracked from there, the frames before hold its pose"
                                     : std::string())
            << "\nwrote " << a.out << (page.empty() ? "" : " and " + page) << "\n";
}

}  // namespace priortrack::cli
