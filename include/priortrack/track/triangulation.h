// priortrack/track/triangulation.h — linear multi-view triangulation of 2D keypoints: the `none`
// reference of multi-view tracking (thesis ch. 4.4 tracks stereo/multi-view data with a motion
// model; this is what the views give without one).
//
// Per frame and common keypoint (track/keypoint_formats.h: views match by keypoint, not by
// column), every view that observes it with confidence c > 0 adds the two DLT rows
//     sqrt(c) (u P_3 - P_1),  sqrt(c) (v P_3 - P_2)        P = K [R | t] of the view's camera
// (rows normalised by the camera's focal length, so that views are weighted in pixels), and the
// point is the right singular vector of the smallest singular value. RANSAC over views: with
// three or more views, every pair of views proposes a point; the one with the most views whose
// reprojection error is below `inlier_px` (ties: the smallest summed error) wins, and the DLT is
// redone over its inliers. A point needs `min_views` inlier views and must lie in front of every
// camera that supports it; otherwise it is missing (NaN).
//
//   std::vector<ObservationSequence> views = {read_observations("cam1.json"), ...};
//   const Triangulation t = triangulate(views);
//   t.points[f].col(k)  // mm, world frame of the cameras; NaN if missing
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/track/observations.h"

namespace priortrack {

struct TriangulationOptions {
  double inlier_px = 25.0;  ///< RANSAC: reprojection error below which a view supports a point
  int min_views = 2;        ///< inlier views a point needs
  bool ransac = true;       ///< false: one DLT over every observing view
  bool IsValid(std::string* error) const;
};

/// One point from several views. `weights` are the confidences (> 0). Returns false (and leaves
/// `point` alone) when fewer than two views are given or the system is degenerate.
bool triangulate_point(std::span<const PinholeCamera* const> cameras, std::span<const Eigen::Vector2d> pixels,
                       std::span<const double> weights, Eigen::Vector3d* point);

struct Triangulation {
  double fps = 0.0;
  std::vector<Keypoint> keypoints;              ///< columns: keypoints observed in >= 2 views somewhere
  std::vector<std::string> names;               ///< their common names (left_knee, ...)
  std::vector<Eigen::Matrix3Xd> points;         ///< per frame, 3 x keypoints, mm; NaN = missing
  Eigen::MatrixXi inlier_views;                 ///< frames x keypoints: views that support the point
  /// Mean reprojection error (px) of the triangulated points into each view, over the view's
  /// observed points that were triangulated (inliers and outliers alike).
  std::vector<double> view_reprojection_px;
  std::vector<int> view_points;                 ///< how many points that mean is over
  int num_frames() const { return static_cast<int>(points.size()); }
  /// Fraction of (frame, keypoint) entries that have a point.
  double coverage() const;
};

/// Triangulates every frame. The views must have the same frames and rate (InvalidArgument
/// naming both files otherwise) and at least two of them must share a keypoint.
Triangulation triangulate(std::span<const ObservationSequence> views, const TriangulationOptions& options = {});

/// The points as CSV in the format of `priortrack fk`: frame,time_s,<name>_x,<name>_y,<name>_z,...
/// (mm; missing points are empty cells). Written atomically.
void write_triangulation_csv(const std::string& path, const Triangulation& triangulation);

}  // namespace priortrack
