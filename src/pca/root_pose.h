// src/pca/root_pose.h — the root's global pose g = (z, o) as world rotation and position, to
// and from the root joint's DOFs (private helper of the pca area).
//
// For the root (parent = world), body/skeleton.h gives
//   world_R_root = C R(q) C^T,   world_p_root = offset + t(q)
// so R(q) = C^T world_R_root C, fitted onto the root's rotation channels by fit_axis_angles
// (exact: the root of every supported skeleton has three rotation channels), and t = p - offset.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "priortrack/body/skeleton.h"

namespace priortrack::pca::detail {

/// Throws InvalidArgument unless the root has three translation and three rotation channels.
void require_free_root(const Skeleton& skeleton, const char* who);

/// world_R_root and world_p_root (mm) of a DOF vector.
void root_of_dofs(const Skeleton& skeleton, const Eigen::VectorXd& dofs, Eigen::Matrix3d* world_R_root,
                  Eigen::Vector3d* world_p_root);

/// Writes the root's channels of `dofs` so that the root has this world pose; the rotation
/// angles stay near the values already in `dofs` (continuity).
void set_root_dofs(const Skeleton& skeleton, const Eigen::Matrix3d& world_R_root, const Eigen::Vector3d& world_p_root,
                   Eigen::VectorXd* dofs);

}  // namespace priortrack::pca::detail
