// priortrack/pca/motion_sources.h — the motion files of a PCA database or query, with their
// class labels and motion parameters (thesis ch. 4.1.4, 4.5.3).
//
// Labels default to the CMU subject id in the file name (io/motion_file.h subject_label:
// "07_11.amc" -> "07", "005_01.bvh" -> "05"); a CSV file of `file,label` rows overrides them,
// and one of `file,value` rows gives the motion parameter s of ch. 4.5.3 (e.g. a jump length)
// instead of the normalised walking speed. A CSV row matches a motion argument when its first
// field equals the argument, the argument without its :START:END range, the file name, or the
// file stem. Blank lines and lines starting with '#' are ignored; a first line whose second
// field is not a number is a header in a parameter file. Errors name the CSV file and line.
//
// Skeleton families: every motion goes through io/convert.h canonicalize_root() (the chain
// above the body root collapsed; other skeletons unchanged), so that the two iClone root
// layouts share one database.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/io/bvh.h"
#include "priortrack/pca/motion_database.h"

namespace priortrack::pca {

/// Rows of a two-column CSV as (first field, second field). Throws IoError / ParseError.
std::vector<std::pair<std::string, std::string>> read_two_column_csv(const std::filesystem::path& path);

/// The value of `argument` in a table read by read_two_column_csv (see header), if any.
std::optional<std::string> lookup_motion(const std::vector<std::pair<std::string, std::string>>& table,
                                         const std::string& argument);

struct MotionSourceOptions {
  std::optional<std::filesystem::path> asf;  ///< skeleton for AMC files (else discovered)
  BvhReadOptions bvh;
  std::filesystem::path labels_csv;          ///< empty: subject ids
  std::filesystem::path parameters_csv;      ///< empty: normalised speeds
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

/// Loads every FILE[:START:END] argument as a MotionSource. For acyclic use, the range of the
/// argument is the segment (key frames = its first and last frame).
std::vector<MotionSource> load_motion_sources(const std::vector<std::string>& arguments, const MotionSourceOptions& options);

/// The same from motions already loaded (Python): roots canonicalised, `names[i]` (default the
/// motion's source) the report name, its CMU subject id the label.
std::vector<MotionSource> motion_sources_from_motions(const std::vector<Motion>& motions, const std::vector<std::string>& names = {});
/// Cyclic when every source has at least one complete gait cycle (motion/cycles.h), acyclic
/// when none has (each source then is one segment: its whole [START, END) range). A mix is an
/// InvalidArgument naming the sources of each kind.
MotionKind infer_motion_kind(const std::vector<MotionSource>& sources, const CycleOptions& cycles = {});

/// load_motion_sources(), infer_motion_kind() (overriding options.kind), build_motion_database().
MotionDatabase database_from_files(const std::vector<std::string>& arguments, const MotionSourceOptions& sources,
                                   MotionDatabaseOptions options);
/// infer_motion_kind() (overriding options.kind) and build_motion_database() of given sources.
MotionDatabase database_from_sources(const std::vector<MotionSource>& sources, MotionDatabaseOptions options);

}  // namespace priortrack::pca
