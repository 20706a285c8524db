// priortrack/track/second_difference_cost.h — the smoothness term (c - 2b + a) / sigma of three consecutive frames'
// blocks (root position, pose) wrt [a, b, c].
// Thread-safety: a cost keeps mutable workspaces (FrameKinematics' FK cache, the GP
// workspaces), so one cost object may be evaluated by one thread at a time only. Every solve in
// priortrack sets ceres::Solver::Options::num_threads = 1 for this reason; tracking runs in
// parallel by giving each run its own problem and costs (track/batch.h).
#pragma once

#include <ceres/ceres.h>

namespace priortrack::costs {

class SecondDifferenceCost final : public ceres::CostFunction {
 public:
  SecondDifferenceCost(int size, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  int n_;
  double inv_sigma_;
};

}  // namespace priortrack::costs
