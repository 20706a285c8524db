// src/gp/learn_common.h — checks and helpers shared by the SGPLVM and GPDM learners.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "priortrack/gp/optimizer.h"
#include "priortrack/gp/pose_prior.h"

namespace priortrack::gp::detail {

/// Sizes of the GPDM's two kernels' parameter blocks: beta (pose, RBF) and alpha (dynamics,
/// linear + RBF), as the learners lay out their parameter vectors.
inline constexpr int kBeta = RbfKernel::kNumParameters;
inline constexpr int kAlpha = LinearRbfKernel::kNumParameters;

/// Throws InvalidArgument naming the constant columns of `Y` unless a W prior is used.
void require_no_constant_columns(const Eigen::Ref<const Eigen::MatrixXd>& Y, double tolerance, double w_prior_variance,
                                 const char* who);

/// Sets the (mean-subtracted) constant columns of Y exactly to zero. Mean subtraction leaves
/// rounding residue (~1e-14) in them; with a W prior the optimiser could otherwise shrink the
/// kernel scale far enough (beta1 -> 0, beta3 -> infinity, W -> 0: an exact symmetry of the
/// likelihood) to model that residue as signal.
void zero_constant_columns(Eigen::MatrixXd& Y, double tolerance);

/// Rows `rows` of M.
Eigen::MatrixXd gather_rows(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::vector<int>& rows);

/// Adds `next` (a later stage of the same learning run) to `total`.
void accumulate_summary(LearnSummary& total, const LearnSummary& next, bool first);

/// Throws Error("<who>: learning failed: ...") unless the learned parameters are usable.
void require_usable(const LearnSummary& summary, bool parameters_finite, const char* who);

}  // namespace priortrack::gp::detail
