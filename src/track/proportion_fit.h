// src/track/proportion_fit.h — body proportions of the tracked person from a first tracking
// pass (track/tracker.h, TrackerOptions::estimate_proportions). Private to src/track.
//
// Given the frames of a first pass, a batch problem over up to `max_frames` of them (evenly
// spread, each with at least 4 observed joints) refines every frame's global pose (z, phi),
// pose y (and latent x) together with the shared log proportions l (track/body_model.h):
//
//   E(l, {g_f, y_f, x_f}) = sum_f sum_k c_fk rho(|P(p_k(g_f, y_f; l)) - m_fk|^2 / sigma_e^2) / 2
//                         + sum_f L(x_f, y_f)                       (the prior's pose term, GP priors)
//                         + l_0^2 / (2 sigma_scale^2) + sum_s l_s^2 / (2 sigma_segment^2)
//
// with rho Cauchy at 3 sigma_e (several views: sigma_e of each measurement's view). With BodyModel::offset_joints, the block also holds a 3D
// correction of each of those joints' rest offsets (parent frame, mm, prior sd sigma_offset_mm):
// where this detector's keypoints sit on this body (an OpenPose hip is not a mocap hip centre);
// the tracker frees them when several calibrated views pin the keypoints in 3D. Only segments whose two end keypoints are observed (in a
// third of the frames at least; body/proportions.h segment_observable) get the prior
// sigma_segment; the others are held at the global scale. The frames are not consecutive, so no temporal term enters.
// Left and right share a factor (body/proportions.h). The global scale is nearly unobservable
// in one calibrated view (a body scaled about the optical centre projects identically): its
// prior keeps it near the prior's skeleton unless several views or other terms pin it.
#pragma once

#include <vector>

#include "priortrack/body/proportions.h"
#include "priortrack/track/tracking_prior.h"
#include "priortrack/track/body_model.h"
#include "tracker_state.h"

namespace priortrack::detail {

struct ProportionFitOptions {
  double sigma_e = 1.0;         ///< px, the observation noise of the pass
  /// px per view (FrameObservations::view), replacing sigma_e for its view's measurements; empty: sigma_e
  std::vector<double> sigma_e_per_view;
  double sigma_scale = 0.03;    ///< prior sd of the global log scale
  double sigma_segment = 0.10;  ///< prior sd of each segment's log factor
  /// Each segment's factor is held within [1 / m, m] (on top of the global scale), m =
  /// max_segment_factor_one_view when the batch's measurements come from one view, else
  /// max_segment_factor_views. One view cannot tell a segment's length from its foreshortening,
  /// nor a detector's keypoint convention (shoulders and hips that sit elsewhere than a
  /// skeleton's joints) from the body: the batch then reached shoulders 1.5x and a torso 0.64x
  /// the truth's on a rendered walk tracked from MoveNet (docs/results/video_rendered.md).
  /// Several views triangulate the keypoints (a CMU skeleton's forearm is 1.3x short of an
  /// OpenPose elbow-wrist distance on the real capture).
  double max_segment_factor_one_view = 1.25;
  double max_segment_factor_views = 1.5;
  double sigma_offset_mm = 25.0;  ///< prior sd of each offset correction (BodyModel::offset_joints), mm per axis
  int max_frames = 60;
  int max_iterations = 200;
  /// Relative cost decrease that ends the batch. Tight on purpose: with the joint limits as
  /// Ceres bounds, a step that pushes poses out of their box is projected back and shortened by
  /// a line search, so a first step can lower the cost by almost nothing, far from the minimum.
  /// At 1e-4 that ended the batch on the real four-view capture with confidences on a different
  /// scale per view (cost 3429 -> 3429, the prior's skeleton kept; its minimum is 1034, 66
  /// iterations on; tests/data/test_multiview_real_data.cpp).
  double function_tolerance = 1e-8;
  /// Bounds of the pose entries (the `none` prior's joint limits), as Ceres bounds: not the
  /// tracker's soft walls (TrackerOptions::joint_limit_sigma). With walls of 0.02 rad here, the
  /// three-view synthetic walk's hip keypoint offsets came out 16-22 mm off instead of within 10
  /// (test_multiview.cpp, KeypointOffsetsOfTheDetectorAreLearned), the hip angles trading past
  /// their limits against the offsets.
  std::vector<double> lower, upper;
  bool pose_pieces = true;  ///< y as one block per joint (track/pose_pieces.h), Full mode
  /// Also a focal-length scale a_v per view (TrackerOptions::refine_focal): the views' cameras
  /// with focal a_v f_v (track/focal_scale_cost.h), prior log a_v ~ N(0, focal_sigma_log^2).
  bool refine_focal = false;
  double focal_sigma_log = 0.3;
  /// The proportions stay the prior's (only the focal lengths are refined): estimate_proportions off.
  bool fixed_proportions = false;
};

struct ProportionFitResult {
  BodyProportions proportions;
  std::array<bool, kNumBodySegments> estimated{};  ///< segments the observations delimit
  std::vector<Eigen::Vector3d> offsets;           ///< per BodyModel::offset_joints, mm, parent frame
  std::vector<double> focal_scale;                ///< refine_focal: a_v per view (view order), else empty
  int frames = 0;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  bool solved = false;     ///< a finite result (not a solver failure)
  bool converged = false;  ///< the solver met a tolerance (not its iteration limit)
};

ProportionFitResult fit_proportions(const costs::BodyModel& body, const TrackingPrior& prior, std::vector<FrameVars> frames,
                                    const std::vector<const FrameObservations*>& observations,
                                    const ProportionFitOptions& options);

}  // namespace priortrack::detail
