// core/atomic_file.h: an interrupted write (SIGINT, SIGTERM) leaves the previous output intact
// and no temporary file behind. Each case runs in a forked child that signals itself halfway
// through the write, so the interruption is deterministic.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

// Files in `dir` other than `keep`.
std::vector<std::string> others(const std::filesystem::path& dir, const std::string& keep) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename() != keep) out.push_back(e.path().filename().string());
  return out;
}

TEST(AtomicFile, InterruptedWritesKeepTheOutputAndLeaveNoTemporary) {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    const auto dir = testing::temp_dir("atomic_signal");
    const auto out = dir / "model.bin";
    write_file_atomic(out, std::string_view("previous contents"));
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // The handlers came with the first write above (inherited across fork).
      try {
        write_file_atomic(out, [&](std::ostream& s) {
          s << std::string(1 << 16, 'x');
          s.flush();
          ::raise(signal_number);  // interrupted halfway through the write
          s << "never written";
        });
      } catch (...) {
      }
      ::_exit(0);  // not reached when the signal ends the process
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal_number)
        << "signal " << signal_number << ": the process ends as interrupted (status " << status << ")";
    EXPECT_EQ(read_file(out), "previous contents") << "signal " << signal_number;
    EXPECT_TRUE(others(dir, "model.bin").empty())
        << "signal " << signal_number << ": left behind " << (others(dir, "model.bin").empty() ? "" : others(dir, "model.bin")[0]);
    std::filesystem::remove_all(dir);
  }
}

TEST(AtomicFile, AProgramsOwnHandlerIsKept) {
  // A program that handles SIGTERM itself keeps its handler: the write completes normally.
  static volatile std::sig_atomic_t seen = 0;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::signal(SIGTERM, [](int) { seen = 1; });
    const auto dir = testing::temp_dir("atomic_own_handler");
    try {
      write_file_atomic(dir / "out.txt", [&](std::ostream& s) {
        s << "half";
        ::raise(SIGTERM);
        s << "-whole";
      });
    } catch (...) {
      ::_exit(3);
    }
    const bool ok = seen == 1 && read_file(dir / "out.txt") == "half-whole";
    std::filesystem::remove_all(dir);
    ::_exit(ok ? 0 : 4);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
}

TEST(AtomicFile, AFailingWriterLeavesTheOutputUntouched) {
  const auto dir = testing::temp_dir("atomic_throw");
  const auto out = dir / "report.json";
  write_file_atomic(out, std::string_view("{}"));
  EXPECT_THROW(write_file_atomic(out, [](std::ostream& s) {
                 s << "{\"half\":";
                 throw IoError("disk full");
               }),
               IoError);
  EXPECT_EQ(read_file(out), "{}");
  EXPECT_TRUE(others(dir, "report.json").empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace priortrack
