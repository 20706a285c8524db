// priortrack/track/stereo_cost.h — the stereo term O^stereo of the tracker (thesis ch. 4.4.1, eqs.
// 4.14-4.15) as one Ceres block per frame, with exact Jacobians wrt (z, phi, pose).
//
// Each 3D point p_i of the frame's cloud (world mm) gives one residual:
//
//   e_i = (h^b(p_i) - C) / C      b = the part p_i is attached to (eq. 4.13), held fixed in the
//                                 derivatives (the attachment is piecewise constant)
//   r_i = sqrt(w / N) psi(e_i / sigma),  psi(s) = c sqrt(ln(1 + s^2 / c^2))   (Cauchy: psi^2 = rho)
//
// e is 0 on the skin, about -2 a gap / r for a point `gap` mm outside a metaball of radius r and
// sharpness a (the term's volume, stereo_volume(); a = 1, r = 50 mm: -0.04 per mm, half the field
// left at gap ~ 0.2 r), and -1 far from the body, where its gradient
// vanishes: outliers (background, the other person, stereo mismatches) cost a constant and pull
// nothing, which is why the thesis fits the field rather than distances. Points deep inside the
// body (h >> C) are damped by the Cauchy loss. The block's cost is w / N sum rho(e / sigma) / 2:
// the weight times the mean loss of the points, independent of how many points were sampled.
//
// Derivatives: PosedVolume::stereo_residual reports d e / d (world twist of each joint frame);
// src/track/cost_support.h chains them to (z, phi, pose) through FrameKinematics::joint_twists.
// Thread-safety: as every cost (track/body_model.h), one thread at a time per object.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "priortrack/body/volume.h"
#include "priortrack/track/stereo_clouds.h"
#include "priortrack/track/body_model.h"

namespace priortrack::costs {

struct StereoCostOptions {
  double weight = 1.0;        ///< w
  double sigma = 0.5;         ///< sigma, in units of the level C (see the file comment)
  double cauchy_scale = 1.0;  ///< c, in units of sigma
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

/// The volume the term fits: `volume` with every metaball's sharpness a_i of eq. 4.10 set to
/// `sharpness` (b_i = C exp(a_i), so the skin stays where it is); 0 keeps the volume's own. The
/// field reaches about r / a outside a metaball of radius r: the renderer's a = 4 gives a point
/// 2 cm off a limb almost no pull, so the term would see only what the prediction explains.
BodyVolume stereo_volume(BodyVolume volume, double sharpness);

class StereoCost final : public ceres::CostFunction {
 public:
  /// `frame` evaluates (at least) every joint that carries a metaball of `volume` (scaled to the
  /// skeleton); `points` are world mm.
  StereoCost(FrameKinematics* frame, const BodyVolume* volume, std::vector<Eigen::Vector3d> points,
             const StereoCostOptions& options);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  int num_points() const { return static_cast<int>(points_.size()); }

 private:
  FrameKinematics* frame_;
  const BodyVolume* volume_;
  std::vector<Eigen::Vector3d> points_;
  StereoCostOptions opt_;
  double scale_;  ///< sqrt(w / N)
  mutable std::vector<Eigen::Isometry3d> frames_;
  mutable Eigen::MatrixXd twists_;
  mutable VolumeGradient gradient_;
};

/// The points of each of `frames` (observation frame indices) from every source, pooled, in a
/// fixed-seed random order (per frame, so the order does not depend on which frames are tracked).
std::vector<std::vector<Eigen::Vector3d>> shuffled_stereo_points(std::span<const StereoSequence> clouds,
                                                                 const std::vector<int>& frames, unsigned seed);
/// The first `max_points` of `points` within `gate_mm` of `root` (world mm).
std::vector<Eigen::Vector3d> gated_stereo_points(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& root,
                                                 double gate_mm, int max_points);

}  // namespace priortrack::costs
