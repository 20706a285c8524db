// The test suite's own rules (tests/support/test_support.h): when a test may skip, and that
// scripts/test.sh's data manifest lists every bundled file a test names.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <ceres/sized_cost_function.h>

#include "support/cost_jacobians.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

// Sets environment variables for one scope and restores them afterwards.
class ScopedEnv {
 public:
  void set(const char* name, const char* value) {
    if (!saved_.count(name)) {
      const char* old = std::getenv(name);
      saved_[name] = old ? std::optional<std::string>(old) : std::nullopt;
    }
    if (value) ::setenv(name, value, 1);
    else ::unsetenv(name);
  }
  ~ScopedEnv() {
    for (const auto& [name, value] : saved_) {
      if (value) ::setenv(name.c_str(), value->c_str(), 1);
      else ::unsetenv(name.c_str());
    }
  }

 private:
  std::map<std::string, std::optional<std::string>> saved_;
};

TEST(TestSupport, SkippingIsForbiddenUnderCiOrAnExplicitDataFolder) {
  struct Case {
    const char* ci;
    const char* data;
    bool forbidden;
    const char* reason;
  };
  const Case cases[] = {
      {nullptr, nullptr, false, ""},
      {"false", nullptr, false, ""},
      {"0", "", false, ""},
      {"true", nullptr, true, "CI=true"},
      {"1", nullptr, true, "CI=1"},
      {nullptr, "/data", true, "PRIORTRACK_DATA=/data"},
      {"true", "/data", true, "CI=true, PRIORTRACK_DATA=/data"},
  };
  for (const Case& c : cases) {
    ScopedEnv env;
    env.set("CI", c.ci);
    env.set("PRIORTRACK_DATA", c.data);
    const std::string name = std::string("CI=") + (c.ci ? c.ci : "(unset)") + " PRIORTRACK_DATA=" + (c.data ? c.data : "(unset)");
    EXPECT_EQ(testing::skipping_forbidden(), c.forbidden) << name;
    EXPECT_EQ(testing::skipping_forbidden_reason(), c.reason) << name;
    const std::string message = testing::skip_message("found");
    EXPECT_EQ(message.rfind(c.forbidden ? "would skip, but skipping is forbidden" : "skipped: ", 0), 0u)
        << name << ": " << message;
  }
}

// A helper that skips through the macro: with skipping forbidden it must record a fatal
// failure, and otherwise a skip. Checked through the test-part results it leaves behind.
void skip_unless_false() { PRIORTRACK_SKIP_UNLESS(false) << "deliberately"; }

TEST(TestSupport, SkipMacroFailsWhenSkippingIsForbidden) {
  ScopedEnv env;
  env.set("CI", "true");
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD,
                                                        &results);
    skip_unless_false();
  }
  ASSERT_EQ(results.size(), 1);
  EXPECT_TRUE(results.GetTestPartResult(0).fatally_failed());
  EXPECT_NE(std::string(results.GetTestPartResult(0).message()).find("deliberately"), std::string::npos);

  env.set("CI", nullptr);
  env.set("PRIORTRACK_DATA", nullptr);
  ::testing::TestPartResultArray relaxed;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD,
                                                        &relaxed);
    skip_unless_false();
  }
  ASSERT_EQ(relaxed.size(), 1);
  EXPECT_TRUE(relaxed.GetTestPartResult(0).skipped());
}

TEST(TestSupport, DataManifestListsEveryBundledFileTheTestsName) {
  std::ifstream manifest(testing::source_dir() / "tests" / "support" / "required_data.txt");
  ASSERT_TRUE(manifest) << "tests/support/required_data.txt not found";
  std::set<std::string> listed;
  for (std::string line; std::getline(manifest, line);)
    if (!line.empty() && line[0] != '#') listed.insert(line);
  const std::regex data_path(R"re("((cmu|cmu-bvh-[a-z]+|bench)/[^" ]+\.(amc|asf|bvh|txt))")re");
  int seen = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(testing::source_dir() / "tests")) {
    const auto ext = entry.path().extension();
    if (ext != ".cpp" && ext != ".h") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    for (auto it = std::sregex_iterator(s.begin(), s.end(), data_path); it != std::sregex_iterator(); ++it) {
      ++seen;
      EXPECT_TRUE(listed.count((*it)[1].str()))
          << entry.path().filename().string() << " reads " << (*it)[1].str() << ", which required_data.txt does not list";
    }
  }
  EXPECT_GT(seen, 20) << "the scan found too few data paths to be scanning the test sources";
}

// r = (1000 sin a + 0.1 t, 1 / t): a rotation-like column of scale 10^3 beside a translation-like
// one of scale 0.1. `t_gain` scales the analytic d r0 / d t; `leak` makes the Jacobian of block 0
// depend on whether block 1's is asked for.
class TwoScaleCost final : public ceres::SizedCostFunction<2, 1, 1> {
 public:
  explicit TwoScaleCost(double t_gain = 1.0, bool leak = false) : t_gain_(t_gain), leak_(leak) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double a = p[0][0], t = p[1][0];
    r[0] = 1000 * std::sin(a) + 0.1 * t;
    r[1] = 1.0 / t;
    if (J && J[0]) {
      J[0][0] = 1000 * std::cos(a) * (leak_ && !J[1] ? 1.01 : 1.0);
      J[0][1] = 0.0;
    }
    if (J && J[1]) {
      J[1][0] = 0.1 * t_gain_;
      J[1][1] = -1.0 / (t * t);
    }
    return true;
  }

 private:
  double t_gain_;
  bool leak_;
};

TEST(CostJacobians, ACorrectCostPasses) {
  EXPECT_COST_JACOBIANS(TwoScaleCost(), {Eigen::VectorXd::Constant(1, 0.3), Eigen::VectorXd::Constant(1, 2.0)}, 1e-7);
}

TEST(CostJacobians, ASmallColumnIsJudgedOnItsOwnScale) {
  // d r0 / d t off by 0.1 %: an error of 1e-4, invisible beside the 10^3 column of a global
  // scale (1e-6 x 955 = 1e-3) but 1000 times the per-column tolerance.
  const TwoScaleCost wrong(1.001);
  const std::vector<Eigen::VectorXd> blocks = {Eigen::VectorXd::Constant(1, 0.3), Eigen::VectorXd::Constant(1, 2.0)};
  const auto result = testing::cost_jacobians_match(wrong, blocks, 1e-6);
  EXPECT_FALSE(result);
  EXPECT_NE(std::string(result.message()).find("block 1 column 0 row 0"), std::string::npos) << result.message();
  // The whole-matrix comparison it replaces lets the same error through.
  Eigen::MatrixXd analytic(2, 2), numeric(2, 2);
  analytic << 1000 * std::cos(0.3), 0.1 * 1.001, 0.0, -0.25;
  numeric << 1000 * std::cos(0.3), 0.1, 0.0, -0.25;
  EXPECT_TRUE(testing::jacobians_match(analytic, numeric, 1e-6, "global scale"));
}

TEST(CostJacobians, ANonFiniteNumericJacobianFails) {
  // t - step = 0 exactly: 1 / t is infinite on one side of the central difference.
  const auto result = testing::cost_jacobians_match(TwoScaleCost(), {Eigen::VectorXd::Constant(1, 0.3), Eigen::VectorXd::Constant(1, 1e-6)}, 1e-6);
  EXPECT_FALSE(result);
  EXPECT_NE(std::string(result.message()).find("numeric Jacobian not finite at block 1 column 0"), std::string::npos) << result.message();
}

TEST(CostJacobians, AJacobianThatDependsOnWhichBlocksAreAskedForFails) {
  const auto result = testing::cost_jacobians_match(TwoScaleCost(1.0, true), {Eigen::VectorXd::Constant(1, 0.3), Eigen::VectorXd::Constant(1, 2.0)}, 1e-6);
  EXPECT_FALSE(result);
  EXPECT_NE(std::string(result.message()).find("the Jacobian of block 0 changes when block 1's is left out"), std::string::npos)
      << result.message();
}

TEST(CostJacobians, WrongBlockSizesFail) {
  EXPECT_FALSE(testing::cost_jacobians_match(TwoScaleCost(), {Eigen::VectorXd::Constant(2, 0.3), Eigen::VectorXd::Constant(1, 2.0)}, 1e-6));
  EXPECT_FALSE(testing::cost_jacobians_match(TwoScaleCost(), {Eigen::VectorXd::Constant(1, 0.3)}, 1e-6));
}

}  // namespace
}  // namespace priortrack
