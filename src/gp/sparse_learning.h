// src/gp/sparse_learning.h — the sparse branch of Gpdm::learn (gp/sparse_gpdm.h).
#pragma once

#include <Eigen/Core>

#include "priortrack/gp/gpdm.h"

namespace priortrack::gp::detail {

/// Learns from the prepared training set and initial latent positions; `options.inducing` is
/// M (< N). Throws InvalidArgument when M is too small or too large for the sequences.
Gpdm learn_sparse_gpdm(const TrainingSet& data, Eigen::MatrixXd X, const RbfKernel& pose_kernel,
                       const LinearRbfKernel& dynamics_kernel, double dynamics_weight, const GpdmOptions& options,
                       LearnSummary* summary);

}  // namespace priortrack::gp::detail
