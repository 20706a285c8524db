// priortrack/io/motion_file.h — one entry point for every command that reads motion files.
//
// A motion argument is `FILE` or `FILE:START:END` (frame indices, END exclusive, either may be
// empty; `005_01.bvh:1:` drops an added T-pose frame). AMC files find their skeleton: an
// explicit ASF path, else the CMU convention `NN.asf` beside `NN_MM.amc`, else the only `.asf`
// in that folder; anything else is a clear error.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "priortrack/io/bvh.h"
#include "priortrack/motion/motion.h"

namespace priortrack {

struct MotionSpec {
  std::filesystem::path file;
  std::optional<int> start;  ///< first frame (inclusive)
  std::optional<int> end;    ///< end frame (exclusive)
};

/// Splits "FILE[:START:END]". A path that exists as given is taken whole.
MotionSpec parse_motion_spec(const std::string& argument);

/// The ASF for an AMC file (see above). Throws InvalidArgument naming what was tried.
std::filesystem::path find_asf_for(const std::filesystem::path& amc);

/// Loads .amc (with `asf` or the discovered skeleton), .bvh, or .asf (one rest frame).
Motion load_motion(const std::string& argument, const std::optional<std::filesystem::path>& asf = std::nullopt,
                   const BvhReadOptions& bvh = {});
/// Skeleton of an .asf, .bvh or .amc (via its ASF) file.
Skeleton load_skeleton(const std::filesystem::path& path, const BvhReadOptions& bvh = {});

/// Writes .bvh or .amc (+ .asf beside it if `write_skeleton`) by extension, atomically;
/// converts ASF skeletons to BVH form for .bvh. Throws InvalidArgument for other extensions.
void save_motion(const std::filesystem::path& path, const Motion& motion, bool write_skeleton = true);

/// CMU subject id of a file name ("07_11.amc" -> "07", "005_01.bvh" -> "05"), or the stem.
std::string subject_label(const std::filesystem::path& file);

}  // namespace priortrack
