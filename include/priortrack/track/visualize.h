// priortrack/track/visualize.h — pictures of a tracking run (PNG, OpenCV).
//
// * Overlay: for a few frames, the image plane of the observation camera with the observed 2D
//   joints (yellow dots; missing ones absent), the tracked skeleton projected (red) and, when
//   given, the true skeleton (green); occluded frames are labelled. Panels side by side.
// * Error plot: 3D error per frame (mm) as a curve, with shaded frame ranges (occlusions).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "priortrack/motion/motion.h"
#include "priortrack/track/observations.h"

namespace priortrack {

struct OverlayOptions {
  std::vector<int> frames;         ///< frames to draw (empty: 6 evenly spaced)
  double panel_scale = 0.5;        ///< panel size relative to the camera image
  const Motion* truth = nullptr;   ///< optional: drawn in green
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

/// Writes the overlay PNG (atomically). Throws InvalidArgument for out-of-range frames.
void write_overlay_png(const std::filesystem::path& path, const ObservationSequence& observations, const Motion& result,
                       const OverlayOptions& options = {});

/// Writes a PNG plot of `values` (e.g. mm per frame) with `shaded` [start, end) ranges.
void write_series_png(const std::filesystem::path& path, const std::vector<double>& values,
                      const std::vector<std::pair<int, int>>& shaded, const std::string& title,
                      const std::string& y_label);

}  // namespace priortrack
