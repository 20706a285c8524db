#include "priortrack/io/bvh.h"

#include <array>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

#include "io/text_scan.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack {

using io_detail::iequals;
using io_detail::kDegToRad;
using io_detail::LineReader;
using io_detail::parse_double;
using io_detail::split_tokens;
using io_detail::trim;

namespace {

constexpr long long kMaxChannelsPerJoint = 64;

std::string str(std::string_view s) { return std::string(s); }

struct Token {
  std::string_view text;
  int line = 0;
};

struct Node {
  std::string name;  // empty for end sites until named
  int parent = -1;
  int line = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units
  std::vector<Channel> channels;
  bool end_site = false;
};

const char* kChannelList = "Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation";

// BVH spells channels in full ("Xrotation"); parse_channel also takes the ASF "rx", which a BVH
// file must not use.
bool parse_bvh_channel(std::string_view text, Channel* out) {
  for (Channel c : {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Xrotation, Channel::Yrotation,
                    Channel::Zrotation}) {
    if (iequals(text, channel_name(c))) {
      *out = c;
      return true;
    }
  }
  return false;
}

// Per DOF: file unit -> radians (rotations, degrees in the file) or mm (positions).
std::vector<double> dof_scales(const Skeleton& s, double rotation_scale, double translation_scale) {
  std::vector<double> scale(static_cast<size_t>(s.num_dofs()));
  for (const Joint& j : s.joints())
    for (int c = 0; c < j.num_dofs(); ++c)
      scale[static_cast<size_t>(j.first_dof + c)] = is_rotation(j.channels[static_cast<size_t>(c)]) ? rotation_scale : translation_scale;
  return scale;
}

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& source, const BvhReadOptions& options)
      : reader_(text), source_(source), options_(options) {}

  Motion parse() {
    if (!(options_.length_unit_mm >= 0) || !std::isfinite(options_.length_unit_mm))
      throw InvalidArgument("BvhReadOptions::length_unit_mm must be 0 (guess) or a positive number of mm");
    tokenize_hierarchy();
    parse_hierarchy();
    Skeleton skeleton = build_skeleton();
    Motion m;
    m.source = source_;
    m.skeleton = std::move(skeleton);
    parse_motion(&m);
    absolute_translations_to_offsets(&m);
    return m;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& expected, const std::string& found) const {
    throw ParseError(source_, line, expected, found);
  }

  // Hierarchy tokens up to (not including) the MOTION line.
  void tokenize_hierarchy() {
    std::string_view line;
    std::vector<std::string_view> tok;
    while (reader_.next(&line)) {
      split_tokens(line, &tok);
      if (!tok.empty() && iequals(tok[0], "MOTION")) {
        reader_.unread();
        return;
      }
      for (auto t : tok) tokens_.push_back({t, reader_.line_number()});
    }
  }

  bool at_end() const { return pos_ >= tokens_.size(); }
  const Token& peek() const { return tokens_[pos_]; }
  int current_line() const { return at_end() ? reader_.last_line_number() : peek().line; }
  std::string found_here() const { return at_end() ? std::string("<end of hierarchy>") : quoted(str(peek().text)); }

  void expect_word(std::string_view word, const std::string& context) {
    if (at_end() || !iequals(peek().text, word)) fail(current_line(), "'" + str(word) + "' " + context, found_here());
    ++pos_;
  }

  // The rest of the keyword's line (joint names may contain spaces), without a trailing '{'.
  std::string read_name(int keyword_line, const std::string& keyword) {
    std::string name;
    while (!at_end() && peek().line == keyword_line && peek().text != "{") {
      if (!name.empty()) name += ' ';
      name += peek().text;
      ++pos_;
    }
    if (name.empty()) fail(keyword_line, "a joint name after " + keyword, found_here());
    return name;
  }

  double read_number(const std::string& what) {
    double v = 0;
    if (at_end() || !parse_double(peek().text, &v)) fail(current_line(), "a number for " + what, found_here());
    ++pos_;
    return v;
  }

  // '{' OFFSET x y z [CHANNELS n ...] — OFFSET and CHANNELS in either order.
  void open_node(Node node) {
    const std::string who = node.end_site ? "the End Site of '" + nodes_[static_cast<size_t>(node.parent)].name + "'"
                                          : "joint '" + node.name + "'";
    expect_word("{", "opening " + who);
    bool has_offset = false, has_channels = false;
    while (!at_end()) {
      if (iequals(peek().text, "OFFSET")) {
        if (has_offset) fail(current_line(), "one OFFSET in " + who, "a second one");
        ++pos_;
        for (int i = 0; i < 3; ++i) node.offset[i] = read_number("OFFSET of " + who);
        has_offset = true;
      } else if (iequals(peek().text, "CHANNELS") && !node.end_site) {
        if (has_channels) fail(current_line(), "one CHANNELS line in " + who, "a second one");
        ++pos_;
        long long n = -1;
        if (at_end() || !io_detail::parse_int(peek().text, &n) || n < 0 || n > kMaxChannelsPerJoint) {
          fail(current_line(), "a channel count (0.." + std::to_string(kMaxChannelsPerJoint) + ") after CHANNELS in " + who,
               found_here());
        }
        ++pos_;
        for (long long c = 0; c < n; ++c) {
          Channel ch;
          if (at_end() || !parse_bvh_channel(peek().text, &ch)) {
            fail(current_line(), "channel " + std::to_string(c + 1) + " of " + std::to_string(n) + " of " + who + " (" + kChannelList + ")",
                 found_here());
          }
          node.channels.push_back(ch);
          ++pos_;
        }
        has_channels = true;
      } else {
        break;
      }
    }
    if (!has_offset) fail(current_line(), "OFFSET in " + who, found_here());
    if (!node.end_site && !has_channels) fail(current_line(), "CHANNELS in " + who, found_here());
    if (!node.end_site) names_.emplace(node.name, node.line);
    nodes_.push_back(std::move(node));
    stack_.push_back(static_cast<int>(nodes_.size() - 1));
  }

  void parse_hierarchy() {
    expect_word("HIERARCHY", "at the start of a BVH file");
    if (at_end() || !iequals(peek().text, "ROOT")) fail(current_line(), "'ROOT' after HIERARCHY", found_here());
    const int root_line = peek().line;
    ++pos_;
    Node root;
    root.name = read_name(root_line, "ROOT");
    root.line = root_line;
    open_node(std::move(root));
    // Iterative descent: nesting depth is bounded by the input, never by the call stack.
    while (!stack_.empty()) {
      const int top = stack_.back();
      const Node& parent = nodes_[static_cast<size_t>(top)];
      if (at_end()) {
        fail(current_line(),
             "'}' closing " + (parent.end_site ? std::string("an End Site") : "joint '" + parent.name + "'") + " (opened at line " +
                 std::to_string(parent.line) + ")",
             "<end of hierarchy>");
      }
      const Token t = peek();
      if (t.text == "}") {
        ++pos_;
        stack_.pop_back();
        continue;
      }
      if (parent.end_site) fail(t.line, "'}' closing the End Site opened at line " + std::to_string(parent.line), quoted(str(t.text)));
      if (iequals(t.text, "JOINT")) {
        ++pos_;
        Node j;
        j.name = read_name(t.line, "JOINT");
        j.line = t.line;
        j.parent = top;
        if (const auto it = names_.find(j.name); it != names_.end())
          fail(t.line, "a unique joint name", "'" + j.name + "' again (first at line " + std::to_string(it->second) + ")");
        open_node(std::move(j));
      } else if (iequals(t.text, "End")) {
        ++pos_;
        if (at_end() || !iequals(peek().text, "Site")) fail(current_line(), "'Site' after 'End'", found_here());
        ++pos_;
        Node e;
        e.end_site = true;
        e.line = t.line;
        e.parent = top;
        open_node(std::move(e));
      } else {
        fail(t.line, "JOINT, End Site or '}' in joint '" + parent.name + "'", quoted(str(t.text)));
      }
    }
    if (!at_end()) {
      fail(current_line(), iequals(peek().text, "ROOT") ? "'MOTION' (one ROOT per file)" : "'MOTION' after the hierarchy",
           found_here());
    }
  }

  Skeleton build_skeleton() {
    // Rest extent in file units decides the unit when it is not given.
    std::vector<Eigen::Vector3d> rest(nodes_.size());
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (size_t i = 0; i < nodes_.size(); ++i) {
      const Node& n = nodes_[i];
      rest[i] = n.parent < 0 ? n.offset : Eigen::Vector3d(rest[static_cast<size_t>(n.parent)] + n.offset);
      lo = lo.cwiseMin(rest[i]);
      hi = hi.cwiseMax(rest[i]);
    }
    const double extent = (hi - lo).maxCoeff();
    unit_ = options_.length_unit_mm > 0 ? options_.length_unit_mm : guess_bvh_length_unit_mm(extent);

    Skeleton s;
    s.name = std::filesystem::path(source_).stem().string();
    if (s.name.empty()) s.name = "bvh";
    s.source = SkeletonSource::Bvh;
    s.source_length_unit_mm = unit_;
    s.source_angles_in_degrees = true;
    std::unordered_set<std::string> used;
    for (const Node& n : nodes_)
      if (!n.end_site) used.insert(n.name);
    for (Node& n : nodes_) {
      if (!n.end_site) continue;
      const std::string base = nodes_[static_cast<size_t>(n.parent)].name + "_end";
      std::string name = base;
      for (int k = 2; used.count(name) > 0; ++k) name = base + std::to_string(k);
      used.insert(name);
      n.name = name;
    }
    for (const Node& n : nodes_) {
      if (!(n.offset * unit_).allFinite())
        fail(n.line, "an OFFSET whose size in mm is finite (unit " + io_detail::format_number(unit_, 9) + " mm)", "an overflow");
      Joint j;
      j.name = n.name;
      j.parent = n.parent;
      j.offset = n.offset * unit_;
      j.channels = n.channels;
      j.is_end_site = n.end_site;
      s.add_joint(std::move(j));
    }
    return s;
  }

  void parse_motion(Motion* m) {
    std::string_view line;
    std::vector<std::string_view> tok;
    const auto next_nonblank = [&]() {
      while (reader_.next(&line))
        if (!trim(line).empty()) return true;
      return false;
    };
    if (!next_nonblank()) fail(reader_.last_line_number(), "'MOTION' after the hierarchy", "<end of input>");
    split_tokens(line, &tok);
    if (tok.size() != 1) fail(reader_.line_number(), "'MOTION' alone on its line", quoted(str(trim(line))));

    // "Frames: N" and "Frame Time: t", the colon possibly glued to the value.
    const auto header = [&](const char* key, const std::string& expected) -> std::string_view {
      if (!next_nonblank()) fail(reader_.last_line_number(), expected, "<end of input>");
      const std::string_view t = trim(line);
      const size_t colon = t.find(':');
      std::string k;
      if (colon != std::string_view::npos) {
        split_tokens(t.substr(0, colon), &tok);
        for (auto w : tok) k += (k.empty() ? "" : " ") + str(w);
      }
      if (colon == std::string_view::npos || !iequals(k, key)) fail(reader_.line_number(), expected, quoted(str(t)));
      return trim(t.substr(colon + 1));
    };
    const std::string_view frames_text = header("Frames", "'Frames: <count>'");
    long long declared = -1;
    if (!io_detail::parse_int(frames_text, &declared) || declared < 0)
      fail(reader_.line_number(), "a non-negative frame count after 'Frames:'", quoted(str(frames_text)));
    const std::string_view time_text = header("Frame Time", "'Frame Time: <seconds>'");
    double frame_time = 0;
    if (!parse_double(time_text, &frame_time) || !(frame_time > 0))
      fail(reader_.line_number(), "a positive frame time in seconds after 'Frame Time:'", quoted(str(time_text)));
    m->frame_time = frame_time;

    const Skeleton& s = m->skeleton;
    const auto ndofs = static_cast<size_t>(s.num_dofs());
    const std::vector<double> scale = dof_scales(s, kDegToRad, unit_);
    std::vector<double> data;
    long long frames = 0;
    while (next_nonblank()) {
      if (frames == declared) {
        fail(reader_.line_number(), "end of input after " + std::to_string(declared) + " frames (Frames: " + std::to_string(declared) + ")",
             "another frame line");
      }
      split_tokens(line, &tok);
      if (tok.size() != ndofs) {
        fail(reader_.line_number(),
             std::to_string(ndofs) + " values in frame " + std::to_string(frames) + " (the CHANNELS of the hierarchy)",
             std::to_string(tok.size()));
      }
      const size_t base = data.size();
      data.resize(base + ndofs);
      for (size_t d = 0; d < ndofs; ++d) {
        double v = 0;
        if (!parse_double(tok[d], &v)) {
          fail(reader_.line_number(), "a finite number for " + s.dof_name(static_cast<int>(d)) + " in frame " + std::to_string(frames),
               quoted(str(tok[d])));
        }
        data[base + d] = v * scale[d];
        if (!std::isfinite(data[base + d]))
          fail(reader_.line_number(), "a value of " + s.dof_name(static_cast<int>(d)) + " that fits a double in mm/radians", quoted(str(tok[d])));
      }
      ++frames;
    }
    if (frames != declared) {
      fail(reader_.last_line_number(), std::to_string(declared) + " frame lines (Frames: " + std::to_string(declared) + ")",
           std::to_string(frames));
    }
    m->frames = Eigen::Map<const FrameMatrix>(data.data(), static_cast<Eigen::Index>(frames), static_cast<Eigen::Index>(ndofs));
  }

  // Position channels on a joint below the root are read as translations added to OFFSET
  // (three.js, this project's writer). Some exporters (Axis Neuron, Blender-style readers) store
  // the joint's whole local translation in them instead, so that the values sit at the OFFSET in
  // every frame: added, every such bone would come out twice its length. A joint whose position
  // channels average within a quarter of its OFFSET's length of the OFFSET itself (a bone near
  // twice its rest length is no body) is read that way: the OFFSET is subtracted from its values.
  static void absolute_translations_to_offsets(Motion* m) {
    if (m->frames.rows() == 0) return;
    for (const Joint& j : m->skeleton.joints()) {
      if (j.parent < 0 || j.is_end_site) continue;
      std::array<int, 3> dof{-1, -1, -1};
      for (int c = 0; c < j.num_dofs(); ++c) {
        const Channel ch = j.channels[static_cast<size_t>(c)];
        if (!is_rotation(ch)) dof[static_cast<size_t>(channel_axis(ch))] = j.first_dof + c;
      }
      if (dof[0] < 0 || dof[1] < 0 || dof[2] < 0) continue;
      const double length = j.offset.norm();
      if (!(length > 1e-9)) continue;
      Eigen::Vector3d mean(m->frames.col(dof[0]).mean(), m->frames.col(dof[1]).mean(), m->frames.col(dof[2]).mean());
      if ((mean - j.offset).norm() >= 0.25 * length) continue;
      for (int a = 0; a < 3; ++a) m->frames.col(dof[static_cast<size_t>(a)]).array() -= j.offset[a];
    }
  }

  LineReader reader_;
  const std::string& source_;
  BvhReadOptions options_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> stack_;
  std::unordered_map<std::string, int> names_;
  double unit_ = 1.0;
};

// What read_name can return: tokens joined by single spaces, none of them a lone "{".
bool is_bvh_name(const std::string& name) {
  if (name.empty() || name.front() == ' ' || name.back() == ' ') return false;
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') return false;
    if (c == ' ' && i + 1 < name.size() && name[i + 1] == ' ') return false;
    if (c == '{' && (i == 0 || name[i - 1] == ' ') && (i + 1 == name.size() || name[i + 1] == ' ')) return false;
  }
  return true;
}

}  // namespace

bool BvhWriteOptions::IsValid(std::string* why) const {
  if (!(length_unit_mm > 0) || !std::isfinite(length_unit_mm)) {
    if (why) *why = "BvhWriteOptions::length_unit_mm must be a positive number of mm";
    return false;
  }
  if (precision < 1 || precision > 17) {
    if (why) *why = "BvhWriteOptions::precision must be 1..17 significant digits";
    return false;
  }
  return true;
}

double guess_bvh_length_unit_mm(double extent) {
  if (!(extent > 0) || !std::isfinite(extent)) return 10.0;
  constexpr double kCandidates[] = {1.0, 10.0, 25.4, 25.4 / 0.45, 1000.0};
  constexpr double kTypicalMm = 1700.0;
  double best = 10.0, best_score = std::numeric_limits<double>::infinity();
  bool best_in_range = false;
  for (double u : kCandidates) {
    const double h = extent * u;
    const bool in_range = h >= 500.0 && h <= 2500.0;
    const double score = std::abs(std::log(h / kTypicalMm));
    if ((in_range && !best_in_range) || (in_range == best_in_range && score < best_score)) {
      best = u;
      best_score = score;
      best_in_range = in_range;
    }
  }
  return best;
}

bool BvhReadOptions::IsValid(std::string* error) const {
  if (!(length_unit_mm >= 0) || !std::isfinite(length_unit_mm))
    return invalid_option(error, "BvhReadOptions::length_unit_mm must be >= 0 mm (0: guessed), found " + number_text(length_unit_mm));
  return true;
}

Motion parse_bvh(std::string_view text, const std::string& source, const BvhReadOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument(source + ": " + why);
  return BvhParser(text, source, options).parse();
}

Motion read_bvh(const std::filesystem::path& path, const BvhReadOptions& options) {
  return parse_bvh(read_file(path), path.string(), options);
}

bool is_bvh_compatible(const Skeleton& s, std::string* why) {
  const auto no = [&](const std::string& reason) {
    if (why) *why = "skeleton '" + s.name + "' is not BVH-compatible: " + reason;
    return false;
  };
  if (s.num_joints() == 0) return no("it has no joints");
  if (s.joint(0).is_end_site) return no("its root is an end site");
  for (int j = 0; j < s.num_joints(); ++j) {
    const Joint& jt = s.joint(j);
    if (jt.is_end_site) {
      if (jt.num_dofs() > 0) return no("end site '" + jt.name + "' has channels");
      if (!s.children(j).empty()) return no("end site '" + jt.name + "' has children");
      continue;
    }
    if (!is_bvh_name(jt.name)) return no("joint name '" + jt.name + "' contains tabs, line breaks, double spaces or a lone '{'");
    if (!jt.dof_frame.isIdentity(1e-12))
      return no("joint '" + jt.name + "' rotates in a non-identity dof frame (use to_bvh_form from io/convert.h)");
    std::vector<int> file_order;
    for (int c = 0; c < jt.num_dofs(); ++c)
      if (is_rotation(jt.channels[static_cast<size_t>(c)])) file_order.push_back(c);
    if (jt.composition != file_order)
      return no("joint '" + jt.name + "' composes its rotations in another order than it lists them (use to_bvh_form)");
  }
  return true;
}

std::string format_bvh(const Motion& motion, const BvhWriteOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument(why);
  const Skeleton& s = motion.skeleton;
  if (!is_bvh_compatible(s, &why)) throw InvalidArgument(why);
  motion.validate();
  const double unit = options.length_unit_mm;
  const int digits = options.precision;

  std::vector<std::vector<int>> children(static_cast<size_t>(s.num_joints()));
  for (int j = 1; j < s.num_joints(); ++j) children[static_cast<size_t>(s.joint(j).parent)].push_back(j);

  std::string out;
  out.reserve(static_cast<size_t>(s.num_joints()) * 120 +
              static_cast<size_t>(motion.num_frames()) * static_cast<size_t>(s.num_dofs()) * 11);
  out += "HIERARCHY\n";
  std::vector<int> dof_order;  // DOF indices in printed order
  dof_order.reserve(static_cast<size_t>(s.num_dofs()));
  // Iterative depth-first print: (joint, next child to visit).
  std::vector<std::pair<int, size_t>> stack{{0, 0}};
  const auto indent = [&](size_t depth) { out.append(depth, '\t'); };
  const auto open = [&](int j, size_t depth) {
    const Joint& jt = s.joint(j);
    indent(depth);
    if (jt.is_end_site) out += "End Site\n";
    else out += (j == 0 ? "ROOT " : "JOINT ") + jt.name + "\n";
    indent(depth);
    out += "{\n";
    indent(depth + 1);
    out += "OFFSET";
    for (int i = 0; i < 3; ++i) {
      out += ' ';
      io_detail::append_number(&out, jt.offset[i] / unit, digits);
    }
    out += '\n';
    if (!jt.is_end_site) {
      indent(depth + 1);
      out += "CHANNELS " + std::to_string(jt.num_dofs());
      for (int c = 0; c < jt.num_dofs(); ++c) {
        out += ' ';
        out += channel_name(jt.channels[static_cast<size_t>(c)]);
        dof_order.push_back(jt.first_dof + c);
      }
      out += '\n';
    }
  };
  open(0, 0);
  while (!stack.empty()) {
    auto& [j, next] = stack.back();
    const auto& ch = children[static_cast<size_t>(j)];
    const size_t depth = stack.size();
    if (next < ch.size()) {
      const int c = ch[next++];
      open(c, depth);
      stack.emplace_back(c, 0);
    } else {
      indent(depth - 1);
      out += "}\n";
      stack.pop_back();
    }
  }
  const std::vector<double> dof_scale = dof_scales(s, 1.0 / kDegToRad, 1.0 / unit);
  std::vector<double> scale(dof_order.size());
  for (size_t k = 0; k < dof_order.size(); ++k) scale[k] = dof_scale[static_cast<size_t>(dof_order[k])];
  out += "MOTION\nFrames: " + std::to_string(motion.num_frames()) + "\nFrame Time: ";
  io_detail::append_scale(&out, motion.frame_time, std::max(digits, 9));
  out += '\n';
  for (int f = 0; f < motion.num_frames(); ++f) {
    for (size_t k = 0; k < dof_order.size(); ++k) {
      if (k) out += ' ';
      io_detail::append_number(&out, motion.frames(f, dof_order[k]) * scale[k], digits);
    }
    out += '\n';
  }
  return out;
}

void write_bvh(const std::filesystem::path& path, const Motion& motion, const BvhWriteOptions& options) {
  write_file_atomic(path, format_bvh(motion, options));
}

}  // namespace priortrack
