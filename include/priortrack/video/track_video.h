// priortrack/video/track_video.h — a video in, a 3D motion out: the monocular pipeline of
// thesis ch. 4.3 (projection constraints 4.3.1, experiments 4.3.4, fig. 4.12) and ch. 5.3
// with a modern 2D front end.
//
//   frames S..E-1 of the video ──► 2D keypoints (MoveNet + person follower, or clicked points
//   followed by Lucas-Kanade) ──► undistorted into the pinhole camera ──► observations
//   ──► track() (track/tracker.h, the prior resampled to the video's rate by the tracker;
//       optionally with silhouettes, optical flow and, for several videos, stereo clouds)
//   ──► motion (BVH at the video's rate), projections of the tracked joints, overlay video.
//
// Everything is computed before anything is written, and every output goes through a
// temporary file renamed at the end, so a failure (unreadable video, frame range outside the
// video, person not found in the first frame: errors name the file) leaves no partial output.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "priortrack/calibration/calibration.h"
#include "priortrack/motion/motion.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/person_selection.h"
#include "priortrack/track/frames.h"
#include "priortrack/track/silhouettes.h"
#include "priortrack/track/stereo_clouds.h"
#include "priortrack/track/tracker.h"
#include "priortrack/video/appearance.h"
#include "priortrack/video/background_subtraction.h"
#include "priortrack/video/pose_detector.h"
#include "priortrack/video/stereo.h"
#include "priortrack/video/point_tracker.h"

namespace priortrack::video {

struct VideoTrackOptions {
  std::filesystem::path video;        ///< video file or image folder
  double folder_fps = 30.0;           ///< frame rate of an image folder
  int first_frame = 0;                ///< S
  int end_frame = -1;                 ///< E (exclusive); -1: the end of the video
  /// none: guess_camera_from_image_size(). A calibration for another image size is accepted
  /// when the sizes differ by codec padding only (<= 16 px: intrinsics kept) or by a uniform
  /// scale (intrinsics scaled); otherwise InvalidArgument.
  std::optional<CalibratedCamera> camera;
  std::string detector = "movenet";   ///< "movenet" or "points"
  MoveNetOptions movenet;
  std::filesystem::path points;       ///< clicks JSON for "points"
  PointTrackerOptions point_tracker;
  PersonSelection person;             ///< who to follow (movenet)
  AppearanceOptions appearance;       ///< the followed person's look (video/appearance.h; movenet)
  double min_confidence = 0.3;        ///< detector points below are missing (MoveNet demos: 0.3)
  /// Process the frames at this size (0: as decoded): the largest centred region of the
  /// target aspect ratio is cut out and scaled, and the camera's intrinsics follow.
  int resize_width = 0, resize_height = 0;
  /// Image cues besides the 2D keypoints (thesis ch. 4.3.2-4.3.3), from the same decoded frames
  /// (the frame range, after the resize): silhouettes by background subtraction (`background`;
  /// the range's BGR frames are held in memory for it), and grey frames for the optical-flow
  /// (correspondence) term. The tracker's weights are TrackerOptions::silhouette_* / flow_*.
  bool silhouette_cue = false;
  BackgroundSubtractionOptions background;
  bool flow_cue = false;

  bool IsValid(std::string* error) const;
};

/// Called with (stage, frame done, frames in total) — stage "detect" or "track".
using VideoProgress = std::function<void(const std::string&, int, int)>;

struct VideoTrackResult {
  ObservationSequence keypoints;      ///< the 2D detections (undistorted), frames S..E-1
  ObservationSequence projections;    ///< tracked joints projected, joint set "common"
  TrackResult track;
  CalibratedCamera camera;
  int frames = 0;
  double fps = 0.0;                   ///< end to end (decoding, detection, tracking)
  double detector_fps = 0.0;          ///< decoding + detection only
  double detect_seconds = 0.0, decode_seconds = 0.0, track_seconds = 0.0, total_seconds = 0.0;
  int person_missing_frames = 0;      ///< frames where the followed person was not found
  double mean_reprojection_px = 0.0;  ///< projections vs detections, observed points
  SilhouetteSequence silhouettes;     ///< silhouette_cue: one mask per processed frame
  GreyFrames grey;                    ///< flow_cue: one grey image per processed frame
};

/// Runs the pipeline (no output written). Throws with the file named on bad input.
VideoTrackResult track_video(const TrackingPrior& prior, const VideoTrackOptions& options,
                             const TrackerOptions& tracker_options, const VideoProgress& progress = {});

/// A tracker for track_video_with: the view's detections (the pinhole camera of the video) and
/// its image cues (the masks and grey frames the options ask for) in, a TrackResult out (at
/// least its motion; track_video's is track/tracker.h's whole result).
using VideoTracker =
    std::function<TrackResult(const ObservationSequence& keypoints, const ImageCues& cues, const VideoProgress& progress)>;

/// track_video with another tracker (e.g. the PCA motion model's, pca/pca_tracker.h): decoding
/// and detection, then `tracker`, then the projections of its motion and their reprojection error.
VideoTrackResult track_video_with(const VideoTrackOptions& options, const VideoTracker& tracker,
                                  const VideoProgress& progress = {});

/// The first stage alone: decoding and 2D keypoints, undistorted into the pinhole camera
/// (`keypoints`, `camera`, frames, timings; no `track` nor `projections`).
VideoTrackResult detect_video(const VideoTrackOptions& options, const VideoProgress& progress = {});

/// Several synchronised, calibrated videos (thesis ch. 4.4): each is detected as above (progress
/// stage "detect i/n"), then all are tracked together by the multi-view tracker (track/tracker.h);
/// every view's result holds the same `track` and its own projections and reprojection error.
/// Videos with different frame counts or rates are refused (naming both), as are videos without
/// a camera. `stereo` (optional; thesis ch. 4.4): the stereo term joins, with clouds of the view
/// pairs (1, 2), (3, 4), ... in the given order (StereoSGBM over the frame range, each pair's box
/// of the left view's detections bounding its cloud; progress stage "stereo i/n"); it needs at
/// least two videos, at their calibrated size (no resize).
std::vector<VideoTrackResult> track_videos(const TrackingPrior& prior, const std::vector<VideoTrackOptions>& views,
                                           const TrackerOptions& tracker_options, const VideoProgress& progress = {},
                                           const StereoOptions* stereo = nullptr);

/// `camera` for frames of width x height: kept when the sizes differ by codec padding only
/// (<= 16 px: 1088 coded, 1080 shown), intrinsics scaled for a uniform rescale; InvalidArgument
/// naming `video` and the camera otherwise.
CalibratedCamera camera_for_frame_size(const CalibratedCamera& camera, int width, int height, const std::string& video);

/// The camera of a calibration whose name matches the video's file stem, ignoring case and
/// everything but letters and digits (cam01.mp4 <-> cam_01). InvalidArgument listing the
/// calibration's cameras otherwise.
CalibratedCamera camera_for_video(const std::vector<CalibratedCamera>& cameras, const std::filesystem::path& video,
                                  const std::string& calibration_file);

/// REPORT.json of a run: frames, fps, detector_fps, detector_share, failed_frames,
/// mean_reprojection_px, person_missing_frames, the camera, and the tracker's own report.
std::string video_report_json(const VideoTrackResult& result, const TrackingPrior& prior, const TrackerOptions& tracker_options,
                              const VideoTrackOptions& options);
/// The same with the tracker's own report (a JSON object, e.g. pca/pca_tracker.h's) as "tracker".
std::string video_report_json(const VideoTrackResult& result, const std::string& tracker_report_json,
                              const VideoTrackOptions& options);

/// Writes the overlay video (detections yellow, tracked skeleton red) to `path` atomically,
/// and, when `still_png` is not empty, the middle processed frame's overlay as a PNG. Either
/// path may be empty.
void write_overlay_video(const std::filesystem::path& path, const VideoTrackResult& result, const VideoTrackOptions& options,
                         const std::filesystem::path& still_png = {});

}  // namespace priortrack::video
