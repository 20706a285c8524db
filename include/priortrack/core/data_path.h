// priortrack/core/data_path.h — where the bundled CMU motion capture lives.
//
// Code and tests find the data through the environment variable PRIORTRACK_DATA, which
// defaults to ../shared/data relative to the repository root. The data are never copied into
// the repository ("The data used in this project was obtained from mocap.cs.cmu.edu").
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace priortrack {

/// The data folder: $PRIORTRACK_DATA if set, else `<repo_root>/../shared/data`. `repo_root`
/// defaults to the source directory the library was configured from, or the current directory.
std::filesystem::path data_root(const std::filesystem::path& repo_root = {});

/// `data_root()/relative` when that file or folder exists, nullopt otherwise.
std::optional<std::filesystem::path> find_data(const std::string& relative);

}  // namespace priortrack
