// src/io/skeleton_forms.h — private helpers shared by the ASF/AMC and BVH writers and the
// convention conversions: how a joint's channels are listed in each file dialect.
#pragma once

#include <string>
#include <vector>

#include "priortrack/body/skeleton.h"

namespace priortrack::io_detail {

/// Order in which an ASF `dof` line (and an AMC bone line) lists the joint's channels, as
/// indices into joint.channels: translation channels stay where they are, the rotation slots
/// take the rotation channels in reversed composition order (ASF `dof rx ry rz` means
/// R = Rz Ry Rx). The identity for joints read from ASF.
std::vector<int> asf_dof_order(const Joint& joint);

/// True if joint.composition lists each rotation channel exactly once (any order).
bool composition_is_permutation(const Joint& joint);

/// True if `m` is a rotation matrix to `tolerance` (orthonormal, determinant +1).
bool is_rotation_matrix(const Eigen::Matrix3d& m, double tolerance = 1e-9);

/// True if `name` can be written as one token (no whitespace, braces or parentheses).
bool is_plain_name(const std::string& name);

/// True if `name` survives as an ASF bone name and an AMC line label: one token, not starting
/// with ':' (section keyword) or '#' (comment), not begin/end/root, not an integer (an AMC
/// frame number).
bool is_asf_bone_name(const std::string& name);

}  // namespace priortrack::io_detail
