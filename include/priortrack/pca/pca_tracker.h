// priortrack/pca/pca_tracker.h — monocular tracking with the PCA motion model (thesis ch. 4.2,
// 4.3, 4.4.3; results in ch. 7.2.1.2, figs. 7.27-7.30).
//
// State of the window t .. t+tau (eq. 4.6):
//     phi_t = [x, mu_t:t+tau, g_t:t+tau],   g_j = (z_j, o_j)
// x (d coefficients, shared by the window), the phase mu_j per frame and the root's global
// pose g_j per frame: z_j the world position of the root joint (mm) and o_j its world rotation,
// o_j = exp(phi_j) Q_j with a per-frame reference rotation Q_j and a rotation-vector increment
// phi_j re-centred after every solve (no Euler angles). The pose of frame j is
// psi(mu_j; x) = Theta_0(mu_j) + sum_i x_i Theta_i(mu_j) (pca/motion_pca.h) decoded by the
// model's pose layout, so the joints' world positions p_k(x, mu_j, g_j) follow by forward
// kinematics (body/kinematics.h).
//
// Energy (eq. 4.8), written as 1/2 sum of squared residuals for Levenberg–Marquardt:
//   F_t = sum_j sum_k c_jk rho(|P(p_k) - m_jk|^2 / sigma_e^2) / 2                    (O^joint, 4.3.1)
//       + sum_j |z_j - z^_j|^2 / (2 sigma_z^2) + |log(o_j o^_j^-1)|^2 / (2 sigma_o^2)
//       + sum_j (mu_j - mu^_j)^2 / (2 sigma_mu^2)
//       + sum_i (x_i - x^_i)^2 / (2 sigma_x^2 lambda_i)
//       + sum_j (mu_j - mu_j-1 - r_j)^2 / (2 (s_r r_j)^2)        [phase-rate prior, see below]
//       [+ sum_i x_i^2 / (2 sigma_p^2 lambda_i)   optional subspace-Gaussian prior]
// with the zero-acceleration predictions z^_j = 2 z_j-1 - z_j-2, o^_j = o_j-1 o_j-2^-1 o_j-1,
// mu^_j = 2 mu_j-1 - mu_j-2 (frames t-1, t-2 fixed at their estimates; inside the window the
// neighbours are variables), x^ the previous window's coefficients. The thesis's gammas are
// 1 / sigma^2 here so that every weight has a unit (px, mm, rad, phase, Mahalanobis units:
// the coefficient term is scaled per component by 1 / lambda_i, as d_m of eq. 4.18 weighs
// components by their eigenvalues). rho is the identity, Huber or Cauchy (per joint), c_jk the
// joint's confidence; missing joints have no term. Joints are matched to the skeleton through
// the observation's joint set (body/joint_sets.h).
//
// Phase-rate prior (not in the thesis): the zero-acceleration term keeps whatever phase
// velocity the first frames settle on, and where the phase is weakly observed (few joints, or
// near a heel strike, where the legs turn and d psi / d mu is small) the optimiser trades phase
// for style: with the 6 thesis9 points of a legs-only body the phase stalls and the style runs
// away within 20 frames. A weak first-order term pulls each increment towards r_j, the
// increment of the initial phase sequence (one cycle per model mean duration), with standard
// deviation s_r r_j (phase_rate_sigma = s_r, relative; 0 disables it).
//
// Jacobians, analytic by the chain rule of eq. 4.9: d r / d x_i = (d r / d psi) Theta_i(mu),
// d r / d mu = (d r / d psi) d psi / d mu with the exact spline derivative of the phase model,
// and d r / d psi, d r / d z, d r / d phi from the generalised kinematic Jacobian (the track
// area's observation cost, shared with the GP tracker); tested against central differences.
//
// After each window only frame t is kept (its g_t, mu_t, and the window's x); the next window
// starts from the previous solution and extrapolates the new last frame at zero acceleration
// (the phase advancing like the initial phase sequence). Initialisation (ch. 4.3.4): x = 0 (the
// mean motion), mu_t from pca/phase_init.h, and the first frame's global pose either from a
// given motion (the truth's frame-0 root, as the thesis places the root by hand) or
// automatically: for each phase candidate and each of `yaw_candidates` headings about the
// model's up axis, the root orientation of the training cycles is turned by the heading, the
// depth set from the ratio of the 3D to the 2D joint spread, and (z, o) fitted to the first
// window's joints with the mean motion; the lowest cost wins.
//
// Recognition fit (ch. 4.4.3): "First, the normalized time mu_t and the global motion g_t are
// optimized frame by frame, assuming a constant style equal to the mean motion Theta_0 ... In
// the global fit, the normalized time and global motion parameters are allowed to vary in
// every frame, but only one set of subspace coefficients is used to represent the entire
// motion sequence" — fit_sequence(): tracking with x fixed at 0, then one Levenberg–Marquardt
// problem over every frame with a single x (window tau + 1 = T).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "priortrack/motion/motion.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/phase_init.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/image_term_options.h"
#include "priortrack/track/stereo_clouds.h"
#include "priortrack/track/tracker.h"

namespace priortrack::pca {

/// The image terms (silhouette, stereo, flow: track/image_term_options.h) are the GP tracker's,
/// with its defaults and checks, through psi(mu; x) like the joints; they run when their
/// evidence is given (track_pca with ImageCues).
struct PcaTrackerOptions : ImageTermOptions {
  double sigma_e = 0.0;         ///< px; 0 = automatic (two passes, track/noise_estimate.h); thesis: 10, synthetic 1
  double sigma_e_min = 0.5;     ///< px, bounds of the automatic estimate
  double sigma_e_max = 30.0;
  int window = 3;               ///< tau + 1 (thesis: 3 and 5)
  RobustLoss robust = RobustLoss::None;
  double robust_scale_px = 0;   ///< 0: 3 sigma_e
  double sigma_z = 20.0;        ///< mm per frame^2
  double sigma_o = 0.05;        ///< rad per frame^2
  double sigma_mu = 0.002;      ///< phase per frame^2 (a 120 Hz walk advances ~0.008 per frame)
  double sigma_x = 0.3;         ///< change of x between windows, in units of sqrt(lambda_i)
  double prior_sigma = 1.0;     ///< > 0: Gaussian prior x_i ~ N(0, prior_sigma^2 lambda_i); 0 = off
  double phase_rate_sigma = 0.1;   ///< relative std of the phase increment around the initial rate; 0 = off
  int max_iterations = 15;      ///< per window ("less than 15 for all experiments", ch. 4.2.2)
  PhaseInitOptions phase;
  std::optional<Motion> initial_motion;        ///< frame-0 root pose (and phase is still searched)
  std::optional<Eigen::VectorXd> initial_coefficients;  ///< default 0: the mean motion
  bool fix_coefficients = false;               ///< x held at its initial value (ch. 4.4.3 step 1)
  int yaw_candidates = 8;
  // The root terms (track/root_direction_cost.h), from the training root's statistics in the
  // model file (MotionPca::root_statistics; files learned before have none and the terms stay
  // off): up keeps the world's up axis where the training pelvis saw it (Gaussian), turn holds
  // the root's rate of turn near the training motion's (Cauchy of scale root_turn_cauchy), as
  // for the GP tracker with one view (TrackerOptions says why). 0 switches a term off.
  double root_up_weight = 1.0;
  double root_turn_weight = 1.0;
  double root_turn_cauchy = TrackerOptions{}.root_turn_cauchy;
  double root_up_min_sd = TrackerOptions{}.root_up_min_sd;
  double root_turn_min_sd = TrackerOptions{}.root_turn_min_sd;
  /// The up term's mean from each frame's pose (TrackerOptions::root_up_given_pose).
  bool root_up_given_pose = TrackerOptions{}.root_up_given_pose;
  /// The world's up axis for the up term; zero (default): the camera's image-up axis.
  Eigen::Vector3d world_up = Eigen::Vector3d::Zero();
  bool IsValid(std::string* error) const;
};

struct PcaFrameReport {
  int iterations = 0;          ///< LM iterations of the window that starts at this frame
  double seconds = 0;
  double cost = 0;             ///< final F_t of that window
  double reprojection_px = 0;  ///< mean image distance of the frame's observed joints
  int observed = 0;
  int stereo_points = 0;       ///< cloud points in the term of this frame
  int flow_points = 0;         ///< correspondences in the term of this frame
  double joint_cost = 0;       ///< the final solve's joint term of this frame
  double silhouette_cost = 0;  ///< ... its silhouette term
  double flow_cost = 0;        ///< ... its correspondence term
  bool failed = false;         ///< the solve failed or went non-finite: the prediction was kept
  std::string message;
};

struct PcaTrackResult {
  Motion motion;                       ///< model skeleton, one frame per observation frame
  Eigen::MatrixXd coefficients;        ///< frames x d: the x of the window that kept the frame
  std::vector<double> phase;           ///< mu_t (unwrapped for cyclic models)
  std::vector<double> initial_phase;   ///< the chosen initial mu_t
  std::vector<PcaFrameReport> frames;
  double seconds = 0;                  ///< wall time, initialisation included
  double init_seconds = 0;
  int failed_frames = 0;
  double sigma_e = 0;                  ///< px, used (the estimate when automatic)
  double silhouette_sigma_mm = 0;      ///< sigma_s used by the final pass, mm (0: no silhouettes)
  double silhouette_sigma_first_mm = 0;  ///< sigma_s used by the first pass, mm
  double silhouette_rms_mm = 0;        ///< RMS of the final pass's silhouette residuals e, mm
  bool root_up_term = false;           ///< the up term ran (weight > 0 and the model has the statistics)
  bool root_turn_term = false;         ///< the turn term ran
  /// Frames at the start with fewer than 3 observed joints of the model's skeleton (a person not
  /// yet in the picture): tracking began after them; they hold the first tracked frame's state.
  int leading_frames = 0;

  double fps() const { return seconds > 0 ? frames.size() / seconds : 0.0; }
  double mean_iterations() const;
  double mean_cost() const;
  double seconds_per_frame() const { return frames.empty() ? 0.0 : seconds / frames.size(); }
};

using PcaTrackProgress = std::function<void(int frame, int frames, const PcaFrameReport&)>;

/// Tracks the observations (thesis ch. 4.2), from the first frame that observes 3 joints of the
/// model's skeleton (PcaTrackResult::leading_frames). Throws InvalidArgument for invalid options,
/// an observation without frames or without such a frame, or a skeleton that shares no keypoint
/// with the observations.
PcaTrackResult track_pca(const MotionPca& model, const ObservationSequence& observations,
                         const PcaTrackerOptions& options, const PcaTrackProgress& progress = {});

/// With 3D clouds (thesis ch. 4.4.2: the PCA motion model fitted to stereo data): the stereo
/// term O^stereo (eq. 4.14, track/stereo_cost.h) of each frame's gated cloud points joins
/// the window energy, through psi(mu; x) like the joints. `stereo`: any number of sources, each
/// one cloud per observation frame (check_stereo_clouds). Frames without joints are tracked
/// from the clouds (the initialisation still needs the first frames' joints).
PcaTrackResult track_pca(const MotionPca& model, const ObservationSequence& observations,
                         std::span<const StereoSequence> stereo, const PcaTrackerOptions& options,
                         const PcaTrackProgress& progress = {});

/// With image cues (one view): `cues.silhouettes` empty or one sequence (the foreground/background
/// term O^fg/bg, track/silhouette_cost.h, on each frame's pixel samples), `cues.frames` empty or
/// one sequence (the correspondence term O^corr, track/flow_cost.h: the body of frame t - 1 at
/// its final estimate, its textured pixels followed into frame t, track/flow_matching.h),
/// `cues.stereo` as above. Each is checked against the view (check_silhouettes,
/// check_grey_frames, check_stereo_clouds; InvalidArgument naming the file otherwise).
PcaTrackResult track_pca(const MotionPca& model, const ObservationSequence& observations, const ImageCues& cues,
                         const PcaTrackerOptions& options, const PcaTrackProgress& progress = {});

struct SequenceFit {
  Eigen::VectorXd coefficients;   ///< the one x of the whole sequence
  PcaTrackResult track;           ///< motion, phases and global poses of the global fit
  PcaTrackResult mean_track;      ///< step 1: tracking with the mean motion
  double cost = 0;                ///< final F of the global fit
  int iterations = 0;
  double seconds = 0;
};

/// Ch. 4.4.3 global fit. `max_iterations` for the global LM problem.
SequenceFit fit_sequence(const MotionPca& model, const ObservationSequence& observations,
                         const PcaTrackerOptions& options, int max_iterations = 50);

/// REPORT.json: model_type, window, sigma_e, frames, fps, seconds, init_seconds,
/// seconds_per_frame, iterations_per_frame, cost_per_frame, failed_frames, cost_terms_per_frame
/// (joints, silhouette, flow: the final solve's terms of each frame, averaged) and per-frame
/// arrays (iterations, cost, seconds, phase, reprojection_px, joint_cost, silhouette_cost,
/// flow_cost, flow_points, stereo_points, coefficients).
std::string pca_track_report_json(const PcaTrackResult& result, const PcaTrackerOptions& options);

/// The initialisation of track_pca(): the chosen initial phase sequence and frame-0 global
/// pose (world_R_root, world_p_root in mm), and the fit cost that chose them. Shared with the
/// particle filter so that both start from the same state.
struct InitialState {
  std::vector<double> phase;
  Eigen::Matrix3d world_R_root = Eigen::Matrix3d::Identity();
  Eigen::Vector3d world_p_root = Eigen::Vector3d::Zero();
  double cost = 0;
};
InitialState initial_state(const MotionPca& model, const ObservationSequence& observations,
                           const PcaTrackerOptions& options);

/// A copy of the model on another skeleton with the same joint and DOF names (e.g. the
/// observed subject's own bone lengths).
MotionPca model_on_skeleton(const MotionPca& model, const Skeleton& skeleton);

}  // namespace priortrack::pca
