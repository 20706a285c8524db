// priortrack/track/flow_matching.h — the correspondences of the flow term (thesis ch. 4.3.3; the cost is
// track/flow_cost.h): model points of frame t matched into frame t+1.
//
//   1. project the body as posed in frame t (project_volume: per pixel the nearest metaball and
//      its depth);
//   2. take up to max_points pixels with texture (OpenCV goodFeaturesToTrack, Shi-Tomasi corners
//      at least min_distance_px apart) among the pixels inside one body part (the pixel and its
//      4 neighbours show the same part: no silhouette or occlusion edge, where the depth is
//      ambiguous and the flow mixes two surfaces);
//   3. follow them into frame t+1 with pyramidal Lucas-Kanade (cv::calcOpticalFlowPyrLK,
//      window lk_window_px, lk_levels levels) and back into frame t; a point whose round trip
//      misses its start by more than max_forward_backward_px, or that LK loses or leaves the
//      image, is dropped;
//   4. back-project each kept pixel centre through the depth image to the body surface and
//      express it in the frame of its metaball's joint.
// Deterministic (no random sampling). Pixel centres: OpenCV's pixel (u, v) is the camera's
// (u + 0.5, v + 0.5) (body/camera.h, VolumeImage), which is how the measurements are returned.
//
// Why LK in the track area (src/track links OpenCV's video module) rather than a matcher callback
// from the video area: both trackers (GP and PCA motion), the benchmarks and the tests need the same matcher, and
// it works on GreyImage values (track/frames.h), not on a video; the video area only decodes.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "priortrack/track/flow_cost.h"
#include "priortrack/body/volume.h"
#include "priortrack/track/frames.h"

namespace priortrack::detail {

struct FlowMatchOptions {
  int max_points = 100;                  ///< corners sampled per frame and view
  double min_distance_px = 3.0;          ///< between sampled corners
  double corner_quality = 0.01;          ///< goodFeaturesToTrack quality level (of the best corner)
  int lk_window_px = 0;                  ///< LK search window (odd); 0: flow_window_px()'s automatic size
  int lk_levels = 3;                     ///< pyramid levels (1 = no pyramid)
  double max_forward_backward_px = 1.0;  ///< round-trip error that drops a point
};

struct FlowMatches {
  std::vector<costs::FlowPoint> points;          ///< kept correspondences (measurement in frame t+1)
  std::vector<Eigen::Vector2d> from_px;   ///< their pixel centres in frame t (camera coordinates)
  int sampled = 0;                        ///< corners found in frame t before the check
};

inline constexpr int kMinAutoWindowPx = 5, kMaxAutoWindowPx = 21;

/// The LK window of match_flow_points: options.lk_window_px, or with 0 (automatic) the radius of
/// a typical body part where the body stands: the median over the metaballs of their smallest
/// radius, times the focal length over the median depth of their centres, rounded to the nearest
/// odd number and clamped to [5, 21] px (21: OpenCV's default). LK assumes one motion inside its
/// window; around a corner inside a limb, a window much wider than the limb's radius reaches the
/// background or another part. (The radius was preferred to the diameter on the rendered walk of
/// docs/results/cues.md; both are in the note there.)
int flow_window_px(const PosedVolume& posed, const PinholeCamera& camera, const FlowMatchOptions& options);

/// `posed`: the body of frame t (its world_T_joint frames); `from`, `to`: frames t and t+1 of the
/// view seen by `camera` (their size must be the camera's; InternalError otherwise).
FlowMatches match_flow_points(const PosedVolume& posed, const PinholeCamera& camera, const GreyImage& from,
                              const GreyImage& to, const FlowMatchOptions& options);

}  // namespace priortrack::detail
