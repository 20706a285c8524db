#include "priortrack/io/motion_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <regex>

#include "priortrack/core/error.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/convert.h"

namespace priortrack {

namespace {

std::string lower_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::optional<int> parse_index(const std::string& text, const std::string& argument) {
  if (text.empty()) return std::nullopt;
  int value = 0;
  const auto* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end)
    throw InvalidArgument("motion argument '" + argument + "': expected FILE:START:END with integer frame indices, found '" + text + "'");
  return value;
}

}  // namespace

MotionSpec parse_motion_spec(const std::string& argument) {
  std::error_code ec;
  MotionSpec spec;
  if (std::filesystem::exists(argument, ec)) {
    spec.file = argument;
    return spec;
  }
  static const std::regex kRange(R"(^(.*):(-?[0-9]*):(-?[0-9]*)$)");
  std::smatch m;
  if (std::regex_match(argument, m, kRange)) {
    spec.file = m[1].str();
    spec.start = parse_index(m[2].str(), argument);
    spec.end = parse_index(m[3].str(), argument);
    return spec;
  }
  spec.file = argument;
  return spec;
}

std::filesystem::path find_asf_for(const std::filesystem::path& amc) {
  std::error_code ec;
  const auto folder = amc.parent_path().empty() ? std::filesystem::path(".") : amc.parent_path();
  const std::string stem = amc.stem().string();
  std::vector<std::string> tried;
  // CMU convention: NN_MM.amc -> NN.asf
  if (auto underscore = stem.find('_'); underscore != std::string::npos && underscore > 0) {
    const auto candidate = folder / (stem.substr(0, underscore) + ".asf");
    tried.push_back(candidate.string());
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
  }
  std::vector<std::filesystem::path> asfs;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.is_regular_file(ec) && lower_extension(entry.path()) == ".asf") asfs.push_back(entry.path());
  }
  if (asfs.size() == 1) return asfs.front();
  std::string msg = "cannot find the skeleton for '" + amc.string() + "': ";
  if (!tried.empty()) msg += "'" + tried.front() + "' does not exist and ";
  msg += asfs.empty() ? "there is no .asf file in '" + folder.string() + "'"
                      : "there are " + std::to_string(asfs.size()) + " .asf files in '" + folder.string() + "'";
  throw InvalidArgument(msg + "; pass --asf SKELETON.asf");
}

Skeleton load_skeleton(const std::filesystem::path& path, const BvhReadOptions& bvh) {
  const std::string ext = lower_extension(path);
  if (ext == ".asf") return read_asf(path);
  if (ext == ".bvh") return read_bvh(path, bvh).skeleton;
  if (ext == ".amc") return read_asf(find_asf_for(path));
  throw InvalidArgument("'" + path.string() + "': expected a skeleton file (.asf or .bvh), found extension '" + ext + "'");
}

Motion load_motion(const std::string& argument, const std::optional<std::filesystem::path>& asf,
                   const BvhReadOptions& bvh) {
  const MotionSpec spec = parse_motion_spec(argument);
  std::error_code ec;
  if (!std::filesystem::exists(spec.file, ec)) throw IoError("cannot open '" + spec.file.string() + "': no such file");
  const std::string ext = lower_extension(spec.file);
  Motion motion;
  if (ext == ".amc") {
    const Skeleton skeleton = read_asf(asf ? *asf : find_asf_for(spec.file));
    motion = read_amc(spec.file, skeleton);
  } else if (ext == ".bvh") {
    motion = read_bvh(spec.file, bvh);
  } else if (ext == ".asf") {
    motion.skeleton = read_asf(spec.file);
    motion.frames = FrameMatrix::Zero(1, motion.skeleton.num_dofs());
    motion.source = spec.file.string();
  } else {
    throw InvalidArgument("'" + spec.file.string() + "': expected a motion file (.amc, .bvh or .asf), found extension '" + ext + "'");
  }
  if (spec.start || spec.end) {
    const int n = motion.num_frames();
    int start = spec.start.value_or(0), end = spec.end.value_or(n);
    if (start < 0) start += n;  // Python-style negative indices
    if (end < 0) end += n;
    if (start < 0 || start >= n || end > n || end <= start)
      throw InvalidArgument("'" + argument + "': frame range [" + std::to_string(start) + ", " + std::to_string(end) +
                            ") is outside the motion's " + std::to_string(n) + " frames or empty");
    motion = motion.slice(start, end);
  }
  return motion;
}

void save_motion(const std::filesystem::path& path, const Motion& motion, bool write_skeleton) {
  const std::string ext = lower_extension(path);
  if (ext == ".bvh") {
    const bool is_bvh_form = is_bvh_compatible(motion.skeleton, nullptr);
    if (is_bvh_form) write_bvh(path, motion);
    else write_bvh(path, to_bvh_form(motion));
    return;
  }
  if (ext == ".amc") {
    std::string why;
    if (!is_asf_compatible(motion.skeleton, &why))
      throw InvalidArgument("cannot write '" + path.string() + "' as AMC: " + why +
                            " (convert onto an ASF skeleton first, e.g. `priortrack convert IN.bvh OUT.amc --asf SKEL.asf`)");
    write_amc(path, motion);
    if (write_skeleton) {
      auto asf_path = path;
      asf_path.replace_extension(".asf");
      write_asf(asf_path, motion.skeleton);
    }
    return;
  }
  throw InvalidArgument("cannot write '" + path.string() + "': expected extension .bvh or .amc, found '" + ext + "'");
}

std::string subject_label(const std::filesystem::path& file) {
  const std::string stem = file.stem().string();
  const auto underscore = stem.find('_');
  if (underscore == std::string::npos || underscore == 0) return stem;
  std::string id = stem.substr(0, underscore);
  if (!std::all_of(id.begin(), id.end(), [](unsigned char c) { return std::isdigit(c); })) return id;
  // "005" -> "05", "07" -> "07", "7" -> "07": CMU subject numbers as two digits at least.
  int value = std::stoi(id);
  std::string s = std::to_string(value);
  return s.size() < 2 ? "0" + s : s;
}

}  // namespace priortrack
