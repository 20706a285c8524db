// priortrack/io/bvh.h — Biovision BVH motions.
//
// The second source of training data (thesis 5.1.2: poses as provided by the mocap files):
// CMU motions in BVH releases and retargets, read onto the body/skeleton.h joint model.
//
// A BVH joint is placed at OFFSET in its parent's frame and moved by its channels, listed in
// CHANNELS order; rotation channels compose in that order (the convention of every common
// exporter): "Zrotation Yrotation Xrotation" means local_R = Rz * Ry * Rx, so
//
//   parent_T_joint = Translate(OFFSET + t) * R_c1 * R_c2 * R_c3,
//
// the body/skeleton.h convention with identity dof_frame. Position channels add to OFFSET, except
// on a joint below the root whose position values average within 25 % of its OFFSET's length of
// the OFFSET (exporters that store the whole local translation there, e.g. Axis Neuron's six
// channels per joint): those values are read as the translation itself (OFFSET subtracted), so
// the bones keep their rest lengths.
//
// Reads any channel order per joint, any channel count on any joint (3 or 6 usually), End Site
// (a joint named "<parent>_end", as for ASF leaf bones; "<parent>_end2"... if that name is
// taken), `Frame Time`, tabs or spaces, CRLF or LF, blank lines, trailing whitespace, joint
// names with spaces (joined by single spaces). Tested on the dialects of the CMU
// MotionBuilder-style and 3dsMax-style releases and on iClone / Character Creator files with
// RL_BoneRoot or CC_Base_Hip roots. Frame lines must hold exactly the hierarchy's channel count.
//
// BVH has no unit field: BvhReadOptions::length_unit_mm gives it, or it is guessed from the
// extent of the rest pose (the largest side of the bounding box of all joints with every
// channel at zero: the height, or the arm span of a T-pose) — see guess_bvh_length_unit_mm.
// The chosen unit is recorded in Skeleton::source_length_unit_mm. Units in the Motion: mm and
// radians.
//
//   Motion m = read_bvh("005_01.bvh");             // cm guessed: 100 joints, 60 fps
//   write_bvh("copy.bvh", m, {.length_unit_mm = 10.0});
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "priortrack/motion/motion.h"

namespace priortrack {

struct BvhReadOptions {
  /// mm per BVH length unit; 0 = guess from the rest extent (guess_bvh_length_unit_mm).
  double length_unit_mm = 0.0;
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

struct BvhWriteOptions {
  double length_unit_mm = 10.0;  ///< mm per unit written (default cm)
  /// Significant digits of every value; at least 6 decimals are always kept, so angles in
  /// degrees round-trip to < 1e-6 degree whatever their size. Valid range 1..17.
  int precision = 9;

  /// False (and `why`) for a non-positive or non-finite unit or a precision outside 1..17.
  bool IsValid(std::string* why = nullptr) const;
};

/// The unit (mm per file unit) that makes a rest pose `extent` file units tall a human:
/// among mm (1), cm (10), inch (25.4), CMU ASF units (25.4 / 0.45 = 56.444: the CMU BVH
/// releases keep the ASF lengths, e.g. LeftUpLeg OFFSET = lhipjoint direction * length) and
/// m (1000), those giving 0.5..2.5 m, the one closest to 1.7 m (ratio-wise); if none fits, the
/// closest overall; 10 (cm) for a zero or non-finite extent. Ambiguities are inherent (a 1 m
/// child in inches looks like a 2.3 m adult in CMU units): pass the unit when it is known.
double guess_bvh_length_unit_mm(double extent);

/// Parses BVH text; `source` names the file in error messages and gives the skeleton its name
/// (the file stem). Throws ParseError ("source:line: expected X, found Y").
Motion parse_bvh(std::string_view text, const std::string& source, const BvhReadOptions& options = {});
Motion read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {});

/// True if the skeleton can be written as BVH: identity dof_frame on every joint, rotation
/// composition equal to file order, end sites without channels or children, joint names that
/// survive tokenising (no tabs or line breaks, single inner spaces, no lone "{" word).
bool is_bvh_compatible(const Skeleton& skeleton, std::string* why = nullptr);

/// The motion must be BVH-compatible; use to_bvh_form() (io/convert.h) first for ASF skeletons.
/// Joints are written depth first (children in index order), end sites as "End Site".
/// Throws InvalidArgument.
std::string format_bvh(const Motion& motion, const BvhWriteOptions& options = {});
void write_bvh(const std::filesystem::path& path, const Motion& motion, const BvhWriteOptions& options = {});

}  // namespace priortrack
