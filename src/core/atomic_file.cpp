#include "priortrack/core/atomic_file.h"

#include <atomic>
#include <fstream>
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
}  // namespace

void write_file_atomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& writer, bool binary) {
  const auto tmp = temp_name(path);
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
