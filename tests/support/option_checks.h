// tests/support/option_checks.h — one check for the Options structs' IsValid(std::string*):
//
//   expect_option_checks<BatchOptions>({{"threads", [](auto& o) { o.threads = -1; }}});
//
// The defaults must be valid; each case changes one field and must make IsValid false with a
// message that names the field (the case's name). Failures name the struct and the case.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace priortrack::testing {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

template <class Options>
struct OptionCase {
  std::string field;                   ///< the message must name it
  std::function<void(Options&)> make_invalid;
};

template <class Options>
void expect_option_checks(const std::string& struct_name, const std::vector<OptionCase<Options>>& cases,
                          const Options& defaults = Options{}) {
  std::string why;
  EXPECT_TRUE(defaults.IsValid(&why)) << struct_name << ": the defaults are invalid: " << why;
  EXPECT_TRUE(defaults.IsValid(nullptr)) << struct_name << ": IsValid(nullptr) on the defaults";
  for (const OptionCase<Options>& c : cases) {
    Options o = defaults;
    c.make_invalid(o);
    why.clear();
    EXPECT_FALSE(o.IsValid(&why)) << struct_name << ": case '" << c.field << "' was accepted";
    EXPECT_NE(why.find(c.field), std::string::npos)
        << struct_name << ": case '" << c.field << "': the message does not name the field: " << why;
    EXPECT_FALSE(o.IsValid(nullptr)) << struct_name << ": case '" << c.field << "' with a null error";
  }
}

}  // namespace priortrack::testing
