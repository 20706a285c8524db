// ASF and AMC writers (priortrack/io/asf_amc.h) and the ASF-compatibility check they rely on.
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

using io_detail::asf_name;
using io_detail::kDegToRad;
using io_detail::kInf;
using io_detail::str;
using io_detail::unit_of;

namespace {

std::string channel_asf_name(Channel c) {
  switch (c) {
    case Channel::Xposition: return "tx";
    case Channel::Yposition: return "ty";
    case Channel::Zposition: return "tz";
    case Channel::Xrotation: return "rx";
    case Channel::Yrotation: return "ry";
    case Channel::Zrotation: return "rz";
  }
  return "?";
}

void append(std::string* out, double v) { io_detail::append_number(out, v, io_detail::kAsfAmcDigits); }

void append_bound(std::string* out, double v) {
  if (std::isinf(v)) out->append(v < 0 ? "-inf" : "inf");
  else append(out, v);
}

// Angles a (about X, Y, Z) with C = Rz(a2) Ry(a1) Rx(a0): the "XYZ" axis form.
Eigen::Vector3d axis_angles_xyz(const Eigen::Matrix3d& c) {
  const Eigen::Vector3d zyx = matrix_to_euler(c, AxisOrder{2, 1, 0});
  return Eigen::Vector3d(zyx[2], zyx[1], zyx[0]);
}

}  // namespace

bool is_asf_compatible(const Skeleton& s, std::string* why) {
  const auto no = [&](const std::string& reason) {
    if (why) *why = "skeleton '" + s.name + "' is not ASF-compatible: " + reason;
    return false;
  };
  constexpr double kTol = 1e-6;  // mm
  if (s.num_joints() == 0) return no("it has no joints");
  if (s.joint(0).is_end_site) return no("its root is an end site");
  for (int j = 0; j < s.num_joints(); ++j) {
    const Joint& jt = s.joint(j);
    if (j > 0 && jt.name == "root") return no("joint " + std::to_string(j) + " is named 'root', which ASF reserves for joint 0");
    if (!jt.is_end_site && j > 0 && !io_detail::is_asf_bone_name(jt.name))
      return no("joint name '" + jt.name + "' cannot be an ASF bone name (whitespace, a leading ':' or '#', begin/end, a number)");
    if (jt.is_end_site) {
      if (jt.num_dofs() > 0) return no("end site '" + jt.name + "' has channels");
      if (!s.children(j).empty()) return no("end site '" + jt.name + "' has children");
      continue;
    }
    for (size_t a = 0; a < jt.channels.size(); ++a)
      for (size_t b = a + 1; b < jt.channels.size(); ++b)
        if (jt.channels[a] == jt.channels[b])
          return no("joint '" + jt.name + "' has channel " + std::string(channel_name(jt.channels[a])) + " twice");
    if (!io_detail::composition_is_permutation(jt))
      return no("joint '" + jt.name + "' does not compose each rotation channel exactly once");
    if (!io_detail::is_rotation_matrix(jt.dof_frame)) return no("joint '" + jt.name + "' has a dof frame that is not a rotation");
    bool has_translation = false;
    for (Channel c : jt.channels) has_translation = has_translation || !is_rotation(c);
    if (j > 0 && has_translation && !jt.dof_frame.isIdentity(1e-12))
      return no("joint '" + jt.name + "' has translation channels in a rotated dof frame");
    const std::vector<int> ch = s.children(j);
    for (int c : ch) {
      const Eigen::Vector3d expected = j == 0 ? Eigen::Vector3d::Zero() : s.joint(ch.front()).offset;
      if ((s.joint(c).offset - expected).norm() > kTol) {
        return no(j == 0 ? "child '" + s.joint(c).name + "' of the root is not at the root (ASF bones under the root start there)"
                         : "children of joint '" + jt.name + "' ('" + s.joint(ch.front()).name + "', '" + s.joint(c).name +
                               "') are at different offsets (an ASF bone ends at one point)");
      }
    }
  }
  return true;
}

std::string format_asf(const Skeleton& s) {
  std::string why;
  if (!is_asf_compatible(s, &why)) throw InvalidArgument(why);
  const double mm = unit_of(s);
  std::string out;
  out.reserve(8192);
  out += "# ASF written by priortrack\n:version 1.10\n:name ";
  out += io_detail::is_plain_name(s.name) ? s.name : std::string("skeleton");
  out += "\n:units\n  mass 1.0\n  length ";
  io_detail::append_scale(&out, 25.4 / mm, io_detail::kAsfAmcDigits);
  out += "\n  angle deg\n:documentation\n  lengths in units of ";
  append(&out, mm);
  out += " mm, angles in degrees\n:root\n  order";
  const Joint& root = s.joint(0);
  for (int c : io_detail::asf_dof_order(root)) {
    std::string n = channel_asf_name(root.channels[static_cast<size_t>(c)]);
    for (char& ch : n) ch = static_cast<char>(ch - 'a' + 'A');
    out += " " + n;
  }
  out += "\n  axis XYZ\n  position ";
  for (int i = 0; i < 3; ++i) {
    if (i) out += ' ';
    append(&out, root.offset[i] / mm);
  }
  out += "\n  orientation ";
  const Eigen::Vector3d ro = axis_angles_xyz(root.dof_frame) / kDegToRad;
  for (int i = 0; i < 3; ++i) {
    if (i) out += ' ';
    append(&out, ro[i]);
  }
  out += "\n:bonedata\n";
  int id = 0;
  for (int j = 1; j < s.num_joints(); ++j) {
    const Joint& jt = s.joint(j);
    if (jt.is_end_site) continue;
    const std::vector<int> ch = s.children(j);
    const Eigen::Vector3d bone = ch.empty() ? Eigen::Vector3d::Zero() : s.joint(ch.front()).offset;
    const double length_mm = bone.norm();
    const Eigen::Vector3d dir = length_mm > 0 ? Eigen::Vector3d(bone / length_mm) : Eigen::Vector3d(0, 0, 1);
    out += "  begin\n    id " + std::to_string(++id) + "\n    name " + jt.name + "\n    direction ";
    for (int i = 0; i < 3; ++i) {
      if (i) out += ' ';
      append(&out, dir[i]);
    }
    out += "\n    length ";
    append(&out, length_mm / mm);
    out += "\n    axis ";
    const Eigen::Vector3d ax = axis_angles_xyz(jt.dof_frame) / kDegToRad;
    for (int i = 0; i < 3; ++i) {
      append(&out, ax[i]);
      out += ' ';
    }
    out += "XYZ\n";
    if (jt.num_dofs() > 0) {
      const std::vector<int> order = io_detail::asf_dof_order(jt);
      out += "    dof";
      for (int c : order) out += " " + channel_asf_name(jt.channels[static_cast<size_t>(c)]);
      out += "\n";
      bool bounded = false;
      for (const Limit& l : jt.limits) bounded = bounded || l.bounded();
      if (bounded) {
        for (size_t k = 0; k < order.size(); ++k) {
          const int c = order[k];
          const double f = is_rotation(jt.channels[static_cast<size_t>(c)]) ? 1.0 / kDegToRad : 1.0 / mm;
          const Limit& l = jt.limits[static_cast<size_t>(c)];
          out += k == 0 ? "    limits (" : "           (";
          append_bound(&out, l.lower * f);
          out += ' ';
          append_bound(&out, l.upper * f);
          out += ")\n";
        }
      }
    }
    out += "  end\n";
  }
  out += ":hierarchy\n  begin\n";
  for (int j = 0; j < s.num_joints(); ++j) {
    if (s.joint(j).is_end_site) continue;
    std::string line;
    for (int c : s.children(j))
      if (!s.joint(c).is_end_site) line += " " + s.joint(c).name;
    if (!line.empty()) out += "    " + asf_name(s, j) + line + "\n";
  }
  out += "  end\n";
  return out;
}

std::string format_amc(const Motion& motion) {
  const Skeleton& s = motion.skeleton;
  std::string why;
  if (!is_asf_compatible(s, &why)) throw InvalidArgument(why);
  motion.validate();
  const double mm = unit_of(s);
  struct Item {
    std::string name;
    std::vector<int> dof;
    std::vector<double> scale;
  };
  std::vector<Item> items;
  for (int j = 0; j < s.num_joints(); ++j) {
    const Joint& jt = s.joint(j);
    if (jt.is_end_site || jt.num_dofs() == 0) continue;
    Item it;
    it.name = asf_name(s, j);
    for (int c : io_detail::asf_dof_order(jt)) {
      it.dof.push_back(jt.first_dof + c);
      it.scale.push_back(is_rotation(jt.channels[static_cast<size_t>(c)]) ? 1.0 / kDegToRad : 1.0 / mm);
    }
    items.push_back(std::move(it));
  }
  std::string out;
  out.reserve(static_cast<size_t>(motion.num_frames()) * static_cast<size_t>(s.num_dofs()) * 12 + 256);
  out += "# AMC written by priortrack\n:FULLY-SPECIFIED\n:DEGREES\n";
  for (int f = 0; f < motion.num_frames(); ++f) {
    out += std::to_string(f + 1);
    out += '\n';
    for (const Item& it : items) {
      out += it.name;
      for (size_t k = 0; k < it.dof.size(); ++k) {
        out += ' ';
        append(&out, motion.frames(f, it.dof[k]) * it.scale[k]);
      }
      out += '\n';
    }
  }
  return out;
}

void write_asf(const std::filesystem::path& path, const Skeleton& skeleton) {
  write_file_atomic(path, format_asf(skeleton));
}

void write_amc(const std::filesystem::path& path, const Motion& motion) { write_file_atomic(path, format_amc(motion)); }

}  // namespace priortrack
