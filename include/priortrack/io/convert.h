// priortrack/io/convert.h — exact conversions between skeleton conventions.
//
// Every joint's local transform is parent_T_joint = Translate(offset + t) * L with the local
// rotation L = C * R(q) * C^T (body/skeleton.h). ASF joints rotate in a constant frame C and
// may have 1 or 2 rotation DOFs; BVH joints rotate in their own frame (C = I) with 3 channels.
// Both conversions below re-express L (and t) per joint and per frame, so every joint's world
// position and orientation are kept to floating-point precision whenever the target channels
// can represent L:
//
//   to_bvh_form:          angles' = matrix_to_euler(L, order, previous frame's angles')
//   transfer_to_skeleton: R_t(q') = C_t^T * L * C_t, fitted by fit_axis_angles to the target's
//                         rotation channels (composition order), previous frame as reference
//
// The reference keeps angles continuous across frames (no 2*pi jumps, gimbal-lock frames keep
// the previous third angle). Units: mm and radians, as in Motion.
//
//   Motion asf = read_amc("07_01.amc", read_asf("07.asf"));
//   Motion bvh = to_bvh_form(asf, "ZXY");                 // write_bvh() accepts it
//   Motion back = transfer_to_skeleton(bvh, asf.skeleton);  // same DOFs as `asf`, exact
#pragma once

#include <string_view>

#include "priortrack/motion/motion.h"

namespace priortrack {

/// The same motion on a BVH-representable skeleton: identity dof_frame everywhere, three
/// rotation channels in `order` (e.g. "ZXY", any order parse_axis_order accepts) on every joint
/// that is not an end site — joints without rotation DOFs get three channels that stay zero,
/// because many BVH importers reject "CHANNELS 0" —, translation channels kept first, in file
/// order, with their limits (rotation limits do not survive a change of channels and are
/// dropped). Offsets, names and joint order are unchanged; world joint transforms are unchanged.
/// A joint whose frame is already the identity and whose three rotations compose in `order`
/// keeps its values bit for bit. Throws InvalidArgument for an invalid order.
Motion to_bvh_form(const Motion& motion, std::string_view order = "ZXY");

/// The motion re-expressed on `target` (same joint names; e.g. an ASF skeleton the BVH was
/// written from): per joint, the local rotation is decomposed into the target's channels, and
/// the local translation offset + t is given to the target's translation channels (minus the
/// target's offset). Target joint 0 takes the source joint of the same name, else source joint 0.
/// Exact when the target's DOFs can represent the rotations; otherwise the closest Euler fit is
/// used and `max_residual_rad` (if given) reports the largest rotation misfit over all joints
/// and frames (0 when exact up to rounding). Throws InvalidArgument when a target joint with
/// DOFs has no source joint of that name, when a mapped joint's parent differs, or when a target
/// joint has more than three rotation channels.
Motion transfer_to_skeleton(const Motion& motion, const Skeleton& target, double* max_residual_rad = nullptr);

}  // namespace priortrack

namespace priortrack {

/// The joint that the body hangs from: starting at the root, while a joint has exactly one
/// child and that child has children, descend (e.g. iClone `RL_BoneRoot` -> `CC_Base_Hip`).
int body_root(const Skeleton& skeleton);

/// The motion with the chain above body_root() collapsed: the body root becomes joint 0 with
/// world translation channels (X/Y/Z position, mm) and three world rotation channels (its own
/// rotation order when it has three rotation channels, else ZYX), identity dof_frame and zero
/// offset; every other joint keeps its channels and values. World positions of all remaining
/// joints are unchanged. Motions whose root already is the body root are returned as they are.
/// Used so that files of one skeleton family with different root layouts (the bundled iClone
/// files) share one pose vector.
Motion canonicalize_root(const Motion& motion);

}  // namespace priortrack
