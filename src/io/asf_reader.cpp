// ASF skeleton reader (priortrack/io/asf_amc.h): the AsfParser state machine over the
// :units, :root, :bonedata and :hierarchy sections.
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

namespace {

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

}  // namespace

Skeleton parse_asf(std::string_view text, const std::string& source) { return AsfParser(text, source).parse(); }

Skeleton read_asf(const std::filesystem::path& path) { return parse_asf(read_file(path), path.string()); }

}  // namespace priortrack
