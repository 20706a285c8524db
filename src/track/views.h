// src/track/views.h — the checks every multi-view entry point of the track area makes
// (track(prior, views, ...), triangulate()), the world's up axis that the root terms use (the
// PCA tracker's too), and what both trackers need to start at the first frame that sees the
// person (leading_unobserved_frames, the views and cues from there on, the held rows before it).
// Private to the library (src/track, src/pca).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "priortrack/body/skeleton.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/tracker.h"

namespace priortrack::detail {

/// Each view is valid (ObservationSequence::validate) and has the frames and rate of the first;
/// otherwise InvalidArgument "<who>: ..." naming both files. At least one view, with frames.
void validate_views(std::span<const ObservationSequence> views, const std::string& who);

/// The world's up axis as the cameras see it: the mean of their image-up (-y) axes, unit
/// (level cameras: exact; a camera pitched by a few degrees tilts it by a fraction of that).
Eigen::Vector3d cameras_up(std::span<const ObservationSequence> views);
/// `given` normalised when it is not zero (TrackerOptions::world_up), else cameras_up(views).
Eigen::Vector3d world_up(const Eigen::Vector3d& given, std::span<const ObservationSequence> views);

/// Frames at the start in which the views together observe fewer than 3 joints of `skeleton`
/// (the automatic initialisations need 3): a person who walks into the picture. The views'
/// frame count when no frame has 3 (0 views: 0). The views must have passed validate_views.
int leading_unobserved_frames(const Skeleton& skeleton, std::span<const ObservationSequence> views);

/// The observations from frame `lead` on (0 <= lead <= frames).
ObservationSequence drop_leading_frames(const ObservationSequence& observations, int lead);

/// The image cues from frame `lead` on, with the sequences they point into.
struct LaterCues {
  std::vector<SilhouetteSequence> silhouettes;
  std::vector<StereoSequence> stereo;
  std::vector<GreyFrames> frames;
  ImageCues cues() const { return {silhouettes, stereo, frames}; }
};
LaterCues drop_leading_frames(const ImageCues& cues, int lead);

/// `rows` with `lead` copies of its first row in front (the held frames of a track that began at
/// frame `lead`); an empty matrix stays empty.
template <class Matrix>
void hold_first_row(Matrix* rows, int lead) {
  if (rows->rows() == 0 || lead <= 0) return;
  Matrix out(rows->rows() + lead, rows->cols());
  out.bottomRows(rows->rows()) = *rows;
  for (int f = 0; f < lead; ++f) out.row(f) = rows->row(0);
  *rows = std::move(out);
}

}  // namespace priortrack::detail
