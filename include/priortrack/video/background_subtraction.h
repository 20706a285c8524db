// priortrack/video/background_subtraction.h — silhouettes from a video by background
// subtraction (thesis ch. 4.3.2: the foreground/background term's masks), for a static camera.
//
// Methods:
//   Given   a background image (an empty frame of the scene): foreground where any colour
//           channel differs from it by more than `threshold` (0..255);
//   Median  the per-pixel median of `median_frames` frames spread evenly over the video as the
//           background (the person moves, so each pixel is background in most of them), then
//           as Given;
//   Mog2    OpenCV's Gaussian-mixture subtractor (cv::createBackgroundSubtractorMOG2, no shadow
//           label), learnt over the whole video once, then applied without learning;
//   Knn     OpenCV's k-nearest-neighbour subtractor (cv::createBackgroundSubtractorKNN), likewise.
// Each mask is cleaned by a morphological opening (radius open_px) then closing (close_px).
// The result plugs into track(prior, views, silhouettes, ...) (track/tracker.h).
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "priortrack/track/silhouettes.h"
#include "priortrack/video/video_source.h"

namespace priortrack::video {

enum class BackgroundMethod : unsigned char { Given, Median, Mog2, Knn };
/// "given", "median", "mog2", "knn" (case-insensitive); nullopt otherwise.
std::optional<BackgroundMethod> parse_background_method(std::string_view name) noexcept;

struct BackgroundSubtractionOptions {
  BackgroundMethod method = BackgroundMethod::Median;
  std::filesystem::path background;  ///< Given: the background image (same size as the video)
  int median_frames = 25;            ///< Median: frames the background is the median of (>= 3)
  double threshold = 30.0;           ///< Given / Median: colour difference of a foreground pixel
  double mog2_var_threshold = 16.0;  ///< Mog2: OpenCV's varThreshold
  double knn_dist2_threshold = 400.0;///< Knn: OpenCV's dist2Threshold
  int open_px = 1;                   ///< radius of the opening (removes specks), 0: none
  int close_px = 2;                  ///< radius of the closing (fills holes), 0: none
  double folder_fps = 30.0;          ///< for an image folder (VideoSource)
  bool IsValid(std::string* error) const;
};

/// One mask per frame of `video` (a file or an image folder, video_source.h). Throws IoError
/// naming the file when the video or the background cannot be read, InvalidArgument when the
/// background's size is not the video's or the options are invalid.
SilhouetteSequence silhouettes_from_video(const std::filesystem::path& video, const BackgroundSubtractionOptions& options);

/// The Given method's background image (options.background), which must be width x height, the
/// size of `video`'s frames. IoError naming the file when it cannot be read, InvalidArgument
/// naming both files on another size.
Image read_background_image(const BackgroundSubtractionOptions& options, int width, int height, const std::string& video);

/// The same for frames already decoded (BGR, one size; track-video's frame range after its
/// resize), `name` naming them in messages. The Given method's background is `background` when
/// not null (the frames' size), else options.background read from disk.
SilhouetteSequence silhouettes_from_frames(std::span<const Image> frames, const std::string& name,
                                           const BackgroundSubtractionOptions& options, const Image* background = nullptr);

}  // namespace priortrack::video
