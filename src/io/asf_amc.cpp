#include "priortrack/io/asf_amc.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_map>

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

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kDigits = 12;  // significant digits written to ASF/AMC files

std::string str(std::string_view s) { return std::string(s); }

// "XYZ" etc. for ASF `axis`: three letters from X, Y, Z.
bool parse_asf_axis_order(std::string_view text, AxisOrder* out) {
  if (text.size() != 3) return false;
  for (size_t i = 0; i < 3; ++i) {
    char c = text[i];
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
    if (c < 'X' || c > 'Z') return false;
    (*out)[i] = c - 'X';
  }
  return true;
}

// C for "axis a0 a1 a2 ORDER": the listed rotations applied first to last.
Eigen::Matrix3d asf_axis_matrix(const Eigen::Vector3d& angles_rad, const AxisOrder& order) {
  return axis_rotation(order[2], angles_rad[2]) * axis_rotation(order[1], angles_rad[1]) *
         axis_rotation(order[0], angles_rad[0]);
}

// Limit bound token: a number or +-inf.
bool parse_bound(std::string_view token, double* out) {
  if (parse_double(token, out)) return true;
  std::string_view t = token;
  double sign = 1.0;
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
    sign = t[0] == '-' ? -1.0 : 1.0;
    t.remove_prefix(1);
  }
  if (iequals(t, "inf") || iequals(t, "infinity")) {
    *out = sign * kInf;
    return true;
  }
  return false;
}

struct AsfBone {
  std::string name;
  int begin_line = 0;
  int name_line = 0;
  int dof_line = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  bool has_direction = false;
  double length = 0.0;
  bool has_length = false;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // file angle units
  AxisOrder axis_order{0, 1, 2};
  std::vector<Channel> dofs;
  std::vector<Limit> limits;  // file units
  int limits_line = 0;
};

struct HierarchyLine {
  int line = 0;
  std::vector<std::string> names;  // parent first
};

class AsfParser {
 public:
  AsfParser(std::string_view text, const std::string& source) : reader_(text), source_(source) {}

  Skeleton parse() {
    std::string_view line;
    std::vector<std::string_view> tok;
    while (reader_.next(&line)) {
      const std::string_view t = trim(line);
      if (t.empty() || t[0] == '#') continue;
      split_tokens(t, &tok);
      if (t[0] == ':') {
        keyword(tok);
        continue;
      }
      switch (section_) {
        case Section::Units: units(tok); break;
        case Section::Documentation: break;
        case Section::Root: root(tok); break;
        case Section::Bones: bone_line(t, tok); break;
        case Section::Hierarchy: hierarchy(tok); break;
        case Section::Ignored: break;
        case Section::None:
          fail("a section keyword such as ':units', ':root', ':bonedata' or ':hierarchy'", quoted(str(tok[0])));
      }
    }
    if (current_ != nullptr) {
      fail_at(reader_.last_line_number(), "'end' closing the bone that begins at line " + std::to_string(current_->begin_line),
              "<end of input>");
    }
    if (in_hierarchy_block_) fail_at(reader_.last_line_number(), "'end' closing the :hierarchy block", "<end of input>");
    if (!seen_root_) fail_at(reader_.last_line_number(), "a ':root' section", "<end of input> without one");
    if (!seen_bonedata_) fail_at(reader_.last_line_number(), "a ':bonedata' section", "<end of input> without one");
    if (!seen_hierarchy_) fail_at(reader_.last_line_number(), "a ':hierarchy' section", "<end of input> without one");
    return build();
  }

 private:
  enum class Section { None, Units, Documentation, Root, Bones, Hierarchy, Ignored };

  [[noreturn]] void fail(const std::string& expected, const std::string& found) const {
    throw ParseError(source_, reader_.line_number(), expected, found);
  }
  [[noreturn]] void fail_at(int line, const std::string& expected, const std::string& found) const {
    throw ParseError(source_, line, expected, found);
  }

  double number(std::string_view token, const std::string& what) const {
    double v = 0;
    if (!parse_double(token, &v)) fail("a number for " + what, quoted(str(token)));
    return v;
  }

  void expect_count(const std::vector<std::string_view>& tok, size_t n, const std::string& what) const {
    if (tok.size() != n) {
      fail(std::to_string(n - 1) + " value" + (n == 2 ? "" : "s") + " after '" + str(tok[0]) + "' (" + what + ")",
           std::to_string(tok.size() - 1));
    }
  }

  double angle_factor() const { return degrees_ ? kDegToRad : 1.0; }

  void keyword(const std::vector<std::string_view>& tok) {
    if (current_ != nullptr) fail("'end' closing the bone that begins at line " + std::to_string(current_->begin_line), quoted(str(tok[0])));
    if (in_hierarchy_block_) fail("'end' closing the :hierarchy block", quoted(str(tok[0])));
    const std::string_view k = tok[0];
    if (iequals(k, ":version")) {
      section_ = Section::Ignored;
    } else if (iequals(k, ":name")) {
      if (tok.size() >= 2) name_ = str(tok[1]);
      section_ = Section::Ignored;
    } else if (iequals(k, ":units")) {
      section_ = Section::Units;
    } else if (iequals(k, ":documentation")) {
      section_ = Section::Documentation;
    } else if (iequals(k, ":root")) {
      if (seen_root_) fail("one ':root' section", "a second one");
      seen_root_ = true;
      section_ = Section::Root;
    } else if (iequals(k, ":bonedata")) {
      if (seen_bonedata_) fail("one ':bonedata' section", "a second one");
      seen_bonedata_ = true;
      section_ = Section::Bones;
    } else if (iequals(k, ":hierarchy")) {
      if (seen_hierarchy_) fail("one ':hierarchy' section", "a second one");
      seen_hierarchy_ = true;
      section_ = Section::Hierarchy;
    } else if (iequals(k, ":skin")) {
      section_ = Section::Ignored;  // Acclaim allows a skin file reference; it has no geometry for us
    } else {
      fail("an ASF section keyword (:version, :name, :units, :documentation, :root, :bonedata, :hierarchy)",
           quoted(str(k)));
    }
  }

  void units(const std::vector<std::string_view>& tok) {
    if (iequals(tok[0], "length")) {
      expect_count(tok, 2, "file units per inch");
      length_ = number(tok[1], ":units length");
      if (!(length_ > 0)) fail("a positive :units length", quoted(str(tok[1])));
    } else if (iequals(tok[0], "angle")) {
      expect_count(tok, 2, "deg or rad");
      if (iequals(tok[1], "deg") || iequals(tok[1], "degree") || iequals(tok[1], "degrees")) degrees_ = true;
      else if (iequals(tok[1], "rad") || iequals(tok[1], "radian") || iequals(tok[1], "radians")) degrees_ = false;
      else fail("'deg' or 'rad' for :units angle", quoted(str(tok[1])));
    } else if (iequals(tok[0], "mass")) {
      expect_count(tok, 2, "mass unit");
      number(tok[1], ":units mass");
    } else {
      fail("a :units entry (mass, length, angle)", quoted(str(tok[0])));
    }
  }

  void root(const std::vector<std::string_view>& tok) {
    const std::string_view k = tok[0];
    if (iequals(k, "order")) {
      root_channels_.clear();
      for (size_t i = 1; i < tok.size(); ++i) {
        Channel c;
        if (!parse_channel(tok[i], &c)) fail("a root DOF (TX, TY, TZ, RX, RY, RZ)", quoted(str(tok[i])));
        for (Channel seen : root_channels_)
          if (seen == c) fail("each root DOF once", quoted(str(tok[i])) + " twice");
        root_channels_.push_back(c);
      }
    } else if (iequals(k, "axis")) {
      expect_count(tok, 2, "rotation order of the orientation, e.g. XYZ");
      if (!parse_asf_axis_order(tok[1], &root_axis_order_)) fail("an axis order such as XYZ", quoted(str(tok[1])));
    } else if (iequals(k, "position")) {
      expect_count(tok, 4, "x y z");
      for (int i = 0; i < 3; ++i) root_position_[i] = number(tok[static_cast<size_t>(i + 1)], "root position");
    } else if (iequals(k, "orientation")) {
      expect_count(tok, 4, "three angles");
      for (int i = 0; i < 3; ++i) root_orientation_[i] = number(tok[static_cast<size_t>(i + 1)], "root orientation");
    } else {
      fail("a :root entry (order, axis, position, orientation)", quoted(str(k)));
    }
  }

  void parse_limit_pairs(std::string_view text) {
    // "(-160.0 20.0) (-70 70)": parentheses may touch the numbers or stand alone.
    size_t i = 0;
    const auto skip = [&] {
      while (i < text.size() && io_detail::is_space(text[i])) ++i;
    };
    const auto bound = [&](const char* which) {
      skip();
      const size_t b = i;
      while (i < text.size() && !io_detail::is_space(text[i]) && text[i] != ')' && text[i] != '(') ++i;
      double v = 0;
      const std::string_view token = text.substr(b, i - b);
      if (!parse_bound(token, &v)) fail(std::string("a number or inf for the ") + which + " limit of bone '" + current_->name + "'", quoted(str(token)));
      return v;
    };
    skip();
    while (i < text.size()) {
      if (text[i] != '(') fail("'(' opening a limits pair (lower upper)", quoted(str(text.substr(i))));
      ++i;
      Limit l;
      l.lower = bound("lower");
      l.upper = bound("upper");
      skip();
      if (i >= text.size() || text[i] != ')') fail("')' closing a limits pair", quoted(str(text.substr(std::min(i, text.size())))));
      ++i;
      if (l.lower > l.upper) fail("lower <= upper in a limits pair", "(" + io_detail::format_number(l.lower, 9) + " " + io_detail::format_number(l.upper, 9) + ")");
      current_->limits.push_back(l);
      skip();
    }
  }

  void bone_line(std::string_view line, const std::vector<std::string_view>& tok) {
    const std::string_view k = tok[0];
    if (current_ == nullptr) {
      if (!iequals(k, "begin")) fail("'begin' starting a bone", quoted(str(k)));
      bones_.emplace_back();
      current_ = &bones_.back();
      current_->begin_line = reader_.line_number();
      in_limits_ = false;
      return;
    }
    if (line[0] == '(') {
      if (!in_limits_) fail("a bone field (id, name, direction, length, axis, dof, limits, end)", quoted(str(k)));
      parse_limit_pairs(line);
      return;
    }
    in_limits_ = false;
    if (iequals(k, "end")) {
      close_bone();
    } else if (iequals(k, "begin")) {
      fail("'end' closing the bone that begins at line " + std::to_string(current_->begin_line), "'begin'");
    } else if (iequals(k, "id")) {
      expect_count(tok, 2, "bone id");
    } else if (iequals(k, "name")) {
      expect_count(tok, 2, "bone name");
      current_->name = str(tok[1]);
      current_->name_line = reader_.line_number();
    } else if (iequals(k, "direction")) {
      expect_count(tok, 4, "x y z");
      for (int i = 0; i < 3; ++i) current_->direction[i] = number(tok[static_cast<size_t>(i + 1)], "bone direction");
      current_->has_direction = true;
    } else if (iequals(k, "length")) {
      expect_count(tok, 2, "bone length");
      current_->length = number(tok[1], "bone length");
      if (current_->length < 0) fail("a non-negative bone length", quoted(str(tok[1])));
      current_->has_length = true;
    } else if (iequals(k, "axis")) {
      expect_count(tok, 5, "three angles and a rotation order such as XYZ");
      for (int i = 0; i < 3; ++i) current_->axis[i] = number(tok[static_cast<size_t>(i + 1)], "bone axis");
      if (!parse_asf_axis_order(tok[4], &current_->axis_order)) fail("an axis order such as XYZ", quoted(str(tok[4])));
    } else if (iequals(k, "dof")) {
      current_->dof_line = reader_.line_number();
      current_->dofs.clear();
      for (size_t i = 1; i < tok.size(); ++i) {
        Channel c;
        if (iequals(tok[i], "l")) fail("a rotation or translation DOF (rx ry rz tx ty tz); bone stretching 'l' is not supported", "'l'");
        if (!parse_channel(tok[i], &c) || tok[i].size() != 2) fail("a DOF name (rx ry rz tx ty tz)", quoted(str(tok[i])));
        for (Channel seen : current_->dofs)
          if (seen == c) fail("each DOF of a bone once", quoted(str(tok[i])) + " twice");
        current_->dofs.push_back(c);
      }
    } else if (iequals(k, "limits")) {
      current_->limits_line = reader_.line_number();
      current_->limits.clear();
      in_limits_ = true;
      parse_limit_pairs(trim(trim(line).substr(k.size())));
    } else if (iequals(k, "bodymass") || iequals(k, "cofmass")) {
      // Dynamics data: accepted, not used.
    } else {
      fail("a bone field (id, name, direction, length, axis, dof, limits, bodymass, cofmass, end)", quoted(str(k)));
    }
  }

  void close_bone() {
    AsfBone& b = *current_;
    const int line = reader_.line_number();
    if (b.name.empty()) fail_at(line, "a 'name' in the bone that begins at line " + std::to_string(b.begin_line), "'end' before it");
    if (!b.has_direction) fail_at(line, "a 'direction' for bone '" + b.name + "'", "'end' before it");
    if (!b.has_length) fail_at(line, "a 'length' for bone '" + b.name + "'", "'end' before it");
    if (b.limits_line > 0 && b.limits.size() != b.dofs.size()) {
      fail_at(b.limits_line, std::to_string(b.dofs.size()) + " limits pairs for bone '" + b.name + "' (one per DOF)",
              std::to_string(b.limits.size()));
    }
    if (!io_detail::is_asf_bone_name(b.name)) {
      fail_at(b.name_line, "a bone name that is not 'root', 'begin', 'end', a number, a comment or a keyword",
              "'" + b.name + "'");
    }
    if (const auto it = bone_index_.find(b.name); it != bone_index_.end()) {
      fail_at(b.name_line, "a unique bone name", "'" + b.name + "' again (first at line " +
                                                     std::to_string(bones_[static_cast<size_t>(it->second)].name_line) + ")");
    }
    const double norm = b.direction.stableNorm();
    if (b.length > 0 && !(norm > 0)) fail_at(line, "a non-zero direction for bone '" + b.name + "'", "0 0 0");
    if (norm > 0) b.direction /= norm;
    bone_index_.emplace(b.name, static_cast<int>(bones_.size() - 1));
    current_ = nullptr;
  }

  void hierarchy(const std::vector<std::string_view>& tok) {
    if (!in_hierarchy_block_) {
      if (!iequals(tok[0], "begin")) fail("'begin' opening the :hierarchy block", quoted(str(tok[0])));
      in_hierarchy_block_ = true;
      return;
    }
    if (iequals(tok[0], "end")) {
      in_hierarchy_block_ = false;
      return;
    }
    if (tok.size() < 2) fail("a parent followed by its children", quoted(str(tok[0])) + " alone");
    HierarchyLine h;
    h.line = reader_.line_number();
    for (auto t : tok) h.names.push_back(str(t));
    hierarchy_.push_back(std::move(h));
  }

  Skeleton build() {
    const int nb = static_cast<int>(bones_.size());
    std::vector<int> parent(static_cast<size_t>(nb), -2);  // -2 unset, -1 root
    std::vector<int> parent_line(static_cast<size_t>(nb), 0);
    std::vector<std::vector<int>> children(static_cast<size_t>(nb) + 1);  // index nb = root
    const auto lookup = [&](const std::string& name, int line, bool allow_root) {
      if (allow_root && name == "root") return -1;
      const auto it = bone_index_.find(name);
      if (it == bone_index_.end()) {
        fail_at(line, allow_root ? "'root' or a bone defined in :bonedata" : "a bone defined in :bonedata", "'" + name + "'");
      }
      return it->second;
    };
    for (const HierarchyLine& h : hierarchy_) {
      const int p = lookup(h.names[0], h.line, true);
      for (size_t i = 1; i < h.names.size(); ++i) {
        const int c = lookup(h.names[i], h.line, false);
        if (c == p) fail_at(h.line, "a bone other than its own parent", "'" + h.names[i] + "' under itself");
        if (parent[static_cast<size_t>(c)] != -2) {
          fail_at(h.line, "one parent for bone '" + h.names[i] + "'",
                  "a second one (first at line " + std::to_string(parent_line[static_cast<size_t>(c)]) + ")");
        }
        parent[static_cast<size_t>(c)] = p;
        parent_line[static_cast<size_t>(c)] = h.line;
        children[static_cast<size_t>(p < 0 ? nb : p)].push_back(c);
      }
    }
    for (int b = 0; b < nb; ++b) {
      if (parent[static_cast<size_t>(b)] == -2) {
        fail_at(bones_[static_cast<size_t>(b)].begin_line, "bone '" + bones_[static_cast<size_t>(b)].name + "' to be listed in :hierarchy",
                "no parent for it");
      }
    }

    Skeleton s;
    s.name = name_.empty() ? std::filesystem::path(source_).stem().string() : name_;
    if (s.name.empty()) s.name = "asf";
    s.source = SkeletonSource::Asf;
    s.source_length_unit_mm = 25.4 / length_;
    s.source_angles_in_degrees = degrees_;
    const double mm = s.source_length_unit_mm;

    for (const AsfBone& b : bones_) {
      if (!(b.direction * b.length * mm).allFinite())
        fail_at(b.begin_line, "a bone length that is finite in mm (bone '" + b.name + "')", "an overflow");
    }
    if (!(root_position_ * mm).allFinite()) fail_at(reader_.last_line_number(), "a finite root position in mm", "an overflow");
    Joint r;
    r.name = "root";
    r.offset = root_position_ * mm;
    r.dof_frame = asf_axis_matrix(root_orientation_ * angle_factor(), root_axis_order_);
    r.channels = root_channels_;
    for (int c = r.num_dofs() - 1; c >= 0; --c)
      if (is_rotation(r.channels[static_cast<size_t>(c)])) r.composition.push_back(c);
    s.add_joint(std::move(r));

    std::vector<bool> visited(static_cast<size_t>(nb), false);
    // Depth first, children in the order listed, iteratively (a long chain must not overflow the stack).
    struct Item {
      int bone;
      int parent_joint;
    };
    std::vector<Item> stack;
    const auto push_children = [&](int parent_bone, int parent_joint) {
      const auto& ch = children[static_cast<size_t>(parent_bone < 0 ? nb : parent_bone)];
      for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back({*it, parent_joint});
    };
    push_children(-1, 0);
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const AsfBone& b = bones_[static_cast<size_t>(item.bone)];
      visited[static_cast<size_t>(item.bone)] = true;
      const int pb = parent[static_cast<size_t>(item.bone)];
      Joint j;
      j.name = b.name;
      j.parent = item.parent_joint;
      if (pb >= 0) {
        const AsfBone& p = bones_[static_cast<size_t>(pb)];
        j.offset = p.direction * p.length * mm;
      }
      j.dof_frame = asf_axis_matrix(b.axis * angle_factor(), b.axis_order);
      j.channels = b.dofs;
      bool has_translation = false;
      for (size_t c = 0; c < b.dofs.size(); ++c) {
        Limit l = c < b.limits.size() ? b.limits[c] : Limit{};
        const double f = is_rotation(b.dofs[c]) ? angle_factor() : mm;
        l.lower *= f;
        l.upper *= f;
        j.limits.push_back(l);
        has_translation = has_translation || !is_rotation(b.dofs[c]);
      }
      if (has_translation && !j.dof_frame.isIdentity(1e-12)) {
        fail_at(b.dof_line, "translation DOFs only on bones whose axis is 0 0 0 (bone '" + b.name + "')",
                "a rotated axis");
      }
      for (int c = j.num_dofs() - 1; c >= 0; --c)
        if (is_rotation(j.channels[static_cast<size_t>(c)])) j.composition.push_back(c);
      const int index = s.add_joint(std::move(j));
      const auto& ch = children[static_cast<size_t>(item.bone)];
      if (ch.empty()) {
        Joint e;
        e.name = unique_end_name(b.name);
        e.parent = index;
        e.offset = b.direction * b.length * mm;
        e.is_end_site = true;
        s.add_joint(std::move(e));
      } else {
        push_children(item.bone, index);
      }
    }
    for (int b = 0; b < nb; ++b) {
      if (!visited[static_cast<size_t>(b)]) {
        fail_at(parent_line[static_cast<size_t>(b)], "a hierarchy connected to 'root'",
                "bone '" + bones_[static_cast<size_t>(b)].name + "' in a cycle");
      }
    }
    return s;
  }

  std::string unique_end_name(const std::string& bone) const {
    std::string name = bone + "_end";
    for (int k = 2; bone_index_.count(name) > 0 || name == "root"; ++k) name = bone + "_end" + std::to_string(k);
    return name;
  }

  LineReader reader_;
  const std::string& source_;
  Section section_ = Section::None;
  std::string name_;
  double length_ = 1.0;  // Acclaim default: inches
  bool degrees_ = true;
  bool seen_root_ = false, seen_bonedata_ = false, seen_hierarchy_ = false;
  std::vector<Channel> root_channels_;
  AxisOrder root_axis_order_{0, 1, 2};
  Eigen::Vector3d root_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d root_orientation_ = Eigen::Vector3d::Zero();
  std::vector<AsfBone> bones_;  // deque-like use: pointer current_ only valid until next emplace
  AsfBone* current_ = nullptr;
  bool in_limits_ = false;
  std::unordered_map<std::string, int> bone_index_;
  bool in_hierarchy_block_ = false;
  std::vector<HierarchyLine> hierarchy_;
};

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

std::string asf_name(const Skeleton& s, int joint) { return joint == 0 ? std::string("root") : s.joint(joint).name; }

double unit_of(const Skeleton& s) {
  const double u = s.source_length_unit_mm;
  return (u > 0 && std::isfinite(u)) ? u : 1.0;
}

void append(std::string* out, double v) { io_detail::append_number(out, v, kDigits); }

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

Skeleton parse_asf(std::string_view text, const std::string& source) { return AsfParser(text, source).parse(); }

Skeleton read_asf(const std::filesystem::path& path) { return parse_asf(read_file(path), path.string()); }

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
  io_detail::append_scale(&out, 25.4 / mm, kDigits);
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
