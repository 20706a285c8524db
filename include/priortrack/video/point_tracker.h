// priortrack/video/point_tracker.h — the thesis-faithful front end: a few 2D points clicked in
// one frame, followed through the video by an appearance-based tracker.
//
// Thesis ch. 4.3.4.1 tracks the 9 image points of the monocular experiments with the WSL
// tracker (Jepson, Fleet, El-Maraghi 2003) from hand-given positions in the first frame. Here:
// pyramidal Lucas-Kanade (OpenCV calcOpticalFlowPyrLK, 21x21 window, 3 levels) frame to
// frame with a forward-backward check (Kalal et al. 2010): a point is kept when tracking it
// back lands within `max_forward_backward_px` of where it started and its patch still
// resembles the click-frame template (normalised cross-correlation >= 0.6). A lost point becomes missing (never a wrong position) and is searched again by
// template re-detection: normalised cross-correlation of its patch from the click frame in a
// window around its last position, accepted above `redetect_correlation`.
// method = Csrt follows each point's patch with OpenCV's CSRT tracker (opencv-contrib tracking:
// discriminative correlation filter with channel and spatial reliability, Lukezic et al. 2017)
// instead, a box of csrt_box_px around the point; a point is lost when CSRT reports a failure or
// the patch no longer resembles its template, and is re-detected as above. Slower than LK
// (a filter per point), steadier on textureless or blurred limbs.
//
// Clicks file (JSON): {"joint_set": "thesis9", "frame": 0,
//                      "points": {"left_ankle": [u, v], "head": [u, v], ...}}
// names from the joint set (body/joint_sets.h), pixels of the given frame of the video (the
// frame index counts in the video, and must be the first processed frame).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "priortrack/track/keypoint_formats.h"
#include "priortrack/video/video_source.h"

namespace priortrack::video {

struct PointClicks {
  std::string joint_set = "thesis9";
  int frame = 0;
  std::vector<std::string> names;
  std::vector<double> u, v;
};

/// Throws ParseError naming the file and the key.
PointClicks read_point_clicks(const std::filesystem::path& path);

struct PointTrackerOptions {
  enum class Method : unsigned char { LucasKanade, Csrt } method = Method::LucasKanade;
  int csrt_box_px = 41;     ///< side of each point's CSRT box (Csrt)
  int window_px = 21;
  int pyramid_levels = 3;
  double max_forward_backward_px = 1.0;
  double redetect_correlation = 0.85;
  /// A tracked point whose patch correlates less than this with its click-frame template is
  /// lost (LK follows the background across an occluder, forward and back alike).
  double min_template_correlation = 0.6;
  int template_px = 15;     ///< side of the appearance / re-detection template
  int search_px = 120;      ///< side of the re-detection search window
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

class PointTracker {
 public:
  PointTracker(PointClicks clicks, PointTrackerOptions options = {});
  ~PointTracker();
  PointTracker(const PointTracker&) = delete;
  PointTracker& operator=(const PointTracker&) = delete;
  /// The points in the next frame (the first call: the click frame, points as clicked);
  /// confidence 1 tracked, 0 lost.
  PersonKeypoints track(const ImageView& frame);
  const PointClicks& clicks() const noexcept { return clicks_; }
  struct Impl;  ///< the tracker's state (opaque)

 private:
  PointClicks clicks_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace priortrack::video
