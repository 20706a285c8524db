// priortrack/video/stereo.h — 3D point clouds from a calibrated camera pair (thesis ch. 4.4:
// "a correlation-based stereo algorithm to extract a cloud of 3-D points at each frame"), the
// evidence of the tracker's stereo term (track/stereo_clouds.h, track/tracker.h).
//
// Per pair of frames: both images are rectified (cv::stereoRectify on the two cameras, their
// relative pose from the calibration, lens distortion removed for calibrated cameras;
// cv::initUndistortRectifyMap, computed once), matched by OpenCV's semi-global block matching (cv::StereoSGBM, 3-way, sub-pixel
// disparities), and every `stride`-th valid disparity pixel is back-projected
// (cv::reprojectImageTo3D with the rectification's Q) and taken to the world frame of the
// calibration (mm). Points are kept when their depth in the left camera lies in
// [min_depth_mm, max_depth_mm] and, when a region is given, when they project into it in the
// left image: a mask (e.g. a silhouette) or the box of the frame's 2D joints grown by
// `roi_margin` of its size (the person's region from the detector, so that the background's
// points stay out of the cloud; the tracker's term ignores the stragglers anyway).
//
// The number of disparities is fx_rect * baseline / min_depth_mm rounded up to 16, at most
// 256 (nearer points are lost); pass num_disparities to set it. The images are padded on the
// left by that many columns before matching, so the whole left image can be matched.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "priortrack/body/camera.h"
#include "priortrack/calibration/calibration.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/silhouettes.h"
#include "priortrack/track/stereo_clouds.h"
#include "priortrack/video/video_source.h"

namespace priortrack::video {

struct StereoOptions {
  int num_disparities = 0;      ///< SGBM numDisparities (multiple of 16); 0: from min_depth_mm
  int block_size = 5;           ///< SGBM blockSize (odd, 1..15)
  int uniqueness_ratio = 10;    ///< SGBM uniquenessRatio (%)
  int speckle_window = 100;     ///< SGBM speckleWindowSize (px), 0: no speckle filter
  int speckle_range = 2;        ///< SGBM speckleRange (disparity units)
  double min_depth_mm = 1000.0; ///< along the left camera's +Z
  double max_depth_mm = 20000.0;
  int stride = 2;               ///< keep every stride-th pixel along u and v (>= 1)
  double roi_margin = 0.2;      ///< growth of the joints' box, relative to its size
  bool IsValid(std::string* error) const;
};

/// One rectified pair; not thread-safe (one per thread).
class StereoMatcher {
 public:
  /// Throws InvalidArgument when the options or cameras are invalid, the image sizes differ,
  /// or the optical centres coincide (no baseline).
  StereoMatcher(const PinholeCamera& left, const PinholeCamera& right, const StereoOptions& options = {});
  /// Calibrated cameras: their lens distortion is removed by the rectification maps (the
  /// images are the real, distorted ones; regions and clouds are in the ideal pinhole cameras).
  StereoMatcher(const CalibratedCamera& left, const CalibratedCamera& right, const StereoOptions& options = {});
  ~StereoMatcher();
  StereoMatcher(const StereoMatcher&) = delete;
  StereoMatcher& operator=(const StereoMatcher&) = delete;

  double baseline_mm() const noexcept;
  int num_disparities() const noexcept;
  /// The cloud of one pair of frames (each of the camera's size: InvalidArgument otherwise);
  /// `region` (optional, left image pixels, the camera's size) keeps the points inside it.
  StereoCloud match(const ImageView& left, const ImageView& right, const SilhouetteMask* region = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The box of the observed joints (confidence > 0) of `frame`, grown by `margin` of its size on
/// every side, as a mask of the view's camera size; empty (no foreground) when no joint is seen.
SilhouetteMask joint_box_region(const ObservationSequence& view, int frame, double margin);

/// Clouds of two synchronised videos of the cameras, from frame `first_frame` of both (the
/// frames in common; the result has min(frames) clouds, or `frames` when > 0). `region_view`
/// (optional): the left camera's 2D joints, its frame f = video frame first_frame + f, whose
/// box per frame bounds the cloud. Errors name the file: an unreadable video, a
/// frame size that differs from its camera's. `progress(frame, frames)` after each frame.
StereoSequence stereo_clouds_from_videos(const std::filesystem::path& left_video,
                                         const std::filesystem::path& right_video, const PinholeCamera& left,
                                         const PinholeCamera& right, const StereoOptions& options,
                                         const ObservationSequence* region_view = nullptr, int frames = 0,
                                         const std::function<void(int, int)>& progress = {}, int first_frame = 0);
/// The same with calibrated cameras (lens distortion removed in the rectification).
StereoSequence stereo_clouds_from_videos(const std::filesystem::path& left_video,
                                         const std::filesystem::path& right_video, const CalibratedCamera& left,
                                         const CalibratedCamera& right, const StereoOptions& options,
                                         const ObservationSequence* region_view = nullptr, int frames = 0,
                                         const std::function<void(int, int)>& progress = {}, int first_frame = 0);

}  // namespace priortrack::video
