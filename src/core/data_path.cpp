#include "priortrack/core/data_path.h"

#include <cstdlib>

namespace priortrack {

std::filesystem::path data_root(const std::filesystem::path& repo_root) {
  if (const char* env = std::getenv("PRIORTRACK_DATA"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env);
  }
  std::filesystem::path root = repo_root;
  if (root.empty()) {
    // Walk up from the current directory to the first folder that holds ../shared/data,
    // so the CLI works from the repository root, a build folder or a test folder.
    std::error_code ec;
    for (auto dir = std::filesystem::current_path(ec); !dir.empty(); dir = dir.parent_path()) {
      if (std::filesystem::exists(dir / ".." / "shared" / "data", ec)) return dir / ".." / "shared" / "data";
      if (dir == dir.parent_path()) break;
    }
    root = std::filesystem::current_path(ec);
  }
  return root / ".." / "shared" / "data";
}

std::optional<std::filesystem::path> find_data(const std::string& relative) {
  std::error_code ec;
  auto p = data_root() / relative;
  if (std::filesystem::exists(p, ec)) return p;
  return std::nullopt;
}

}  // namespace priortrack
