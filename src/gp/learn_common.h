// src/gp/learn_common.h — checks and helpers shared by the SGPLVM and GPDM learners.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "priortrack/gp/optimizer.h"
#include "priortrack/gp/pose_prior.h"

namespace priortrack::gp::detail {

/// Throws InvalidArgument naming the constant columns of `Y` unless a W prior is used.
void require_no_constant_columns(const Eigen::Ref<const Eigen::MatrixXd>& Y, double tolerance, double w_prior_variance,
                                 const char* who);

/// Rows `rows` of M.
Eigen::MatrixXd gather_rows(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::vector<int>& rows);

/// Adds `next` (a later stage of the same learning run) to `total`.
void accumulate_summary(LearnSummary& total, const LearnSummary& next, bool first);

/// Throws Error("<who>: learning failed: ...") unless the learned parameters are usable.
void require_usable(const LearnSummary& summary, bool parameters_finite, const char* who);

}  // namespace priortrack::gp::detail
