// src/track/views.h — the checks every multi-view entry point of the track area makes
// (track(prior, views, ...), triangulate()), and the world's up axis that the root terms use (the
// PCA tracker's too). Private to the library (src/track, src/pca).
#pragma once

#include <span>
#include <string>

#include "priortrack/track/observations.h"

namespace priortrack::detail {

/// Each view is valid (ObservationSequence::validate) and has the frames and rate of the first;
/// otherwise InvalidArgument "<who>: ..." naming both files. At least one view, with frames.
void validate_views(std::span<const ObservationSequence> views, const std::string& who);

/// The world's up axis as the cameras see it: the mean of their image-up (-y) axes, unit
/// (level cameras: exact; a camera pitched by a few degrees tilts it by a fraction of that).
Eigen::Vector3d cameras_up(std::span<const ObservationSequence> views);
/// `given` normalised when it is not zero (TrackerOptions::world_up), else cameras_up(views).
Eigen::Vector3d world_up(const Eigen::Vector3d& given, std::span<const ObservationSequence> views);

}  // namespace priortrack::detail
