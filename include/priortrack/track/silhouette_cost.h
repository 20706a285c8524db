// priortrack/track/silhouette_cost.h — the foreground/background term O^fg/bg of the tracker (thesis
// ch. 4.3.2) as one Ceres block per frame and view, with exact Jacobians wrt (z, phi, pose).
//
// Pixels are sampled once (fixed seed, track/tracker.cpp): N_f foreground pixels of the mask and
// N_b background pixels from the mask's bounding box grown by half its size (where the body can
// be wrongly placed). Each pixel's line of sight (camera centre, unit direction through the pixel
// centre) gives one residual, in mm before the loss:
//
//   foreground:  e = line_of_sight_distance(ray)         0 when the ray meets the body, else the
//                                                         3D gap between ray and body (volume.h)
//   background:  e = r_eff (1 - d_min) / 2  if d_min < 1, else 0
//                d_min = ray_approach(ray).distance, the algebraic distance of the closest
//                metaball at the ray's closest point (< 1: the ray enters it), r_eff its
//                smallest radius. For a sphere, 1 - d_min = 1 - (gap/r)^2 ~ 2 (r - gap)/r near the
//                surface, so e is how deep (mm) the ray goes into the metaball; smooth in the
//                pose inside (no square root at the centre: at most r_eff / 2 there), 0 outside;
//                continuous but not differentiable at d_min = 1 and where the closest metaball
//                changes (as the foreground term).
//
// The residual is robustified inside the block (a mask's errors are sparse and large):
//   r = sqrt(w / N) psi(e / sigma),  psi(s) = c sqrt(ln(1 + s^2 / c^2))   (Cauchy: psi^2 = rho)
// so that the block's cost sum r^2 / 2 = w / N sum rho(e / sigma) / 2 is the weight times the
// mean Cauchy loss of the samples (N = N_f + N_b: the weight does not depend on the sample count).
//
// Derivatives: the volume reports d e / d (world twist of each joint's frame) (VolumeGradient);
// FrameKinematics::joint_twists gives each joint frame's twist per parameter; for a twist
// column (g_w, g_v) (points move by omega x x + v) and a frame moving with angular velocity
// omega and origin velocity v_j: d e = (g_w - p_j x g_v) . omega + g_v . v_j.
// Thread-safety: as every cost (track/body_model.h), one thread at a time per object.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "priortrack/body/volume.h"
#include "priortrack/track/body_model.h"

namespace priortrack::costs {

struct SilhouetteCostOptions {
  double weight = 1.0;      ///< w
  double sigma_mm = 20.0;   ///< sigma: the distance that costs one unit before the loss
  double cauchy_scale = 1.0;  ///< c, in units of sigma
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

class SilhouetteCost final : public ceres::CostFunction {
 public:
  /// `frame` evaluates (at least) every joint that carries a metaball of `volume` (posed as it
  /// is, already scaled to the skeleton); `camera` the view; pixels are (u, v) pixel centres.
  SilhouetteCost(FrameKinematics* frame, const BodyVolume* volume, const PinholeCamera* camera,
                 std::vector<Eigen::Vector2d> foreground, std::vector<Eigen::Vector2d> background,
                 const SilhouetteCostOptions& options);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  /// Residuals 0 .. num_foreground() - 1 are the foreground samples, the rest the background ones.
  int num_foreground() const { return static_cast<int>(fg_.size()); }
  /// Each sample's e (mm, before the loss and the weight; foreground samples first) at the
  /// parameters (z, phi, pose); empty when the pose cannot be evaluated.
  std::vector<double> gaps(const double* z, const double* phi, const double* pose) const;

 private:
  /// Sample k's e at the posed volume and d e / d (the volume's distance) for the gradient.
  double gap(const PosedVolume& posed, int k, VolumeGradient* gradient, double* de) const;
  FrameKinematics* frame_;
  const BodyVolume* volume_;
  const PinholeCamera* camera_;
  std::vector<Eigen::Vector3d> fg_, bg_;  ///< unit ray directions, world
  Eigen::Vector3d origin_;
  SilhouetteCostOptions opt_;
  double scale_;  ///< sqrt(w / N)
  mutable std::vector<Eigen::Isometry3d> frames_;
  mutable Eigen::MatrixXd twists_;
  mutable VolumeGradient gradient_;
};

}  // namespace priortrack::costs
