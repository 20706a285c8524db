// AMC motion reader (priortrack/io/asf_amc.h): frames of per-bone values against an ASF skeleton.
#include "priortrack/io/asf_amc.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_map>

#include "io/asf_amc_common.h"
#include "io/skeleton_forms.h"
#include "io/text_scan.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack {

using io_detail::iequals;
using io_detail::LineReader;
using io_detail::parse_double;
using io_detail::split_tokens;
using io_detail::trim;
using io_detail::asf_name;
using io_detail::kDegToRad;
using io_detail::kInf;
using io_detail::str;
using io_detail::unit_of;

Motion parse_amc(std::string_view text, const Skeleton& skeleton, const std::string& source, double frame_time) {
  if (!(frame_time > 0) || !std::isfinite(frame_time))
    throw InvalidArgument("parse_amc(" + source + "): frame time must be positive and finite");
  if (skeleton.num_joints() == 0) throw InvalidArgument("parse_amc(" + source + "): the skeleton has no joints");

  struct Target {
    int joint;
    std::vector<int> dof;       // DOF index of each value, in file order
    std::vector<double> scale;  // file unit -> radians or mm
  };
  const double mm = unit_of(skeleton);
  std::vector<Target> targets;
  std::unordered_map<std::string_view, int> by_name;
  bool degrees = skeleton.source_angles_in_degrees;
  const auto build_targets = [&](bool in_degrees) {
    targets.clear();
    by_name.clear();
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      const Joint& jt = skeleton.joint(j);
      if (jt.is_end_site) continue;
      Target t;
      t.joint = j;
      for (int c : io_detail::asf_dof_order(jt)) {
        t.dof.push_back(jt.first_dof + c);
        t.scale.push_back(is_rotation(jt.channels[static_cast<size_t>(c)]) ? (in_degrees ? kDegToRad : 1.0) : mm);
      }
      by_name.emplace(j == 0 ? std::string_view("root") : std::string_view(jt.name), static_cast<int>(targets.size()));
      targets.push_back(std::move(t));
    }
  };
  build_targets(degrees);

  LineReader reader(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::vector<double> data;
  const auto ndofs = static_cast<size_t>(skeleton.num_dofs());
  std::vector<long long> seen_in_frame(targets.size(), -1);
  long long frame_number = 0;
  long long frames = 0;
  bool in_frame = false;
  bool header_done = false;
  const auto fail = [&](const std::string& expected, const std::string& found) -> void {
    throw ParseError(source, reader.line_number(), expected, found);
  };
  const auto close_frame = [&](const std::string& found) {
    for (size_t t = 0; t < targets.size(); ++t) {
      const Joint& jt = skeleton.joint(targets[t].joint);
      if (jt.num_dofs() > 0 && seen_in_frame[t] != frames) {
        fail("a line for bone '" + std::string(t == 0 ? "root" : jt.name) + "' in frame " + std::to_string(frame_number) +
                 " (every bone with DOFs, once per frame)",
             found);
      }
    }
  };

  while (reader.next(&line)) {
    const std::string_view t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (t[0] == ':') {
      if (header_done) fail("a frame number or a bone line", quoted(std::string(t)));
      split_tokens(t, &tok);
      if (iequals(tok[0], ":DEGREES")) degrees = true;
      else if (iequals(tok[0], ":RADIANS")) degrees = false;
      // :FULLY-SPECIFIED and other header flags carry nothing we need.
      continue;
    }
    split_tokens(t, &tok);
    long long number = 0;
    if (tok.size() == 1 && io_detail::parse_int(tok[0], &number)) {
      if (!header_done) {
        header_done = true;
        build_targets(degrees);
      }
      if (in_frame) {
        close_frame("frame " + std::to_string(number));
        ++frames;
        if (number != frame_number + 1) fail("frame number " + std::to_string(frame_number + 1), std::to_string(number));
      }
      frame_number = number;
      in_frame = true;
      data.resize(data.size() + ndofs, 0.0);
      continue;
    }
    if (!in_frame) fail("a frame number before the first bone line", quoted(std::string(tok[0])));
    const auto it = by_name.find(tok[0]);
    if (it == by_name.end()) {
      fail("a bone of skeleton '" + skeleton.name + "' (AMC bone names come from the ASF)", quoted(std::string(tok[0])));
    }
    const Target& target = targets[static_cast<size_t>(it->second)];
    if (seen_in_frame[static_cast<size_t>(it->second)] == frames) {
      fail("each bone once per frame", "'" + std::string(tok[0]) + "' twice in frame " + std::to_string(frame_number));
    }
    seen_in_frame[static_cast<size_t>(it->second)] = frames;
    if (tok.size() - 1 != target.dof.size()) {
      fail(std::to_string(target.dof.size()) + " values for bone '" + std::string(tok[0]) + "'",
           std::to_string(tok.size() - 1));
    }
    double* row = data.data() + static_cast<size_t>(frames) * ndofs;
    for (size_t v = 0; v < target.dof.size(); ++v) {
      double value = 0;
      if (!parse_double(tok[v + 1], &value)) {
        fail("a finite number for " + skeleton.dof_name(target.dof[v]) + " in frame " + std::to_string(frame_number),
             quoted(std::string(tok[v + 1])));
      }
      row[target.dof[v]] = value * target.scale[v];
      if (!std::isfinite(row[target.dof[v]])) {
        fail("a value of " + skeleton.dof_name(target.dof[v]) + " that fits a double in mm/radians", quoted(std::string(tok[v + 1])));
      }
    }
  }
  if (!in_frame) throw ParseError(source, reader.last_line_number(), "at least one frame", "<end of input> without one");
  close_frame("<end of input>");
  ++frames;

  Motion m;
  m.skeleton = skeleton;
  m.frame_time = frame_time;
  m.source = source;
  m.frames = Eigen::Map<const FrameMatrix>(data.data(), static_cast<Eigen::Index>(frames), static_cast<Eigen::Index>(ndofs));
  return m;
}

Motion read_amc(const std::filesystem::path& path, const Skeleton& skeleton, double frame_time) {
  return parse_amc(read_file(path), skeleton, path.string(), frame_time);
}

}  // namespace priortrack
