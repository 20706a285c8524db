// priortrack/io/convert.h — exact conversions between skeleton conventions.
//
// ASF joints rotate in a constant frame C (local rotation C R C^T) and may have 1 or 2
// rotation DOFs; BVH joints rotate in their own frame with 3 channels. These conversions keep
// every joint's world position (to floating-point precision) and are used by `convert`.
#pragma once

#include "priortrack/motion/motion.h"

namespace priortrack {

/// The same motion on a BVH-representable skeleton: identity dof_frame everywhere, three
/// rotation channels (in `order`, e.g. "ZXY") on every joint that rotates, root translation
/// channels kept. World joint positions are unchanged.
Motion to_bvh_form(const Motion& motion, std::string_view order = "ZXY");

/// The motion re-expressed on `target` (same joint names; e.g. an ASF skeleton the BVH was
/// written from): per joint, the rest-relative local rotation is decomposed into the target's
/// channels. Exact when the target's DOFs can represent the rotations; otherwise the least-
/// squares fit is used and `max_residual_rad` (if given) reports the largest rotation misfit.
Motion transfer_to_skeleton(const Motion& motion, const Skeleton& target, double* max_residual_rad = nullptr);

}  // namespace priortrack
