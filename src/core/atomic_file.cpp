#include "priortrack/core/atomic_file.h"

#include <atomic>
#include <csignal>
#include <cstring>
#include <fstream>
#include <mutex>
#include <signal.h>
#include <sstream>
#include <unistd.h>

#include "priortrack/core/error.h"

namespace priortrack {

namespace {
std::filesystem::path temp_name(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  auto name = path.filename().string();
  return path.parent_path() / ("." + name + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++));
}

// ---- temporaries removed on SIGINT / SIGTERM ------------------------------------------------
// Each temporary file being written is listed in a fixed table that a signal handler can read
// without allocating; the handler unlinks them (async-signal-safe), restores the default action
// and re-raises the signal, so the process still ends as interrupted. Handlers are installed on
// the first write, and only where the signal still has its default action (a program with its
// own handler keeps it). Best effort beyond kSlots concurrent writes or kPathBytes-long paths.
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
struct Slot {
  std::atomic<bool> used{false};
  char path[kPathBytes] = {};
};
Slot g_slots[kSlots];

extern "C" void remove_temporaries_and_reraise(int signal_number) {
  for (Slot& slot : g_slots)
    if (slot.used.load(std::memory_order_acquire)) ::unlink(slot.path);
  struct sigaction action = {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  ::sigaction(signal_number, &action, nullptr);
  ::raise(signal_number);
}

void install_signal_handlers_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int signal_number : {SIGINT, SIGTERM}) {
      struct sigaction current = {};
      if (::sigaction(signal_number, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;
      struct sigaction action = {};
      action.sa_handler = remove_temporaries_and_reraise;
      sigemptyset(&action.sa_mask);
      ::sigaction(signal_number, &action, nullptr);
    }
  });
}

// Lists a temporary file for the signal handler while it exists.
class TemporaryRegistration {
 public:
  explicit TemporaryRegistration(const std::filesystem::path& path) {
    install_signal_handlers_once();
    const std::string text = path.string();
    if (text.size() >= kPathBytes) return;
    for (int i = 0; i < kSlots; ++i) {
      bool expected = false;
      // Claim the slot with a placeholder state: write the path, then publish it.
      if (!claimed_[i].compare_exchange_strong(expected, true)) continue;
      std::memcpy(g_slots[i].path, text.c_str(), text.size() + 1);
      g_slots[i].used.store(true, std::memory_order_release);
      slot_ = i;
      return;
    }
  }
  ~TemporaryRegistration() {
    if (slot_ < 0) return;
    g_slots[slot_].used.store(false, std::memory_order_release);
    claimed_[slot_].store(false, std::memory_order_release);
  }
  TemporaryRegistration(const TemporaryRegistration&) = delete;
  TemporaryRegistration& operator=(const TemporaryRegistration&) = delete;

 private:
  static inline std::atomic<bool> claimed_[kSlots] = {};
  int slot_ = -1;
};
}  // namespace

void write_file_atomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& writer, bool binary) {
  const auto tmp = temp_name(path);
  const TemporaryRegistration registration(tmp);
  try {
    {
      std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
      if (!out) throw IoError("cannot write '" + path.string() + "': cannot create a file in '" +
                              (path.parent_path().empty() ? std::string(".") : path.parent_path().string()) + "'");
      writer(out);
      out.flush();
      if (!out) throw IoError("cannot write '" + path.string() + "': write failed");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw IoError("cannot write '" + path.string() + "': " + ec.message());
  } catch (...) {
    std::error_code ignore;
    std::filesystem::remove(tmp, ignore);
    throw;
  }
}

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  write_file_atomic(path, [&](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); }, true);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + path.string() + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace priortrack
