// IsValid of the pca area's MotionSourceOptions (tests/support/option_checks.h), and that the
// loader refuses invalid options.
#include <gtest/gtest.h>

#include "priortrack/core/error.h"
#include "priortrack/pca/motion_sources.h"
#include "support/option_checks.h"

namespace priortrack::pca {
namespace {

TEST(OptionValidators, MotionSourceOptions) {
  testing::expect_option_checks<MotionSourceOptions>("MotionSourceOptions", {
      {"length_unit_mm", [](auto& o) { o.bvh.length_unit_mm = -1; }},
  });
  MotionSourceOptions bad;
  bad.bvh.length_unit_mm = testing::kNaN;
  EXPECT_THROW(load_motion_sources({"missing.bvh"}, bad), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::pca
