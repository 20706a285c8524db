// src/pca/pca_costs.h — residual blocks of the PCA-motion tracking energy (pca/pca_tracker.h).
//
//   PcaJointObservationCost  2 residuals  sqrt(c)/sigma_e (P(p_k(x, mu, z, phi)) - m)   [x, mu, z, phi]
//   CoefficientCost          d residuals  (x_i - x^_i) / (sigma sqrt(lambda_i))          [x]
//   PhaseRateCost            1 residual   (mu_j - mu_j-1 - rate) / sigma                 [mu_j-1, mu_j]
//   PcaChainCost             any frame cost of the track area on [z, phi, psi] (e.g. the
//                            stereo term, track/stereo_cost.h) on                          [x, mu, z, phi]
//
// The observation cost wraps the track area's JointObservationCost (joint projection with the
// generalised kinematic Jacobian, shared with the GP tracker) and chains its pose Jacobian to
// the coefficients and the phase by eq. 4.9:
//   d r / d x = (d r / d psi) Theta(mu),   d r / d mu = (d r / d psi) d psi / d mu.
// psi(mu; x) and its derivatives are cached per frame (FramePose) so that the per-joint blocks
// of one frame share one evaluation, as the kinematics are shared by FrameKinematics.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "priortrack/pca/motion_pca.h"
#include "priortrack/track/body_model.h"
#include "priortrack/track/joint_observation_cost.h"

namespace priortrack::pca::detail {

/// psi(mu; x), d psi / d mu and d psi / d x = Theta(mu) of one frame, cached on (x, mu).
class FramePose {
 public:
  explicit FramePose(const MotionPca& model);
  /// Returns false for a non-finite (x, mu).
  bool update(const double* x, double mu, bool need_jacobian);
  const Eigen::VectorXd& pose() const { return pose_; }
  const Eigen::VectorXd& dpose_dmu() const { return dmu_; }
  const Eigen::MatrixXd& dpose_dx() const { return dx_; }
  const MotionPca& model() const { return *model_; }

 private:
  const MotionPca* model_;
  std::vector<double> cached_;
  bool have_values_ = false, have_jacobian_ = false;
  Eigen::MatrixXd components_, derivatives_;
  Eigen::VectorXd pose_, dmu_;
  Eigen::MatrixXd dx_;
};

class PcaJointObservationCost final : public ceres::CostFunction {
 public:
  /// `frame` and `pose` belong to the same frame and outlive the cost; `index` is the joint's
  /// position in frame->joints(); weight = sqrt(confidence) / sigma_e.
  PcaJointObservationCost(FramePose* pose, priortrack::costs::FrameKinematics* frame, int index,
                          const Eigen::Vector2d& measurement, double weight);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  FramePose* pose_;
  priortrack::costs::JointObservationCost inner_;
  int d_;
  mutable Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor> J_psi_;
};

/// Wraps a frame cost whose blocks are (z, phi, pose psi) so that it acts on (x, mu, z, phi)
/// through psi(mu; x), by the same chain rule (eq. 4.9). Owns `inner`.
class PcaChainCost final : public ceres::CostFunction {
 public:
  PcaChainCost(FramePose* pose, std::unique_ptr<ceres::CostFunction> inner);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  FramePose* pose_;
  std::unique_ptr<ceres::CostFunction> inner_;
  int d_;
  mutable Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J_psi_;
};

class CoefficientCost final : public ceres::CostFunction {
 public:
  /// Residuals (x - target) / (sigma sqrt(lambda)), lambda the model's retained eigenvalues.
  CoefficientCost(const Eigen::VectorXd& target, const Eigen::VectorXd& lambda, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::VectorXd target_, scale_;
};

class PhaseRateCost final : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  PhaseRateCost(double rate, double sigma) : rate_(rate), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    residuals[0] = inv_sigma_ * (parameters[1][0] - parameters[0][0] - rate_);
    if (jacobians) {
      if (jacobians[0]) jacobians[0][0] = -inv_sigma_;
      if (jacobians[1]) jacobians[1][0] = inv_sigma_;
    }
    return true;
  }

 private:
  double rate_, inv_sigma_;
};

}  // namespace priortrack::pca::detail
