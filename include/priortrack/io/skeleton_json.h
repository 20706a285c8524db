// priortrack/io/skeleton_json.h — lossless JSON form of a Skeleton, for model files.
//
// Learned priors store the skeleton their poses refer to, so that tracking and sampling can
// use "the prior's skeleton" without the original mocap files. Every field of Joint is kept
// (offsets in mm, dof_frame row-major, channels, limits in native units, composition), doubles
// written with round-trip precision.
#pragma once

#include <string>
#include <string_view>

#include "priortrack/body/skeleton.h"

namespace priortrack {

std::string skeleton_to_json(const Skeleton& skeleton);
/// Throws ParseError (with `source`) on malformed input.
Skeleton skeleton_from_json(std::string_view text, const std::string& source);

}  // namespace priortrack
