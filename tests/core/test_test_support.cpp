// The test suite's own rules (tests/support/test_support.h): when a test may skip, and that
// scripts/test.sh's data manifest lists every bundled file a test names.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>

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

}  // namespace
}  // namespace priortrack
