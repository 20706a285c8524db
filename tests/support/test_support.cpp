#include "support/test_support.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "priortrack/core/data_path.h"

namespace priortrack::testing {

Eigen::MatrixXd numeric_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                 const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd j(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += step;
    xm[i] -= step;
    j.col(i) = (f(xp) - f(xm)) / (2.0 * step);
  }
  return j;
}

Eigen::VectorXd numeric_gradient(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
                                 double h) {
  Eigen::VectorXd g(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += step;
    xm[i] -= step;
    g[i] = (f(xp) - f(xm)) / (2.0 * step);
  }
  return g;
}

::testing::AssertionResult jacobians_match(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric,
                                           double rel_tol, const std::string& what, double abs_floor) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    return ::testing::AssertionFailure() << what << ": analytic is " << analytic.rows() << "x" << analytic.cols()
                                         << ", numeric is " << numeric.rows() << "x" << numeric.cols();
  }
  if (!analytic.allFinite()) return ::testing::AssertionFailure() << what << ": analytic Jacobian is not finite";
  const double scale = std::max(abs_floor, numeric.cwiseAbs().maxCoeff());
  Eigen::Index r = 0, c = 0;
  const double worst = (analytic - numeric).cwiseAbs().maxCoeff(&r, &c);
  if (worst / scale <= rel_tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": relative error " << worst / scale << " > " << rel_tol
                                       << " at (" << r << "," << c << "): analytic " << analytic(r, c) << ", numeric "
                                       << numeric(r, c) << " (scale " << scale << ")";
}

std::optional<std::filesystem::path> data_file(const std::string& relative) {
  // The default folder is core/data_path.h's, relative to this source tree.
  std::error_code ec;
  const auto p = data_root(source_dir()) / relative;
  if (std::filesystem::exists(p, ec)) return std::filesystem::weakly_canonical(p, ec);
  return std::nullopt;
}

bool skipping_forbidden() { return !skipping_forbidden_reason().empty(); }

std::string skipping_forbidden_reason() {
  std::string reason;
  if (const char* ci = std::getenv("CI"); ci && *ci && std::string(ci) != "false" && std::string(ci) != "0")
    reason = std::string("CI=") + ci;
  if (const char* data = std::getenv("PRIORTRACK_DATA"); data && *data)
    reason += (reason.empty() ? "" : ", ") + std::string("PRIORTRACK_DATA=") + data;
  return reason;
}

std::string skip_message(const char* condition) {
  if (skipping_forbidden())
    return "would skip, but skipping is forbidden (" + skipping_forbidden_reason() + "): " + condition + " is false";
  return std::string("skipped: ") + condition + " is false";
}

namespace {
// Under CI or an explicit PRIORTRACK_DATA, a test that skipped by any other route than
// PRIORTRACK_SKIP_UNLESS (a bare GTEST_SKIP) fails too: OnTestEnd adds the failure before the
// result printer (appended earlier, so notified later) reports the test.
class ForbiddenSkipListener final : public ::testing::EmptyTestEventListener {
 public:
  void OnTestEnd(const ::testing::TestInfo& info) override {
    if (info.result() != nullptr && info.result()->Skipped() && skipping_forbidden()) {
      ADD_FAILURE() << info.test_suite_name() << "." << info.name()
                    << " skipped, but skipping is forbidden (" << skipping_forbidden_reason()
                    << "): provide the data it needs";
    }
  }
};

const bool forbidden_skip_listener_installed = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new ForbiddenSkipListener);
  return true;
}();
}  // namespace

std::filesystem::path source_dir() { return std::filesystem::path(PRIORTRACK_SOURCE_DIR); }
std::filesystem::path fixture(const std::string& name) { return source_dir() / "tests" / "fixtures" / name; }

std::filesystem::path temp_dir(const std::string& tag) {
  static std::mt19937_64 rng(std::random_device{}());
  auto dir = std::filesystem::temp_directory_path() /
             ("priortrack_test_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(rng() % 1000000));
  std::filesystem::create_directories(dir);
  return dir;
}

namespace {
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') out += "'\\''";
    else out += ch;
  }
  return out + "'";
}
}  // namespace

CliResult run_cli(const std::vector<std::string>& args) {
  const auto dir = temp_dir("cli");
  const auto out_path = dir / "stdout.txt", err_path = dir / "stderr.txt";
  std::string cmd = shell_quote(PRIORTRACK_CLI_PATH);
  for (const auto& a : args) cmd += " " + shell_quote(a);
  cmd += " >" + shell_quote(out_path.string()) + " 2>" + shell_quote(err_path.string());
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return r;
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "missing " << path;
  return nlohmann::json::parse(in);
}

}  // namespace priortrack::testing
