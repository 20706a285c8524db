// priortrack/core/atomic_file.h — outputs are written to a temporary file and renamed, so a
// failed or interrupted run never leaves a corrupt or half-written output behind. An existing
// output stays intact until the rename. A run interrupted by SIGINT or SIGTERM while writing
// removes its temporary files before it ends (handlers installed on the first write where the
// signal has its default action; the signal is re-raised, so the exit status still says so).
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace priortrack {

/// Writes `content` to `path` atomically (temp file in the same folder, then rename).
/// Throws IoError naming the path on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Calls `writer` on a stream to a temporary file, then renames it over `path`. If `writer`
/// throws, the temporary file is removed and `path` is left untouched.
void write_file_atomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& writer,
                       bool binary = false);

/// Reads a whole file; throws IoError naming the path if it cannot be opened.
std::string read_file(const std::filesystem::path& path);

}  // namespace priortrack
