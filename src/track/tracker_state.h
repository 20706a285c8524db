// src/track/tracker_state.h — the per-frame state of the sliding-window tracker (track/tracker.h)
// and the observations of one frame, shared by the tracker and its calibration steps
// (proportion_fit.h, tracker_init.h). Private to src/track.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/body/rotation.h"

namespace priortrack::detail {

/// State of one tracked frame: global translation z (mm, world position of the root), global
/// orientation o = exp(phi) Q (Q re-centred after every solve), pose y, latent x.
struct FrameVars {
  double z[3] = {0, 0, 0};
  double phi[3] = {0, 0, 0};
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  Eigen::VectorXd y;  // reduced pose (Full); mu_Y(x) kept up to date in MeanPose
  Eigen::VectorXd x;  // latent
  bool initialized = false;
};

/// The observed joints of one frame: skeleton joint indices, measurements (px), confidences and
/// the camera and view of each measurement (several views: the same joint once per view that
/// sees it).
struct FrameObservations {
  std::vector<int> joints;
  std::vector<Eigen::Vector2d> m;
  std::vector<double> confidence;
  std::vector<const PinholeCamera*> camera;  ///< per measurement; empty or null: BodyModel::camera
  std::vector<int> view;  ///< per measurement: the index of its view (empty: view 0)
  int size() const { return static_cast<int>(joints.size()); }
  int view_of(int k) const { return static_cast<size_t>(k) < view.size() ? view[static_cast<size_t>(k)] : 0; }
  /// sqrt(c_k) / sigma_v of measurement k (the weight of its residual; the noise model is
  /// sigma_v / sqrt(c) per coordinate), with sigma_v the noise of its view (px).
  double weight(int k, const std::vector<double>& sigma_per_view) const {
    return std::sqrt(confidence[static_cast<size_t>(k)]) / sigma_per_view[static_cast<size_t>(view_of(k))];
  }
  const PinholeCamera* camera_of(int k) const { return static_cast<size_t>(k) < camera.size() ? camera[static_cast<size_t>(k)] : nullptr; }
  /// The camera of measurement k, or `fallback` (BodyModel::camera) when it has none.
  const PinholeCamera& camera_or(int k, const PinholeCamera& fallback) const {
    const PinholeCamera* c = camera_of(k);
    return c ? *c : fallback;
  }
};

/// Folds phi into the reference rotation (o = exp(phi) Q becomes Q, phi = 0), keeping Q
/// orthonormal against drift.
inline void recentre(FrameVars& v) {
  v.Q = so3_exp(Eigen::Vector3d(v.phi[0], v.phi[1], v.phi[2])) * v.Q;
  const Eigen::Quaterniond q(v.Q);
  v.Q = q.normalized().toRotationMatrix();
  v.phi[0] = v.phi[1] = v.phi[2] = 0.0;
}

/// True when every entry of the state is finite.
inline bool all_state_finite(const FrameVars& v) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(v.z[i]) || !std::isfinite(v.phi[i])) return false;
  return v.Q.allFinite() && v.y.allFinite() && v.x.allFinite();
}

}  // namespace priortrack::detail
