// src/track/tracker_init.h — the sliding-window tracker's start (track/tracker.h, thesis
// ch. 5.2.3): the states of the first window's frames, from a given motion (--init-motion) or
// found automatically from the first frame's 2D joints. Private to src/track.
//
// Automatic: a dozen of the prior's initialisation poses (TrackingPrior::init_poses, evenly
// spread) are tried, each with 8 facings about the cameras' up axis (the body's head-to-feet
// axis aligned with it) and a scale/translation start from the 2D spread of the view that sees
// the most joints; the global pose (z, phi) is fitted to frame 0's joints with the pose held
// (Cauchy loss at 3 sigma_e). Then every candidate pose is refitted from the best global pose,
// and each frame of the first window takes the candidate that best projects with it.
#pragma once

#include <span>
#include <vector>

#include "priortrack/track/body_model.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/tracker.h"
#include "priortrack/track/tracking_prior.h"
#include "tracker_state.h"

namespace priortrack::detail {

/// What the initialisation reads of a tracking run (all pointers outlive the call).
struct InitProblem {
  const TrackingPrior* prior;
  const costs::BodyModel* body;
  std::span<const ObservationSequence> views;  ///< at least one; views.front() gives frames and rate
  const TrackerOptions* options;               ///< initial_motion, init_candidates, sigma_e, mode
  std::vector<const FrameObservations*> observations;  ///< per tracked frame
  std::span<const int> tracked;                ///< observation frame of each tracked frame
};

/// Sets the first W states of `vars` (vars->size() >= W; W <= tracked frames), marking them
/// initialised. Throws InvalidArgument when the first frame has fewer than 3 observed joints
/// (automatic) or the initial motion is shorter than the window.
void initialise_first_window(const InitProblem& problem, int W, std::vector<FrameVars>* vars);

}  // namespace priortrack::detail
