// priortrack/track/multi_prior.h — several motion models at once (thesis ch. 4.6 and ch. 8
// future work: a library of priors, one per activity, switched along the sequence).
//
// track_multi() tracks the sequence in segments of `segment_frames` observation frames. For
// every segment, each prior tracks it starting from the state the chosen model reached at the
// end of the previous segment (the last `window` frames of the chosen motion are the
// initial motion, TrackerOptions::initial_motion); the first segment starts with each prior's
// automatic initialisation. The score of a prior on a segment is the mean 2D reprojection
// error of its track (px, over the segment's observed joints; failed frames count as
// sigma_e_max). The current model is kept unless another explains the segment better by
// more than `switch_margin` (relative) — hysteresis, so that noise does not flip models.
// sigma_e and the body proportions are calibrated once, with the first prior over the whole
// sequence (track/tracker.h), and shared by all models, which must share one skeleton
// structure (the same joints and channels; bone lengths may differ, and are replaced by the
// calibrated ones).
#pragma once

#include <string>
#include <vector>

#include "priortrack/track/observations.h"
#include "priortrack/track/tracker.h"
#include "priortrack/track/tracking_prior.h"

namespace priortrack {

struct MultiPriorOptions {
  int segment_frames = 30;     ///< observation frames per decision
  double switch_margin = 0.1;  ///< another model must be this much better (relative) to take over
  bool IsValid(std::string* error) const;
};

struct MultiPriorSegment {
  int start = 0, end = 0;           ///< observation frames [start, end)
  int model = 0;                    ///< chosen prior
  std::vector<double> scores_px;    ///< every prior's score on the segment
};

struct MultiPriorResult {
  TrackResult result;                   ///< the spliced track (motion, latent empty, frames)
  std::vector<int> model_of_frame;      ///< chosen prior per observation frame
  std::vector<MultiPriorSegment> segments;
};

/// Throws InvalidArgument for no priors, priors of different skeleton structure or invalid options.
MultiPriorResult track_multi(const std::vector<TrackingPrior>& priors, const ObservationSequence& observations,
                             const TrackerOptions& options, const MultiPriorOptions& multi = {},
                             const TrackProgress& progress = {});

/// Frames [start, end) of the observations (camera, rate and joints kept).
ObservationSequence slice_observations(const ObservationSequence& observations, int start, int end);

/// REPORT.json of a multi-prior run: the single-prior report plus "models" (names), "segments"
/// ({start, end, model, scores_px}) and "model_of_frame".
std::string multi_track_report_json(const MultiPriorResult& result, const std::vector<TrackingPrior>& priors,
                                    const std::vector<std::string>& names, const TrackerOptions& options);

}  // namespace priortrack
