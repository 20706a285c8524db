// priortrack/io/asf_amc.h — Acclaim ASF skeletons and AMC motions, CMU dialect.
//
// Thesis 4.1.3 and 5.1.2: training poses are joint-angle vectors taken "as provided in the
// motion capture databases" (the CMU database, ref. [29]); this reader delivers them exactly,
// in radians and mm, on the body/skeleton.h joint model.
//
// ASF: `:units` (length = file units per inch, so mm per unit = 25.4 / length; CMU's
// `length 0.45` gives 56.444 mm per unit; angle deg|rad), `:root` (order, axis, position,
// orientation), `:bonedata` (id, name, direction, length, axis + rotation order, dof, limits;
// bodymass and cofmass are accepted and ignored), `:hierarchy`. AMC: `:FULLY-SPECIFIED`,
// `:DEGREES` or `:RADIANS` (default: the ASF angle unit), frame numbers, bones in any order
// per frame, bones without DOFs omitted or listed without values. CRLF and LF both accepted.
//
// Acclaim semantics (as in CMU's own viewer): with C_b the bone's `axis` rotation and M_b its
// DOF rotation, the world rotation of bone b is
//
//   world_R_b = world_R_parent * C_b * M_b * C_b^-1,
//
// where "axis a1 a2 a3 XYZ" means C = Rz(a3) * Ry(a2) * Rx(a1) (the listed axes applied
// first to last; value i belongs to letter i of the order) and "dof rx ry rz" means
// M = Rz(v_rz) * Ry(v_ry) * Rx(v_rx). A bone starts where its parent ends (children of the
// root start at the root) and ends at start + world_R_b * direction * length; `direction` is
// given in the world frame of the rest pose.
//
// Mapping to Skeleton (body/skeleton.h): every ASF bone becomes a joint placed at the bone's
// start (its parent's end), with offset = parent bone direction * length in mm (zero for
// children of the root; rest frames are world-aligned), dof_frame C = the bone's `axis`, and
// rotation composition = the dof list reversed. Each leaf bone gets an end site "<bone>_end"
// at its tip. The root is joint 0, named "root", with the `order` channels, offset = `position`
// and dof_frame = `orientation` (angles in the root `axis` order). Joints follow the hierarchy
// depth first, children in the order listed. Channels keep the ASF dof order, so an AMC line
// maps to consecutive DOFs. Translation DOFs (root, or bones whose axis is the identity) are in
// mm along the parent-frame axes; limits are stored in radians (rotations) and mm (translations).
//
//   Skeleton s = read_asf("07.asf");             // 38 joints, 62 DOFs, 56.444 mm per unit
//   Motion m = read_amc("07_01.amc", s);          // 316 frames at 120 Hz
//   write_amc("copy.amc", m);                     // :DEGREES, ASF length units
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "priortrack/body/skeleton.h"
#include "priortrack/motion/motion.h"

namespace priortrack {

/// Parses ASF text; `source` names the file in error messages. Throws ParseError
/// ("source:line: expected X, found Y").
Skeleton parse_asf(std::string_view text, const std::string& source);
Skeleton read_asf(const std::filesystem::path& path);

/// Parses AMC text against `skeleton` (from parse_asf, or any ASF-compatible skeleton; values
/// are read in the order format_asf would list the DOFs). Throws ParseError on unknown bones,
/// wrong value counts, bad numbers, NaN/inf, missing bones in a frame, non-consecutive frame
/// numbers. `frame_time` in seconds (AMC has no rate field; CMU captures at 120 Hz).
Motion parse_amc(std::string_view text, const Skeleton& skeleton, const std::string& source,
                 double frame_time = 1.0 / 120.0);
Motion read_amc(const std::filesystem::path& path, const Skeleton& skeleton, double frame_time = 1.0 / 120.0);

/// True if the skeleton can be written as ASF: it came from ASF, or has the same structure (all
/// children of a joint at one offset — the parent bone's end —, children of the root at the
/// root, orthonormal dof frames, each rotation channel used once in the composition, no joint
/// other than joint 0 named "root", bone names that are one token, not begin/end, not a number
/// and not starting with ':' or '#'). Otherwise `why` says which joint
/// breaks which rule (a BVH skeleton usually fails the first: siblings at different offsets).
bool is_asf_compatible(const Skeleton& skeleton, std::string* why = nullptr);

/// ASF text in the CMU layout, lengths in the skeleton's source unit (mm per unit =
/// source_length_unit_mm), angles in degrees, 12 significant digits, axes as "a b c XYZ".
/// Joint 0 is written as "root" whatever its name; end sites are implied by the leaf bones;
/// each bone's dof line lists the rotations in reversed composition order (so a BVH-form
/// "Zrotation Xrotation Yrotation" joint becomes "dof ry rx rz").
std::string format_asf(const Skeleton& skeleton);
/// AMC text (:FULLY-SPECIFIED, :DEGREES, frames numbered from 1), same units as format_asf.
std::string format_amc(const Motion& motion);
/// Atomic writes. Throw InvalidArgument if the skeleton is not ASF-compatible.
void write_asf(const std::filesystem::path& path, const Skeleton& skeleton);
void write_amc(const std::filesystem::path& path, const Motion& motion);

}  // namespace priortrack
