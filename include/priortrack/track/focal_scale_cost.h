// priortrack/track/focal_scale_cost.h — a 2D keypoint residual of a camera whose focal length is
// refined: the wrapped cost's residual r0 = w (P0(p) - m), for the pinhole P0 = c + f0 q
// (q = (x/z, y/z), f0 = diag(fx, fy), c the principal point), becomes that of the camera with
// focal a f0, P = c + a (P0 - c):
//
//   r = w (P - m) = a r0 + w (1 - a) (c - m),      dr/d(log a) = a w (P0 - c) = a (r0 - w (c - m)),
//
// and the other blocks' Jacobians are a J0. The wrapped cost's blocks come first, then one block
// of size 1 holding log a. Used by the calibration batch (src/track/proportion_fit.h) for
// TrackerOptions::refine_focal: a camera guessed from the image size (calibration.h) has the
// right principal point but only a guessed field of view.
// Thread-safety: as the wrapped cost (one thread at a time).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace priortrack::costs {

class FocalScaleCost final : public ceres::CostFunction {
 public:
  /// `inner`: 2 residuals w (P0(p) - m) (JointObservationCost, or PosePiecesCost around one);
  /// `weight` = w, `principal` = c, `measurement` = m, as in the wrapped cost.
  FocalScaleCost(std::unique_ptr<ceres::CostFunction> inner, double weight, Eigen::Vector2d principal,
                 Eigen::Vector2d measurement);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  Eigen::Vector2d offset_;  ///< w (c - m)
};

}  // namespace priortrack::costs
