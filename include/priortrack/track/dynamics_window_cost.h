// priortrack/track/dynamics_window_cost.h — lambda E_dyn of a window of latent positions under the GPDM dynamics
// (eqs. 6.14-6.17) wrt [x_1..x_T] (+ x_0).
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "priortrack/gp/dynamics_prior.h"

namespace priortrack::costs {

/// lambda E_dyn of the window x_1..x_T after x_0 (eqs. 6.14-6.17). When `previous` is null,
/// x_0 is the first parameter block (first window of a sequence), with its Jacobian by
/// central differences; otherwise x_0 = *previous is held fixed.
class DynamicsWindowCost final : public ceres::CostFunction {
 public:
  DynamicsWindowCost(const gp::DynamicsPrior& prior, int window, double lambda, const double* previous);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  static constexpr double kEpsilon = 1e-8;

 private:
  void residuals_at(const Eigen::VectorXd& x0, const Eigen::MatrixXd& X, double* r, Eigen::MatrixXd* J_r_X,
                    Eigen::MatrixXd* J_ld_X) const;
  const gp::DynamicsPrior* prior_;
  int T_, d_;
  double lambda_;
  const double* previous_;
  double log_det_min_;
  mutable gp::DynamicsPrior::WindowCache cache_;  ///< the residual pass's conditionals, for the Jacobian pass
};

}  // namespace priortrack::costs
