// tests/motion/motion_test_data.h — what several motion tests share.
#pragma once

#include "priortrack/motion/parameterization.h"

namespace priortrack::testing {

/// The angular parameterisations (every one but Positions).
inline constexpr Parameterization kAngular[] = {Parameterization::Euler, Parameterization::Quaternion,
                                                Parameterization::ExpMap, Parameterization::CosSin};

}  // namespace priortrack::testing
