// tests/support/test_support.h — shared helpers for the GoogleTest suite.
//
// * numeric_jacobian(): central differences, the one reference every analytic derivative in
//   priortrack is checked against (cost functions: EXPECT_COST_JACOBIANS in cost_jacobians.h).
// * jacobians_match(): relative comparison with a tolerance stated by the caller, reporting
//   the worst entry so that failures name the case.
// * PRIORTRACK_SKIP_UNLESS(condition) << why: the one way a test skips. It skips on a
//   developer's machine without the bundled data, and FAILS instead under CI (CI=true) or when
//   PRIORTRACK_DATA is set explicitly, so a run that claims to have the data cannot pass by
//   skipping. PRIORTRACK_DATA_OR_SKIP() is its form for one bundled data file. A listener
//   installed by this file turns every other skip (a bare GTEST_SKIP) into a failure under the
//   same conditions.
// * run_cli(): runs the priortrack executable and captures exit code, stdout and stderr.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace priortrack::testing {

/// Shared angle constants of the tests (one definition for every file, so unity builds combine them).
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180.0;  ///< radians per degree

/// d f / d x by central differences with step h * max(1, |x_i|).
Eigen::MatrixXd numeric_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                 const Eigen::VectorXd& x, double h = 1e-6);

/// Gradient of a scalar function by central differences.
Eigen::VectorXd numeric_gradient(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
                                 double h = 1e-6);

/// Passes when |A - N| <= rel_tol * max(1, |N|_max) entrywise... precisely: the largest
/// |A_ij - N_ij| divided by max(abs_floor, max|N|) is at most rel_tol. The message names
/// `what`, the worst entry and both values.
::testing::AssertionResult jacobians_match(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric,
                                           double rel_tol, const std::string& what, double abs_floor = 1.0);

/// Path of a bundled data file (relative to PRIORTRACK_DATA or ../shared/data), or nullopt.
std::optional<std::filesystem::path> data_file(const std::string& relative);

/// True when a test may not skip: the environment says CI (CI set and not "false"/"0") or
/// PRIORTRACK_DATA is set explicitly (non-empty).
bool skipping_forbidden();
/// Why skipping is forbidden, for the failure message ("CI=true", "PRIORTRACK_DATA=/x"), or "".
std::string skipping_forbidden_reason();
/// The headline of a PRIORTRACK_SKIP_UNLESS(condition) outcome: a skip, or the failure that
/// replaces it when skipping is forbidden.
std::string skip_message(const char* condition);

/// Repository source directory (for fixtures in tests/fixtures).
std::filesystem::path source_dir();
std::filesystem::path fixture(const std::string& name);

/// A fresh empty temporary directory for this test (removed at process exit is not promised).
std::filesystem::path temp_dir(const std::string& tag);

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
/// Runs the built `priortrack` executable with `args` (no shell quoting issues: each arg is
/// quoted). Environment is inherited.
CliResult run_cli(const std::vector<std::string>& args);

/// A JSON file the CLI wrote (a failed expectation names a missing file; parse errors throw).
nlohmann::json read_json(const std::filesystem::path& path);

}  // namespace priortrack::testing

/// Skips the current test unless `condition` holds; fails it instead when skipping is forbidden
/// (see skipping_forbidden()). Stream the reason: `PRIORTRACK_SKIP_UNLESS(ok) << "no data";`.
/// Usable in TEST bodies and in functions returning void.
#define PRIORTRACK_SKIP_UNLESS(condition)                                                         \
  if (condition) {                                                                               \
  } else                                                                                         \
    return ::testing::internal::AssertHelper(::priortrack::testing::skipping_forbidden()        \
                                                 ? ::testing::TestPartResult::kFatalFailure     \
                                                 : ::testing::TestPartResult::kSkip,            \
                                             __FILE__, __LINE__,                                \
                                             ::priortrack::testing::skip_message(#condition).c_str()) = \
        ::testing::Message()

/// Declares `const std::filesystem::path var` for a bundled data file, or skips the test
/// (fails it under CI or an explicit PRIORTRACK_DATA).
#define PRIORTRACK_DATA_OR_SKIP(var, relative)                                                      \
  const auto var##_opt = ::priortrack::testing::data_file(relative);                                \
  PRIORTRACK_SKIP_UNLESS(var##_opt.has_value())                                                     \
      << "bundled mocap '" << (relative)                                                            \
      << "' not found: set PRIORTRACK_DATA to the folder holding cmu/ and cmu-bvh-iclone/";         \
  const std::filesystem::path var = *var##_opt
