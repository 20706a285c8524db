// src/io/asf_amc_common.h — what the ASF reader, the AMC reader and the ASF/AMC writers share
// (private to io; the public interface is priortrack/io/asf_amc.h).
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>

#include "priortrack/body/skeleton.h"

namespace priortrack::io_detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr int kAsfAmcDigits = 12;  // significant digits written to ASF/AMC files

inline std::string str(std::string_view s) { return std::string(s); }

/// mm per file length unit of a skeleton read from (or to be written as) ASF; 1 when unset.
inline double unit_of(const Skeleton& s) {
  const double u = s.source_length_unit_mm;
  return (u > 0 && std::isfinite(u)) ? u : 1.0;
}

/// The ASF name of a joint: "root" for joint 0.
inline std::string asf_name(const Skeleton& s, int joint) { return joint == 0 ? std::string("root") : s.joint(joint).name; }

}  // namespace priortrack::io_detail
