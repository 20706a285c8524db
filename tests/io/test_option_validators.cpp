// IsValid of the io area's Options structs (tests/support/option_checks.h), and that the readers
// refuse invalid options with the message.
#include <gtest/gtest.h>

#include "priortrack/core/error.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/training_set.h"
#include "support/option_checks.h"

namespace priortrack {
namespace {

using testing::kInf;
using testing::kNaN;

TEST(OptionValidators, BvhReadOptions) {
  testing::expect_option_checks<BvhReadOptions>("BvhReadOptions", {
      {"length_unit_mm", [](auto& o) { o.length_unit_mm = -1; }},
      {"length_unit_mm", [](auto& o) { o.length_unit_mm = kNaN; }},
      {"length_unit_mm", [](auto& o) { o.length_unit_mm = kInf; }},
  });
  BvhReadOptions bad;
  bad.length_unit_mm = -2;
  try {
    parse_bvh("HIERARCHY\n", "in.bvh", bad);
    FAIL() << "parse_bvh accepted length_unit_mm = -2";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("in.bvh"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("length_unit_mm"), std::string::npos) << e.what();
  }
}

TEST(OptionValidators, BvhWriteOptions) {
  testing::expect_option_checks<BvhWriteOptions>("BvhWriteOptions", {
      {"length_unit_mm", [](auto& o) { o.length_unit_mm = 0; }},
      {"length_unit_mm", [](auto& o) { o.length_unit_mm = kNaN; }},
      {"precision", [](auto& o) { o.precision = 0; }},
      {"precision", [](auto& o) { o.precision = 18; }},
  });
}

TEST(OptionValidators, TrainingSetOptions) {
  testing::expect_option_checks<TrainingSetOptions>("TrainingSetOptions", {
      {"subsample", [](auto& o) { o.subsample = 0; }},
      {"command", [](auto& o) { o.command.clear(); }},
  });
  TrainingSetOptions bad;
  bad.subsample = 0;
  EXPECT_THROW(load_training_set({"a.bvh"}, bad, std::nullopt, BvhReadOptions{}), InvalidArgument);
}

}  // namespace
}  // namespace priortrack
