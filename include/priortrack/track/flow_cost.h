// priortrack/track/flow_cost.h — the correspondence (optical-flow) term O^corr of the tracker (thesis
// ch. 4.3.3) as one Ceres block per frame and view, with exact Jacobians wrt (z, phi, pose).
//
// The thesis: "We project the 3-D model into the first image of the pair. We then sample image
// points to which the model projects and [...] compute displacements of these points from that
// frame to the next [...]. We back-project p^1_i to the 3-D model surface and reproject it to the
// second image. We then take O^corr to be the Euclidean distance in the image plane between this
// reprojected point and p^2_i." Here (track/flow_matching.h) the body of frame t, at its
// final estimate, is projected (project_volume), textured pixels inside one body part are taken,
// followed into frame t+1 by pyramidal Lucas-Kanade with a forward-backward check, and
// back-projected through the depth image to the surface point x_i, expressed in the frame of the
// joint that carries its metaball (so the point moves rigidly with that joint). For frame t+1:
//
//   e_i = P(world_T_joint(i)(z, phi, pose) x_i) - m_i          px, m_i = p^2_i (pixel centres as
//                                                                 body/camera.h)
//   r_i = sqrt(w / N) psi(|e_i| / sigma) e_i / |e_i|           2 residuals per point
//   psi(s) = c sqrt(ln(1 + s^2 / c^2))                         (Cauchy: |r_i|^2 = w / N rho(s))
//
// so the block's cost sum |r_i|^2 / 2 = w / N sum rho(|e_i| / sigma) / 2 is the weight times the
// mean Cauchy loss of the points (robust to the matches LK gets wrong: occlusions, the other leg
// passing, compression artefacts), independent of how many points survived the check.
//
// Derivatives: a point x rigid in joint j's frame moves, under that frame's world twist (omega,
// v_j) (FrameKinematics::joint_twists), by dp = v_j + omega x (p - p_j); then the camera's
// J_pixel_world, then d r / d e = sqrt(w / N) [psi'(s) / sigma u u^T + psi(s) / |e| (I - u u^T)]
// with u = e / |e| (-> sqrt(w / N) / sigma I as e -> 0: no singularity).
// A point behind the camera contributes 0 (and no gradient).
// Thread-safety: as every cost (track/body_model.h), one thread at a time per object.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/track/body_model.h"

namespace priortrack::costs {

/// One correspondence: a surface point of the body, rigid in a joint's frame, and where the
/// next frame's image shows it.
struct FlowPoint {
  int joint = 0;                                            ///< skeleton joint carrying the point
  Eigen::Vector3d joint_p_point = Eigen::Vector3d::Zero();  ///< mm, in the joint's frame
  Eigen::Vector2d measurement = Eigen::Vector2d::Zero();    ///< px, m_i in the next frame
};

struct FlowCostOptions {
  double weight = 1.0;        ///< w
  double sigma_px = 2.0;      ///< sigma: the image distance that costs one unit before the loss
  double cauchy_scale = 1.0;  ///< c, in units of sigma
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

class FlowCost final : public ceres::CostFunction {
 public:
  /// `frame` evaluates (at least) every joint of `points`; `camera` is the view and must outlive
  /// the cost.
  FlowCost(FrameKinematics* frame, const PinholeCamera* camera, std::vector<FlowPoint> points,
           const FlowCostOptions& options);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  int num_points() const { return static_cast<int>(points_.size()); }

 private:
  FrameKinematics* frame_;
  const PinholeCamera* camera_;
  std::vector<FlowPoint> points_;
  FlowCostOptions opt_;
  double scale_;  ///< sqrt(w / N)
  mutable std::vector<Eigen::Isometry3d> frames_;
  mutable Eigen::MatrixXd twists_;
};

}  // namespace priortrack::costs
