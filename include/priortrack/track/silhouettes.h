// priortrack/track/silhouettes.h — binary foreground masks of one view, per frame: the image
// evidence of the foreground/background term O^fg/bg of the tracker (thesis ch. 4.3.2,
// track/tracker.h).
//
// A mask is width x height bytes, row-major (pixel (u, v) at column u, row v, top-left origin
// as body/camera.h), non-zero = foreground (the person), 0 = background.
//
// Sources:
//   * a folder of PNG masks, one per frame in file-name order (what `priortrack render` writes
//     as NAME_silhouette/000000.png ...; any 8- or 16-bit grey or colour PNG, a pixel is
//     foreground when any channel is > 127 of 255).
//
// Checks (check_silhouettes): the mask size is the view's camera size and there is one mask
// per observation frame; errors name the file.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "priortrack/track/observations.h"

namespace priortrack {

struct SilhouetteMask {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< height * width, row-major, non-zero = foreground
  std::string source;                ///< file it was read from (empty: in memory)
  bool foreground(int u, int v) const { return pixels[static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)] != 0; }
  long long area() const;  ///< foreground pixel count
};

/// The masks of one view, one per observation frame.
struct SilhouetteSequence {
  std::vector<SilhouetteMask> frames;
  std::string source;  ///< the folder (or a description)
  int num_frames() const noexcept { return static_cast<int>(frames.size()); }
};

/// Reads every *.png of `folder` in file-name order. Throws IoError when the folder is missing,
/// holds no PNG (the message names the folder) or a file cannot be decoded (naming the file),
/// InvalidArgument when the masks do not all have the same size (naming the first that differs).
SilhouetteSequence read_silhouette_folder(const std::filesystem::path& folder);

/// Writes the mask as an 8-bit grey PNG (255 = foreground). Throws IoError on failure.
void write_silhouette_mask(const std::filesystem::path& path, const SilhouetteMask& mask);

/// Per mask, the width (px) of its lowest `fraction` of rows (of the mask's bounding box): the
/// spread of the legs of a walker seen from the side (thesis ch. 4.3.4.1, fig. 4.14: "times at
/// which the mask width was minimal were taken to be the times at which the legs were
/// together"). NaN for an empty mask. fraction in (0, 1].
std::vector<double> silhouette_leg_widths(const SilhouetteSequence& silhouettes, double fraction = 0.3);

/// How the foreground/background term picks its pixels of a mask (track/tracker.h).
enum class SilhouetteSampling {
  /// Every foreground pixel equally likely, background pixels uniform in the mask's bounding box
  /// grown by half its size (the thesis, ch. 4.3.2).
  Uniform,
  /// Each pixel weighted by 1 / (its distance to the mask's boundary, px, at least 1):
  /// foreground pixels by their distance to the background (cv::distanceTransform), so that a
  /// limb a few pixels wide gets as many samples per unit of length as the torso, instead of
  /// a share of its area; background pixels (same grown box) by their distance to the
  /// foreground, so that the band around the outline, where a misplaced limb shows, is sampled
  /// densely while far pixels still catch a gross misplacement.
  Thickness,
};

/// Pixel samples of one mask: pixel centres (u + 0.5, v + 0.5).
struct SilhouetteSamples {
  std::vector<Eigen::Vector2d> foreground, background;
};

/// Draws up to `foreground` distinct foreground pixels and up to `background` distinct
/// background pixels of `mask` (fewer where the mask has fewer), reproducibly from `seed`
/// (weighted sampling without replacement, Efraimidis-Spirakis keys). An empty mask gives none.
SilhouetteSamples sample_silhouette(const SilhouetteMask& mask, int foreground, int background, unsigned seed,
                                    SilhouetteSampling mode);

/// Checks `silhouettes` against the view it belongs to: one mask per observation frame, the
/// camera's image size, and foreground in at least one mask (an empty mask is a frame without
/// evidence; all empty is an error). Throws InvalidArgument naming the folder / the mask's file and the view.
void check_silhouettes(const SilhouetteSequence& silhouettes, const ObservationSequence& view);

}  // namespace priortrack
