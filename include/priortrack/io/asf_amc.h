// priortrack/io/asf_amc.h — Acclaim ASF skeletons and AMC motions, CMU dialect.
//
// ASF: `:units` (length = file units per inch, so mm per unit = 25.4 / length; angle deg|rad),
// `:root` (order, axis, position, orientation), `:bonedata` (id, name, direction, length,
// axis + rotation order, dof, limits), `:hierarchy`. AMC: `:FULLY-SPECIFIED`, `:DEGREES` or
// `:RADIANS`, frame numbers, bones in any order per frame. CRLF and LF both accepted.
//
// Mapping to Skeleton (body/skeleton.h): every ASF bone becomes a joint placed at the bone's
// start (its parent's end), with offset = parent bone direction * length (world-aligned rest
// frames), dof_frame C = the bone's `axis`, and rotation composition = the dof list reversed
// (`dof rx ry rz` means R = Rz Ry Rx). Each leaf bone gets an end site "<bone>_end" at its
// tip. The root is joint 0 with the `order` channels.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "priortrack/body/skeleton.h"
#include "priortrack/motion/motion.h"

namespace priortrack {

/// Parses ASF text; `source` names the file in error messages. Throws ParseError.
Skeleton parse_asf(std::string_view text, const std::string& source);
Skeleton read_asf(const std::filesystem::path& path);

/// Parses AMC text against `skeleton` (from parse_asf). Throws ParseError on unknown bones,
/// wrong value counts, bad numbers, NaN, missing frames.
Motion parse_amc(std::string_view text, const Skeleton& skeleton, const std::string& source,
                 double frame_time = 1.0 / 120.0);
Motion read_amc(const std::filesystem::path& path, const Skeleton& skeleton, double frame_time = 1.0 / 120.0);

/// True if the skeleton can be written as ASF (it came from ASF, or has the same structure).
bool is_asf_compatible(const Skeleton& skeleton, std::string* why = nullptr);

std::string format_asf(const Skeleton& skeleton);
std::string format_amc(const Motion& motion);
/// Atomic writes. Throw InvalidArgument if the skeleton is not ASF-compatible.
void write_asf(const std::filesystem::path& path, const Skeleton& skeleton);
void write_amc(const std::filesystem::path& path, const Motion& motion);

}  // namespace priortrack
