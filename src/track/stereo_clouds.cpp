#include "priortrack/track/stereo_clouds.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack {

std::size_t StereoSequence::num_points() const noexcept {
  std::size_t n = 0;
  for (const StereoCloud& c : frames) n += c.points.size();
  return n;
}

std::string format_stereo_ply(const StereoSequence& clouds) {
  std::string out;
  out.reserve(64 + clouds.num_points() * 32);
  out += "ply\nformat ascii 1.0\ncomment priortrack-stereo-clouds frames " + std::to_string(clouds.num_frames()) +
         "\nelement vertex " + std::to_string(clouds.num_points()) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty int frame\nend_header\n";
  char line[96];
  for (int f = 0; f < clouds.num_frames(); ++f)
    for (const Eigen::Vector3d& p : clouds.frames[static_cast<size_t>(f)].points) {
      const int n = std::snprintf(line, sizeof line, "%.2f %.2f %.2f %d\n", p.x(), p.y(), p.z(), f);
      out.append(line, static_cast<size_t>(n));
    }
  return out;
}

namespace {

/// Splits on spaces/tabs.
std::vector<std::string_view> fields(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    const size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

bool to_double(std::string_view s, double* v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

class Lines {
 public:
  Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t e = text_.find('\n', pos_);
    if (e == std::string_view::npos) e = text_.size();
    std::string_view l = text_.substr(pos_, e - pos_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    pos_ = e + 1;
    ++number_;
    *line = l;
    return true;
  }
  int number() const { return number_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int number_ = 0;
};

}  // namespace

StereoSequence parse_stereo_ply(std::string_view text, const std::string& source) {
  Lines lines(text);
  std::string_view line;
  if (!lines.next(&line) || line != "ply") throw ParseError(source, 1, "'ply' (a PLY point cloud)", std::string(line));
  long long vertices = -1, frames_declared = -1;
  bool in_vertex = false, seen_vertex = false;
  int properties = 0, ix = -1, iy = -1, iz = -1, iframe = -1;
  for (;;) {
    if (!lines.next(&line)) throw ParseError(source, lines.number() + 1, "'end_header'", "");
    const auto f = fields(line);
    if (f.empty()) continue;
    if (f[0] == "end_header") break;
    if (f[0] == "format") {
      if (f.size() < 2 || f[1] != "ascii")
        throw ParseError(source, lines.number(), "'format ascii 1.0' (binary PLY is not read)", std::string(line));
    } else if (f[0] == "comment") {
      for (size_t k = 1; k + 2 < f.size(); ++k)
        if (f[k] == "priortrack-stereo-clouds" && f[k + 1] == "frames") {
          double v = 0;
          if (!to_double(f[k + 2], &v) || v < 0 || v != std::floor(v) || v > 1e8)
            throw ParseError(source, lines.number(), "a frame count", std::string(f[k + 2]));
          frames_declared = static_cast<long long>(v);
        }
    } else if (f[0] == "element") {
      if (f.size() != 3) throw ParseError(source, lines.number(), "'element NAME COUNT'", std::string(line));
      in_vertex = f[1] == "vertex";
      if (in_vertex) {
        double v = 0;
        if (!to_double(f[2], &v) || v < 0 || v != std::floor(v) || v > 1e9)
          throw ParseError(source, lines.number(), "a vertex count", std::string(f[2]));
        vertices = static_cast<long long>(v);
        seen_vertex = true;
      }
    } else if (f[0] == "property") {
      if (!in_vertex) continue;
      if (f.size() >= 2 && f[1] == "list")
        throw ParseError(source, lines.number(), "scalar vertex properties", std::string(line));
      if (f.size() != 3) throw ParseError(source, lines.number(), "'property TYPE NAME'", std::string(line));
      if (f[2] == "x") ix = properties;
      if (f[2] == "y") iy = properties;
      if (f[2] == "z") iz = properties;
      if (f[2] == "frame") iframe = properties;
      ++properties;
    } else if (f[0] != "obj_info") {
      throw ParseError(source, lines.number(), "a PLY header line", std::string(line));
    }
  }
  if (!seen_vertex) throw ParseError(source, lines.number(), "an 'element vertex' in the header", "end_header");
  if (ix < 0 || iy < 0 || iz < 0 || iframe < 0)
    throw ParseError(source, lines.number(), "vertex properties x, y, z and frame", "end_header");
  StereoSequence seq;
  seq.source = source;
  if (frames_declared >= 0) seq.frames.resize(static_cast<size_t>(frames_declared));
  for (long long k = 0; k < vertices; ++k) {
    if (!lines.next(&line))
      throw ParseError(source, lines.number() + 1, std::to_string(vertices) + " vertex lines",
                       "the end of the file after " + std::to_string(k));
    const auto f = fields(line);
    if (static_cast<int>(f.size()) < properties)
      throw ParseError(source, lines.number(), std::to_string(properties) + " values", std::string(line));
    double v[4];
    const int idx[4] = {ix, iy, iz, iframe};
    for (int c = 0; c < 4; ++c)
      if (!to_double(f[static_cast<size_t>(idx[c])], &v[c]) || !std::isfinite(v[c]))
        throw ParseError(source, lines.number(), c < 3 ? "a finite coordinate (mm)" : "a frame index",
                         std::string(f[static_cast<size_t>(idx[c])]));
    if (v[3] < 0 || v[3] != std::floor(v[3]) || v[3] > 1e8)
      throw ParseError(source, lines.number(), "a frame index >= 0", std::string(f[static_cast<size_t>(iframe)]));
    const size_t frame = static_cast<size_t>(v[3]);
    if (frames_declared >= 0 && frame >= seq.frames.size())
      throw ParseError(source, lines.number(), "a frame index below the declared " + std::to_string(frames_declared),
                       std::string(f[static_cast<size_t>(iframe)]));
    if (frame >= seq.frames.size()) seq.frames.resize(frame + 1);
    seq.frames[frame].points.emplace_back(v[0], v[1], v[2]);
  }
  return seq;
}

StereoSequence read_stereo_clouds(const std::filesystem::path& path) {
  return parse_stereo_ply(read_file(path), path.string());
}

void write_stereo_clouds(const std::filesystem::path& path, const StereoSequence& clouds) {
  write_file_atomic(path, format_stereo_ply(clouds));
}

void check_stereo_clouds(const StereoSequence& clouds, const ObservationSequence& view) {
  if (clouds.num_frames() != view.num_frames())
    throw InvalidArgument("stereo clouds '" + clouds.source + "': " + std::to_string(clouds.num_frames()) +
                          " frames, but the view '" + view.source + "' has " + std::to_string(view.num_frames()));
  for (int f = 0; f < clouds.num_frames(); ++f)
    for (const Eigen::Vector3d& p : clouds.frames[static_cast<size_t>(f)].points)
      if (!p.allFinite())
        throw InvalidArgument("stereo clouds '" + clouds.source + "': a non-finite point in frame " + std::to_string(f));
}

}  // namespace priortrack
