// tests/support/cost_jacobians.h — the one check of a Ceres cost's analytic Jacobians
// (the idea of ceres::GradientChecker and GTSAM's
// EXPECT_CORRECT_FACTOR_JACOBIANS, done once for every cost in priortrack).
//
//   EXPECT_COST_JACOBIANS(cost, {z, phi, y}, 1e-6) << "joint " << k;
//
// At the given parameter blocks it checks that
//  * the block count and sizes are the cost's, and Evaluate succeeds with finite residuals
//    and finite Jacobians;
//  * the residuals do not depend on whether Jacobians are asked for, and leaving one block's
//    Jacobian out (a constant block, as Ceres does) changes neither the residuals nor the
//    other blocks' Jacobians;
//  * the central-difference Jacobian (step h·max(1, |x_i|)) is finite, and every column of the
//    analytic Jacobian matches it relative to that column's own scale:
//        max_r |J_rc - N_rc| <= tolerance · max_r max(|J_rc|, |N_rc|) + noise_c,
//    noise_c = 100 · eps · max(1, max|r|) / step_c being the rounding error central differences
//    can reach. A global scale would let a translation column (px/mm, ~0.1) hide beside a
//    rotation column (px/rad, ~10^3); per column it cannot.
// The failure message names the block, the column, the worst row and both values.
#pragma once

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

namespace priortrack::testing {

struct CostJacobianCheck {
  double tolerance = 1e-6;  ///< relative to each column's scale
  double step = 1e-6;       ///< central-difference step, times max(1, |x_i|)
};

/// The check EXPECT_COST_JACOBIANS performs (see the file comment).
::testing::AssertionResult cost_jacobians_match(const ceres::CostFunction& cost, const std::vector<Eigen::VectorXd>& blocks,
                                                const CostJacobianCheck& check);
inline ::testing::AssertionResult cost_jacobians_match(const ceres::CostFunction& cost,
                                                       const std::vector<Eigen::VectorXd>& blocks, double tolerance) {
  return cost_jacobians_match(cost, blocks, CostJacobianCheck{tolerance});
}

}  // namespace priortrack::testing

/// EXPECT_COST_JACOBIANS(cost, parameter_blocks, tolerance): checks `cost`'s analytic Jacobians
/// at `parameter_blocks` (a std::vector<Eigen::VectorXd> or a braced list of vectors) against
/// central differences, column by column, relative to `tolerance`. Variadic only so that a
/// braced list's commas pass through the preprocessor.
#define EXPECT_COST_JACOBIANS(cost, ...) EXPECT_TRUE(::priortrack::testing::cost_jacobians_match((cost), __VA_ARGS__))
