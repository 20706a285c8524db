// priortrack/track/tracker.h — sliding-window MAP tracking from 2D joint observations.
//
// State of frame t (thesis ch. 5.2, 6.2): global translation z_t (mm, world position of the
// root joint), global orientation o_t (a rotation: stored as a reference rotation Q_t and a
// rotation-vector increment phi_t, o_t = exp(phi_t) Q_t, re-centred after every solve — no
// Euler angles), pose y_t (the prior's reduced pose vector, PoseLayout) and latent x_t.
// At time t the window t..t+tau (tau + 1 = `window` frames) is optimised with the estimates
// at t-1 and t-2 held fixed (eqs. 5.20, 6.23), minimising (eq. 6.26; eq. 5.18 for SGPLVM)
//
//   F_t = sum_j sum_k c_jk rho(|P(p_k(phi_j)) - m_jk|^2 / sigma_e^2) / 2      (6.21, 5.17)
//       + sum_j |z_j - 2z_j-1 + z_j-2|^2 / (2 sigma_z^2)
//               + |log(o_j  (o_j-1 o_j-2^-1 o_j-1)^-1)|^2 / (2 sigma_o^2)      (6.23)
//       + [sgplvm, none] sum_j |y_j - 2y_j-1 + y_j-2|^2 / (2 sigma_y^2)        (5.22)
//       + [gp]  sum_j L(x_j, y_j)                                             (5.11, 6.24-6.25)
//       + [gpdm] lambda E_dyn(x_t..x_t+tau | x_t-1)                            (6.14-6.17)
//       + [silhouettes] sum_j sum_views w_s / N sum_i rho_C(e_ji / sigma_s) / 2    (O^fg/bg, 4.3.2)
//       + [stereo] sum_j w_3 / N sum_i rho_C(((h^b(p_ji) - C) / C) / sigma_3) / 2       (O^stereo, 4.14-4.15)
//       + [flow] sum_j sum_views w_c / N sum_i rho_C(|P(world_T_joint_j x_i) - m_ji| / sigma_c) / 2  (O^corr, 4.3.3)
//       + [learned priors] sum_j w_g |r_g(o_j)|^2 / 2 + w_w |r_w(o_j-1, o_j)|^2 / 2 + rho_C(w_v |r_v(o_j)|^2) / 2  (root terms, ch. 8.2)
//
// The root terms (track/root_direction_cost.h): a prior learned from motions carries how its
// root moved, leaned and turned in its own frame (motion/root_statistics.h). The up term keeps
// the world's up axis (world_up; automatic: the cameras' image-up) where the training pelvis
// saw it, Gaussian with the training spread, its mean predicted from each frame's pose by the
// prior's regression (root_up_given_pose: a training pelvis rolls and pitches with the legs,
// and one mean pulled that sway flat: held-out thesis9 walk 20.4 mm without the term, 21.2 with
// one mean, 19.8 with the regression; a track whose mean reprojection exceeds
// root_up_retry_ratio sigma_e is run again with the one mean, and the better-explaining run is
// kept: real single phone views lost the person more often with the predicted lean); the turn term holds the root's angular velocity
// near the training motion's (the smoothness term lets a constant spin go free), under a
// Cauchy loss (root_turn_cauchy, 3); both on by default with one view (several calibrated views
// fix the orientation themselves). The
// opt-in velocity term keeps the root's recent displacement along the body's forward direction
// (a walk or a run), under a Cauchy loss of scale root_velocity_cauchy. All of them only turn
// the body, never move the root, so that one camera's blindness to a lean towards it or a turn
// about the vertical does not let the body pitch or spin. The up term is Gaussian because
// under a Cauchy loss (scale 3) a left-out walk that had leaned 36 degrees away from the camera
// stayed there (the loss's pull fades far out): 159 mm against 57 Gaussian. Off for priors
// without the statistics (none, files learned before them, matrices); the velocity term also
// for motions without a direction (a punch).
//
// The foreground/background term (when silhouettes are given, track(prior, views, silhouettes,
// ...)): per tracked frame and view, silhouette_samples foreground pixels of the mask and
// silhouette_background_samples background pixels near it (the mask's bounding box grown by
// half its size) are drawn once (fixed seed); e is the 3D distance (mm) between a foreground
// pixel's line of sight and the volumetric body (0 when the ray meets it), or how deep a
// background pixel's ray goes into the body; rho_C the Cauchy loss (scale 1, in units of
// sigma_s). The body is default_body_volume of the tracked skeleton (rescaled by the estimated
// proportions in the final pass). track/silhouette_cost.h has the details.
//
// The stereo term (when 3D clouds are given, ImageCues::stereo, track/stereo_clouds.h): per
// tracked frame, up to stereo_points points of the frame's clouds (all rigs pooled, drawn in a
// fixed-seed order) that lie within stereo_gate_mm of the frame's predicted root position; each
// point's residual is the field of the body part it is attached to minus the level (eq. 4.14),
// relative to the level; far points cost a constant and pull nothing (outliers), rho_C damps the
// rest. track/stereo_cost.h has the details. Frames without 2D joints are tracked from the
// image terms and the prior alone (the first window needs joints for the initialisation).
//
// The correspondence (optical-flow) term (when video frames are given, ImageCues::frames,
// track/frames.h): when the window that starts at tracked frame j is solved, frame j-1's estimate
// is final; the body at that estimate is projected into each view, up to flow_points textured
// pixels inside one body part are followed from frame j-1's image into frame j's by pyramidal
// Lucas-Kanade with a forward-backward check (points that fail it are dropped), back-projected
// through the body's depth image to surface points x_i fixed in their metaball joint's frame,
// and frame j pays the distance (px) between their reprojection and where LK found them, rho_C
// in units of sigma_c. The matches are made once per frame pair and enter frame j's last solve
// (the window starting at j), so the term never pulls on frame j-1, which is fixed.
// track/flow_cost.h and track/flow_matching.h have the details.
//
// with c_jk the observation confidence, rho a robust loss (identity by default), lambda = 0.5
// (ch. 6.2). Least squares (Ceres Levenberg–Marquardt, analytic Jacobians): the non-square
// parts D/2 ln sigma^2(x) and lambda d/2 ln|C| are written as residuals sqrt(2 (v - v_min))
// with v_min their lower bound (sigma^2 >= 1/beta3; C >= I/alpha4), which changes F only by a
// constant. MeanPose mode (perfect reconstruction, end of ch. 6.2) drops y and uses
// y = mu_Y(x), so L reduces to D/2 ln sigma^2(x) + |x|^2/2.
//
// Algorithm 1 (ch. 6.2) initialises each new frame t+tau with the mean predictions
// x = mu_X(x_t+tau-1), y = mu_Y(x) (GPDM; SGPLVM: y = 2y_-1 - y_-2, x = arg min L(x, y),
// ch. 5.2.3), g = 2g_-1 - g_-2, then alternates "latents only" and "all" solves. Frames with
// no observation are predicted by the prior (fig. 6.9). The first window is initialised from
// a given motion or automatically: per training pose, the global pose that best reprojects
// onto the first frame's joints (scale from the 2D spread, facing by a yaw search), keeping
// the training poses that best project onto the first tau + 1 frames (ch. 5.2.3).
// When the observations are faster than the prior's training rate, only every k-th frame is
// tracked (k = round(obs fps / prior fps)) and the frames between are interpolated (slerp).
//
// Defaults that fit the data (a new person, unknown noise). With sigma_e = 0 (automatic),
// estimate_proportions or an automatic silhouette sigma_s, tracking takes two passes:
//   1. a pass with sigma_e_0 = the given sigma_e, or track_noise_px() of the observations
//      (track/noise_estimate.h; several views: their mean), clamped to [sigma_e_min, sigma_e_max];
//   2. sigma_e = residual_noise_px() of pass 1's residuals (clamped likewise) when automatic.
//      With several views sigma_e is per view (each camera its own noise model,
//      m_v = P_v(p) + n_v, n_v ~ N(0, sigma_v^2 / c I_2), so that a sharp camera is not drowned
//      by a noisy one): pass 1 takes for each view the larger of the mean track noise and the
//      view's triangulation_noise_px() (the views' own consistency, which also sees detector
//      errors too slow for the track noise), pass 2 each view's residual noise (a view with
//      fewer than 20 residuals takes the all-views estimate); TrackResult::sigma_e is then
//      the views' mean and sigma_e_per_view has each;
//      the body proportions (body/proportions.h: global scale + segment factors, left/right
//      symmetric, regularised toward the prior's skeleton) from a batch over up to
//      proportion_frames frames of pass 1 (src/track/proportion_fit.h);
//      with estimate_style (GP priors, Full mode), the mean of y_t - mu_Y(x_t) over pass 1 shifts
//      the pose prior's mean for pass 2 (the person's consistent deviation from the training
//      subjects);
//      with silhouettes and silhouette_sigma_mm = 0 (automatic, track/image_term_options.h),
//      sigma_s = silhouette_noise_mm() of pass 1's silhouette residuals (clamped);
//   3. the final pass on the rescaled skeleton with that sigma_e, its first window started from
//      pass 1's states there (not from a second automatic initialisation, whose outcome changed
//      with the new sigma_e: on the real four-view capture some per-view noise settings started
//      the final pass 110 px off). The result's motion is on the
//      rescaled skeleton (its BVH carries the proportions) and TrackResult reports both.
// The priors stay in joint angles, so they apply to the rescaled skeleton unchanged.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <span>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/body/proportions.h"
#include "priortrack/motion/motion.h"
#include "priortrack/track/frames.h"
#include "priortrack/track/image_term_options.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/silhouettes.h"
#include "priortrack/track/stereo_clouds.h"
#include "priortrack/track/tracking_prior.h"

namespace priortrack {

enum class TrackMode : unsigned char { Full, MeanPose };
enum class RobustLoss : unsigned char { None, Huber, Cauchy };

/// The image terms' settings (silhouette, stereo and flow; track/image_term_options.h) are
/// inherited, shared with the PCA motion tracker (pca/pca_tracker.h).
struct TrackerOptions : ImageTermOptions {
  /// px, image noise; 0 = estimated from the observations (see above). Thesis: eq. 6.21: 10;
  /// ch. 5: 3; synthetic 7.2.1: 1 and 10.
  double sigma_e = 0.0;
  double sigma_e_min = 0.5;   ///< px, bounds of the automatic estimate
  double sigma_e_max = 30.0;
  /// px, one image noise per view (several cameras, in the views' order), replacing sigma_e for
  /// that view's joints: cameras differ in resolution, distance and detector quality. Empty:
  /// sigma_e for every view. Given, it is used as it is (no automatic estimate).
  std::vector<double> sigma_e_per_view;
  /// sigma_e_per_view[view] when given, else sigma_e.
  double sigma_e_of_view(size_t view) const { return view < sigma_e_per_view.size() ? sigma_e_per_view[view] : sigma_e; }
  /// Estimate the tracked person's proportions (the skeleton is a starting guess); false keeps
  /// the prior's (or --skeleton's) skeleton as given.
  bool estimate_proportions = true;
  double proportion_sigma_scale = 0.03;    ///< prior sd of the global log scale (see proportion_fit.h)
  double proportion_sigma_segment = 0.10;  ///< prior sd of each segment's log length factor
  int proportion_frames = 60;              ///< frames of pass 1 in the proportion batch
  /// With the proportions, also correct where the observed hip, shoulder, neck, head and chest
  /// keypoints' joints sit on the body (a 3D change of the joint's rest offset, mm, in its
  /// parent's frame, prior sd keypoint_offset_sigma_mm): a detector's keypoints (an OpenPose
  /// hip, neck or shoulder) are not a mocap skeleton's joint centres. -1: only with two or more views, where the keypoints
  /// are pinned in 3D, that see both hips and both shoulders (without the torso's corners the
  /// chest, head and shoulder offsets trade against the torso's length and the global scale);
  /// 0: never; 1: always (one view leaves them to the prior along the depth).
  int keypoint_offsets = -1;
  double keypoint_offset_sigma_mm = 25.0;
  /// Refine each view's focal length (fx and fy by one factor a_v, principal point kept) in the
  /// calibration batch with the proportions; pass 2 and the result use the refined cameras
  /// (TrackResult::focal_scale). For a camera guessed from the image size
  /// (calibration/calibration.h), whose field of view is only a guess. Off by default: with one
  /// view the focal length trades against the person's distance and size, so only perspective
  /// (the body's depth extent against its distance) and the prior's bone lengths pin it; a
  /// calibration is always better. Prior: log a_v ~ N(0, focal_sigma_log^2).
  bool refine_focal = false;
  double focal_sigma_log = 0.3;
  /// GP priors, Full mode: shift the pose prior's mean mu_Y(x) by the person's mean deviation
  /// from it in pass 1 (the mean of y_t - mu_Y(x_t)), so that a consistent style (posture, arm
  /// carriage) is not pulled back to the training subjects' in every frame.
  bool estimate_style = true;
  int window = 3;            ///< tau + 1 (the thesis uses tau = 2)
  TrackMode mode = TrackMode::Full;
  RobustLoss robust = RobustLoss::None;
  double robust_scale_px = 0.0;   ///< 0: 3 sigma_e
  /// GP priors, Full mode, per-joint pose blocks (pose_pieces; the whole-block solver and the
  /// proportion batch keep the Gaussian prior): > 0 puts each joint's whitened pose-prior
  /// residuals under a Cauchy loss of this scale, rho(s) = c^2 log(1 + s / c^2) (a robust prior
  /// term, issue 9: a joint far from the prior's prediction, as in another person's or a
  /// stylised motion, costs about the log of its distance instead of its square, so it does not
  /// drag the other joints and the latent off). 0: the Gaussian prior of the thesis.
  /// -1 (default): 3 (quadratic within about 3 standard deviations) for priors with dynamics
  /// (GPDM, B-GPDM), whose dynamics hold the latent trajectory while a joint strays; 0 for the
  /// SGPLVM, whose pose term is its only hold on the pose (robust, it lost accuracy on the
  /// thesis protocol: docs/results/track.md).
  double robust_prior_scale = -1.0;
  /// The scale used with `prior` (resolves -1).
  double robust_prior_scale_for(bool has_dynamics) const {
    return robust_prior_scale >= 0 ? robust_prior_scale : (has_dynamics ? 3.0 : 0.0);
  }
  double dynamics_lambda = 0.5;   ///< annealing exponent of the dynamics (ch. 6.2)
  /// Further annealing when the learned dynamics are overconfident: the exponent is lowered to
  /// min(dynamics_lambda, sigma_X,noise^2 / (r * s)^2) with s the median training latent step and
  /// r this ratio, so that the tracked latent may move r steps per frame away from the mean
  /// prediction at the cost of one unit of (annealed) energy. GPDM learning has no minimum in
  /// its dynamics hyperparameters (gp/gpdm.h) and ends with a noise far below the step size;
  /// with such models the thesis's fixed lambda = 0.5 forbids the speed changes it is meant to
  /// allow (ch. 6.2). 0 disables (plain lambda).
  double dynamics_step_ratio = 0.25;
  /// Weights of the root-direction terms (1: the training statistics' own Gaussian; 0: off).
  /// Velocity: 0 by default (measured on the issue-9 cases it moved the errors both ways,
  /// docs/results/generalise.md). Up: -1 (default) is 1 with one view and 0 with several,
  /// whose calibrated geometry fixes the tilt (on the real 4-view capture the term cost 1.4 mm
  /// with the lab's true up and 8.5 mm with the phones' image-up).
  double root_velocity_weight = 0.0;
  double root_up_weight = -1.0;
  /// Weight of the turn term (track/root_direction_cost.h make_root_turn_cost): the root's
  /// angular velocity against the training motion's, under a Cauchy loss of scale
  /// root_turn_cauchy (whitened units). Same automatic rule as up.
  double root_turn_weight = -1.0;
  /// 3: quadratic within three training standard deviations, logarithmic beyond, so that a
  /// turn the training motion never made (or the correction of a wrong initial facing) stays
  /// possible. Gaussian, a balance prior (0.6 degrees per frame) held four real phone views in
  /// their initial facing and two of them failed (reprojection 90 px). At 1 (before), a walk
  /// seen from the side could turn round in 25 frames to explain legs whose latent phase
  /// stalled (the left-out iClone subject 07 with every walk cycle of the others in its prior:
  /// 86.6 mm, 64.6 at 3; docs/results/generalise.md).
  double root_turn_cauchy = 3.0;
  double root_turn_min_sd = 0.01;       ///< rad per model frame: floor of its standard deviations
  /// root_turn_weight with -1 resolved for `views` views.
  double root_turn_weight_for(size_t views) const { return single_view_default(root_turn_weight, views); }
  /// root_up_weight with -1 resolved for `views` views.
  double root_up_weight_for(size_t views) const { return single_view_default(root_up_weight, views); }
  /// `weight`, or for -1: 1 with one view, 0 with several.
  static double single_view_default(double weight, size_t views) { return weight >= 0 ? weight : (views >= 2 ? 0.0 : 1.0); }
  double root_velocity_cauchy = 3.0;    ///< the velocity term's Cauchy scale (whitened units)
  double root_velocity_min_sd = 2.0;    ///< mm per model frame: floor of the velocity's standard deviations
  double root_up_min_sd = 0.03;         ///< floor of the up vector's standard deviations (about 1.7 degrees)
  /// The up term's mean follows the pose (TrackingPrior::root_up_given_pose, when the model has
  /// it): a training pelvis rolls and pitches with the legs within each cycle, and one mean
  /// pulls the sway flat where the image says little. The pose is each frame's estimate when
  /// its window starts. False: the one training mean (root_up).
  bool root_up_given_pose = true;
  /// With root_up_given_pose: a track whose mean reprojection exceeds this many sigma_e (it
  /// does not explain its images: a lost person, a flipped facing) is tracked again with the
  /// one training mean, and the run with the lower mean reprojection is kept. Real single phone
  /// views (docs/results/video.md) lost the person more often with the pose-predicted lean; a
  /// track that fits its images is never rerun. 0: never.
  double root_up_retry_ratio = 3.0;
  /// The tracking world's up axis for the up term and the initial facing search; zero
  /// (default): the cameras' mean image-up axis (level cameras).
  Eigen::Vector3d world_up = Eigen::Vector3d::Zero();
  double sigma_z = 20.0;     ///< mm per frame^2, global translation acceleration (eq. 6.23)
  double sigma_o = 0.05;     ///< rad per frame^2, global rotation acceleration
  double sigma_y = 0.2;      ///< rad per frame^2, pose acceleration (none, sgplvm; eq. 5.22)
  /// `iter` of Algorithm 1: each window solve alternates a latents-only solve and a solve of
  /// the whole state this many times, then solves the latents alone once more. 0: one solve of
  /// the whole state. Algorithm 1's full step is over phi (global pose, pose) with the latents
  /// held; here it moves the latents too, which makes the latents-only steps redundant: on the
  /// synthetic walks (docs/results/scale.md) 0 and 1 give the same errors within 0.5 mm at
  /// 1.4x the speed.
  int alternations = 0;
  /// Full mode without the volume image terms: one parameter block per joint of y in the window
  /// solves and the proportion batch, with a sparse Cholesky (track/pose_pieces.h; the same
  /// steps, cost about linear in D instead of cubic). false: y as one block (the earlier path:
  /// the Schur solver for GPDM priors, dense normal equations otherwise).
  bool pose_pieces = true;
  int max_solver_iterations = 30;  ///< Levenberg–Marquardt iterations per solve
  /// Relative cost decrease that ends a solve. Loose on purpose: windows overlap, so every frame
  /// is refined in tau + 1 windows; on the synthetic benchmark 1e-2 gives the same errors as
  /// 1e-4 (within 0.1 mm) in half the iterations.
  double function_tolerance = 1e-2;
  bool joint_limits = true;  ///< `none` prior: bound native angles by the skeleton's limits
  /// How the limits bind, radians: past a limit by joint_limit_sigma costs one unit, a soft
  /// wall (track/joint_limit_cost.h) that Levenberg-Marquardt steps see; 0: Ceres' parameter
  /// bounds (steps projected onto the box).
  double joint_limit_sigma = 0.02;
  int frame_step = 0;        ///< track every k-th frame; 0 = from the frame rates
  /// With k > 1, each tracked frame uses the observations of the 2k + 1 frames around it (a
  /// local quadratic per joint track, evaluated at the frame) instead of its own only, so no
  /// observation is thrown away; false keeps the tracked frames' own measurements.
  bool pool_observations = true;
  /// Initial frames: the truth (its first `window` frames' root pose and joint angles), else
  /// the automatic initialisation.
  std::optional<Motion> initial_motion;
  int init_candidates = 120; ///< training poses tried by the automatic initialisation
  bool IsValid(std::string* error) const;
};

struct FrameReport {
  int iterations = 0;          ///< solver iterations of the window that starts at this frame
  double seconds = 0.0;
  double cost = 0.0;           ///< F_t at the final solve of the window starting at this frame
  double reprojection_px = 0;  ///< mean distance of the observed joints (0 when none observed)
  int observed = 0;            ///< observed joints in the frame
  bool tracked = true;         ///< false: interpolated between tracked frames
  bool failed = false;         ///< a solve failed or gave a non-finite state (prediction kept)
  std::string message;
  /// F_t split by term (they sum to `cost`): the 2D joints, the silhouettes, the stereo clouds, the flow, and the rest
  /// (smoothness, pose prior, dynamics).
  double joint_cost = 0.0;
  double silhouette_cost = 0.0;
  double stereo_cost = 0.0;
  int stereo_points = 0;       ///< cloud points in the term of this frame
  double flow_cost = 0.0;
  int flow_points = 0;         ///< correspondences in the term of this frame (all views)
  double prior_cost = 0.0;
};

struct TrackResult {
  Motion motion;                  ///< on the prior's skeleton (rescaled by `proportions`), one frame per observation frame
  Eigen::MatrixXd latent;         ///< frames x d (empty for `none`)
  std::vector<FrameReport> frames;
  double seconds = 0.0;           ///< wall time of tracking (initialisation included)
  double init_seconds = 0.0;
  int failed_frames = 0;
  int frame_step = 1;
  double sigma_e = 0.0;           ///< px, used by the final pass (several views: their mean)
  double sigma_e_first = 0.0;     ///< px, used by the first pass (two-pass runs; several views: their mean)
  std::vector<double> sigma_e_per_view;        ///< px, per view, used by the final pass
  std::vector<double> sigma_e_first_per_view;  ///< px, per view, used by the first pass
  double silhouette_sigma_mm = 0.0;        ///< sigma_s used by the final pass, mm (0: no silhouettes)
  double silhouette_sigma_first_mm = 0.0;  ///< sigma_s used by the first pass, mm
  double silhouette_rms_mm = 0.0;          ///< RMS of the final pass's silhouette residuals e, mm
  int passes = 1;                 ///< 1, 2 (calibration + final), 3 (refine_focal: pass 1 again on the refined cameras)
  BodyProportions proportions;    ///< estimated (identity when not estimated)
  /// The calibration batch that estimated the proportions (and keypoint offsets): frames in it,
  /// solver iterations, its cost before and after, and whether the solver converged (false: it
  /// stopped at its iteration limit, or failed and the prior's skeleton was kept). Zero when no
  /// batch ran.
  struct CalibrationBatch {
    int frames = 0;
    int iterations = 0;
    double initial_cost = 0.0, final_cost = 0.0;
    bool converged = false;
  } proportion_batch;
  std::array<bool, kNumBodySegments> proportions_estimated{};  ///< segments the observations delimited
  /// Keypoint joints whose rest offset was corrected (the joint's name, the change in mm in its
  /// parent's frame; already in `motion`'s skeleton). Empty when not estimated.
  std::vector<std::pair<std::string, Eigen::Vector3d>> keypoint_offsets;
  double calibration_seconds = 0; ///< first pass + estimation
  int views = 1;                  ///< cameras whose observations were tracked together
  Eigen::VectorXd style_offset;   ///< the mean shift of mu_Y applied (empty: none)
  /// refine_focal: each view's focal scale a_v (view order; pass 2 tracked with fx a_v, fy a_v).
  /// Empty when not refined.
  std::vector<double> focal_scale;
  /// The up term's retry (TrackerOptions::root_up_retry_ratio) ran; root_up_one_mean: its run
  /// with the one training mean explained the images better and is this result.
  bool root_up_retried = false;
  bool root_up_one_mean = false;
  /// Frames at the start in which the views together saw fewer than 3 joints of the skeleton (a
  /// person not yet in the picture): tracking began after them, and they hold the first tracked
  /// frame's state (FrameReport::tracked false). 0 with `initial_motion`, which starts at frame 0.
  int leading_frames = 0;
  double fps() const { return seconds > 0 ? frames.size() / seconds : 0.0; }
  double mean_iterations() const;
};

/// Called after every tracked frame: (frame, frames in total, report).
using TrackProgress = std::function<void(int, int, const FrameReport&)>;

/// Tracks from the first frame whose views together observe 3 joints of the prior's skeleton
/// (TrackResult::leading_frames); InvalidArgument naming the observation files when none does.
TrackResult track(const TrackingPrior& prior, const ObservationSequence& observations, const TrackerOptions& options,
                  const TrackProgress& progress = {});

/// Several calibrated cameras at once (thesis ch. 4.4): the observation term is summed over the
/// views, each projected by its own camera (ObservationSequence::camera, a common world frame)
/// and weighted by its own confidences; one body, so the result is in the cameras' world frame
/// (mm when the calibration is). The views must have the same frames and rate (InvalidArgument
/// naming both files otherwise). One view is the monocular tracker above.
TrackResult track(const TrackingPrior& prior, std::span<const ObservationSequence> views, const TrackerOptions& options,
                  const TrackProgress& progress = {});

/// With silhouettes: `silhouettes` is empty (no image term, as above) or holds one sequence per
/// view, in the views' order; a sequence with no frame leaves that view out of the term, the
/// others must have one mask per frame of the camera's size (check_silhouettes; InvalidArgument
/// naming the file otherwise).
TrackResult track(const TrackingPrior& prior, std::span<const ObservationSequence> views,
                  std::span<const SilhouetteSequence> silhouettes, const TrackerOptions& options,
                  const TrackProgress& progress = {});

/// The image terms besides the 2D joints.
struct ImageCues {
  /// Empty, or one sequence per view in the views' order (as above).
  std::span<const SilhouetteSequence> silhouettes;
  /// 3D clouds in the views' world frame, any number of sources (rigs); each one cloud per
  /// observation frame (check_stereo_clouds; InvalidArgument naming the file otherwise).
  std::span<const StereoSequence> stereo;
  /// Grey video frames for the correspondence term: empty, or one sequence per view in the
  /// views' order (a sequence with no frame leaves that view out); frame f is observation frame
  /// f (check_grey_frames: the camera's size, at least one frame per observation frame;
  /// InvalidArgument naming the video otherwise).
  std::span<const GreyFrames> frames;
};
TrackResult track(const TrackingPrior& prior, std::span<const ObservationSequence> views, const ImageCues& cues,
                  const TrackerOptions& options, const TrackProgress& progress = {});

/// REPORT.json: fps, seconds, frames, failed_frames, iterations per frame, time per frame,
/// cost per frame (and per-frame arrays).
std::string track_report_json(const TrackResult& result, const TrackingPrior& prior, const TrackerOptions& options);

}  // namespace priortrack
