// priortrack/track/stereo_clouds.h — 3D point clouds of the body, one per frame: the image
// evidence of the stereo term O^stereo of the tracker (thesis ch. 4.4.1, eqs. 4.14-4.15,
// track/tracker.h). They come from a calibrated camera pair (video/stereo.h, `priortrack
// stereo`) or from any other range sensor, in the cameras' world frame, mm.
//
// File format: one ASCII PLY (the field's point-cloud format, readable by MeshLab and
// CloudCompare) holding every frame, the frame index as a per-vertex property:
//
//   ply
//   format ascii 1.0
//   comment priortrack-stereo-clouds frames 120
//   element vertex 53211
//   property float x            (mm, world frame)
//   property float y
//   property float z
//   property int frame          (0-based observation frame)
//   end_header
//   x y z frame                 (one line per point)
//
// The reader accepts the properties in any order, further vertex properties (ignored, e.g.
// colours), further elements after the vertices (ignored), CRLF line endings, and float/double/
// int types. `frames N` in a comment sets the number of frames (trailing frames may be empty);
// without it the count is the largest frame index + 1. Errors (ParseError) name the file and
// line: a binary PLY, missing x/y/z/frame, a non-numeric or non-finite value, a negative frame
// index, or fewer vertex lines than declared.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "priortrack/track/observations.h"

namespace priortrack {

/// The 3D points seen in one frame (world mm).
struct StereoCloud {
  std::vector<Eigen::Vector3d> points;
};

/// One cloud per observation frame.
struct StereoSequence {
  std::vector<StereoCloud> frames;
  std::string source;  ///< file it was read from (or a description)
  int num_frames() const noexcept { return static_cast<int>(frames.size()); }
  std::size_t num_points() const noexcept;
};

std::string format_stereo_ply(const StereoSequence& clouds);
StereoSequence parse_stereo_ply(std::string_view text, const std::string& source);
/// Throws IoError if unreadable, ParseError if malformed.
StereoSequence read_stereo_clouds(const std::filesystem::path& path);
/// Writes atomically (temporary file, then rename); IoError on failure.
void write_stereo_clouds(const std::filesystem::path& path, const StereoSequence& clouds);

/// One cloud per frame of `view` (the frame counts must agree); InvalidArgument naming the
/// file and the view otherwise, or when a point is not finite.
void check_stereo_clouds(const StereoSequence& clouds, const ObservationSequence& view);

}  // namespace priortrack
