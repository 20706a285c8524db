// src/motion/motion_messages.h — how the motion area's error messages name a motion. Private.
#pragma once

#include <string>

#include "priortrack/motion/motion.h"

namespace priortrack::detail {

/// The motion's source (its file) for messages, or "motion" when it has none.
inline std::string motion_name(const Motion& m) { return m.source.empty() ? std::string("motion") : m.source; }

}  // namespace priortrack::detail
