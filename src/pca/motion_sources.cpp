#include "priortrack/pca/motion_sources.h"

#include <sstream>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"

namespace priortrack::pca {

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

bool is_number(const std::string& s) {
  try {
    size_t used = 0;
    std::stod(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> read_two_column_csv(const std::filesystem::path& path) {
  std::istringstream in(read_file(path));
  std::vector<std::pair<std::string, std::string>> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const size_t comma = t.find(',');
    if (comma == std::string::npos || t.find(',', comma + 1) != std::string::npos)
      throw ParseError(path.string(), number, "two comma-separated fields (file,value)", quoted(t));
    const std::string a = trim(t.substr(0, comma)), b = trim(t.substr(comma + 1));
    if (a.empty() || b.empty()) throw ParseError(path.string(), number, "a non-empty file and value", quoted(t));
    out.emplace_back(a, b);
  }
  return out;
}

std::optional<std::string> lookup_motion(const std::vector<std::pair<std::string, std::string>>& table,
                                         const std::string& argument) {
  const std::filesystem::path file = parse_motion_spec(argument).file;
  const std::string name = file.filename().string(), stem = file.stem().string(), whole = file.string();
  for (const std::string* key : {&argument, &whole, &name, &stem})
    for (const auto& [k, v] : table)
      if (k == *key) return v;
  return std::nullopt;
}

bool MotionSourceOptions::IsValid(std::string* error) const {
  std::string why;
  if (!bvh.IsValid(&why)) return invalid_option(error, "bvh: " + why);
  return true;
}

std::vector<MotionSource> load_motion_sources(const std::vector<std::string>& arguments, const MotionSourceOptions& o) {
  if (std::string why; !o.IsValid(&why)) throw InvalidArgument("motion sources: " + why);
  std::vector<std::pair<std::string, std::string>> labels, params;
  if (!o.labels_csv.empty()) labels = read_two_column_csv(o.labels_csv);
  if (!o.parameters_csv.empty()) {
    params = read_two_column_csv(o.parameters_csv);
    if (!params.empty() && !is_number(params.front().second)) params.erase(params.begin());  // header
    int row = 0;
    for (const auto& [k, v] : params) {
      ++row;
      if (!is_number(v))
        throw ParseError(o.parameters_csv.string(), 0, "a number as the motion parameter of '" + k + "' (row " + std::to_string(row) + ")",
                         quoted(v));
    }
  }
  std::vector<MotionSource> out;
  for (const std::string& arg : arguments) {
    MotionSource s;
    s.motion = canonicalize_root(load_motion(arg, o.asf, o.bvh));
    s.name = arg;
    const std::filesystem::path file = parse_motion_spec(arg).file;
    s.label = lookup_motion(labels, arg).value_or(subject_label(file));
    if (const auto p = lookup_motion(params, arg)) s.parameter = std::stod(*p);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<MotionSource> motion_sources_from_motions(const std::vector<Motion>& motions, const std::vector<std::string>& names) {
  std::vector<MotionSource> out;
  for (size_t i = 0; i < motions.size(); ++i) {
    MotionSource s;
    s.motion = canonicalize_root(motions[i]);
    s.name = i < names.size() && !names[i].empty() ? names[i] : motions[i].source;
    std::filesystem::path file = s.name;
    try {
      file = parse_motion_spec(s.name).file;
    } catch (const InvalidArgument&) {
      // a free-form name: its subject id, if any, from the whole text
    }
    s.label = subject_label(file);
    out.push_back(std::move(s));
  }
  return out;
}

MotionKind infer_motion_kind(const std::vector<MotionSource>& sources, const CycleOptions& cycles) {
  std::string with, without;
  for (const MotionSource& s : sources) {
    bool has = false;
    try {
      has = !find_segments(s, MotionKind::Cyclic, cycles).empty();
    } catch (const InvalidArgument&) {
      has = false;  // no legs to segment: not a gait
    }
    (has ? with : without) += (has ? with : without).empty() ? s.name : ", " + s.name;
  }
  if (without.empty()) return MotionKind::Cyclic;
  if (with.empty()) return MotionKind::Acyclic;
  throw InvalidArgument("motion database: expected all motions cyclic (gait cycles found) or all acyclic, found cycles in " +
                        with + " but none in " + without + " (give acyclic motions as FILE:START:END segments of their own model)");
}

MotionDatabase database_from_files(const std::vector<std::string>& arguments, const MotionSourceOptions& so,
                                   MotionDatabaseOptions options) {
  if (arguments.empty()) throw InvalidArgument("motion database: expected motion files, found none");
  return database_from_sources(load_motion_sources(arguments, so), std::move(options));
}

MotionDatabase database_from_sources(const std::vector<MotionSource>& sources, MotionDatabaseOptions options) {
  if (sources.empty()) throw InvalidArgument("motion database: expected motions, found none");
  options.kind = infer_motion_kind(sources, options.cycles);
  return build_motion_database(sources, options);
}

}  // namespace priortrack::pca
