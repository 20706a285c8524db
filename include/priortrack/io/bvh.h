// priortrack/io/bvh.h — Biovision BVH motions.
//
// Reads any channel order per joint, 3 or 6 channels on any joint, End Site, `Frame Time`,
// tabs or spaces, CRLF or LF; the dialects of common exporters (CMU MotionBuilder-style and
// 3dsMax-style releases, iClone / Character Creator with RL_BoneRoot or CC_Base_Hip roots).
// BVH has no unit field: the length unit is given, or guessed from the rest-pose height.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "priortrack/motion/motion.h"

namespace priortrack {

struct BvhReadOptions {
  /// mm per BVH length unit; 0 = guess from the rest height of the skeleton (a human is taken
  /// to be 0.5..2.5 m tall; the candidates are mm, cm, inch, dm-ish CMU units and m).
  double length_unit_mm = 0.0;
};

struct BvhWriteOptions {
  double length_unit_mm = 10.0;  ///< mm per unit written (default cm)
  int precision = 9;             ///< significant digits of every value
};

Motion parse_bvh(std::string_view text, const std::string& source, const BvhReadOptions& options = {});
Motion read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {});

/// The motion must be BVH-representable (identity dof_frame, rotations compose in file
/// order); use to_bvh_form() (io/convert.h) first for ASF skeletons. Throws InvalidArgument.
std::string format_bvh(const Motion& motion, const BvhWriteOptions& options = {});
void write_bvh(const std::filesystem::path& path, const Motion& motion, const BvhWriteOptions& options = {});

}  // namespace priortrack
