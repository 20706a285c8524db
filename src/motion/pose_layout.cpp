#include "priortrack/motion/pose_layout.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"

namespace priortrack {

using nlohmann::json;

namespace {

constexpr const char* kFormatName = "priortrack.pose_layout";

std::string joint_channel_name(const Joint& jt, int channel) {
  return jt.name + "." + std::string(channel_name(jt.channels[static_cast<size_t>(channel)]));
}

// Why two skeletons cannot share a layout, or empty when they can: same joints (names, order)
// and the same DOFs (names, order).
std::string structure_difference(const Skeleton& a, const Skeleton& b) {
  if (a.num_joints() != b.num_joints())
    return std::to_string(a.num_joints()) + " joints versus " + std::to_string(b.num_joints());
  for (int j = 0; j < a.num_joints(); ++j)
    if (a.joint(j).name != b.joint(j).name) return "joint " + std::to_string(j) + " is '" + a.joint(j).name + "' versus '" + b.joint(j).name + "'";
  if (a.num_dofs() != b.num_dofs()) return std::to_string(a.num_dofs()) + " DOFs versus " + std::to_string(b.num_dofs());
  for (int d = 0; d < a.num_dofs(); ++d)
    if (a.dof_name(d) != b.dof_name(d)) return "DOF " + std::to_string(d) + " is '" + a.dof_name(d) + "' versus '" + b.dof_name(d) + "'";
  return {};
}

}  // namespace

bool PoseLayoutOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (heading_frame && parameterization != Parameterization::Positions)
    return fail("heading_frame applies to the positions parameterization only");
  if (heading_frame && include_root) return fail("heading_frame needs include_root = false (root-relative positions)");
  if (!up.allFinite() || !(up.norm() > 1e-12)) return fail("up must be a finite non-zero vector");
  return true;
}

PoseLayout::PoseLayout(const Skeleton& skeleton, const PoseLayoutOptions& options)
    : skeleton_(skeleton), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw InvalidArgument("pose layout of '" + skeleton_.name + "': " + why);
  const int n = skeleton_.num_joints();
  slot_of_joint_.assign(static_cast<size_t>(n), -1);
  const int first = options_.include_root ? 0 : 1;
  if (options_.parameterization == Parameterization::Positions) {
    static constexpr const char* kAxes[] = {".px", ".py", ".pz"};
    for (int j = first; j < n; ++j) {
      position_joints_.push_back(j);
      for (int c = 0; c < 3; ++c) entries_.push_back({skeleton_.joint(j).name + kAxes[c], j, EntryKind::Position, c, -1});
    }
  } else {
    for (int j = first; j < n; ++j) {
      const Joint& jt = skeleton_.joint(j);
      if (jt.num_dofs() == 0) continue;
      JointSlots slot;
      slot.joint = j;
      if (!jt.composition.empty()) {
        if (jt.composition.size() > 3)
          throw InvalidArgument("pose layout of '" + skeleton_.name + "': joint '" + jt.name + "' has " +
                                std::to_string(jt.composition.size()) + " rotation channels, expected at most 3");
        std::vector<int> axes;
        for (int c : jt.composition) {
          slot.rotation_channels.push_back(c);
          axes.push_back(channel_axis(jt.channels[static_cast<size_t>(c)]));
        }
        slot.codec.emplace(options_.parameterization, axes);
        slot.rotation_begin = full_size();
        for (int k = 0; k < slot.codec->size(); ++k) {
          PoseEntry e;
          e.joint = j;
          e.kind = EntryKind::Rotation;
          e.component = k;
          const int angle = slot.codec->angle_of(k);
          if (options_.parameterization == Parameterization::Euler) {
            const int c = slot.rotation_channels[static_cast<size_t>(angle)];
            e.name = joint_channel_name(jt, c);
            e.dof = jt.first_dof + c;
          } else if (options_.parameterization == Parameterization::CosSin) {
            e.name = joint_channel_name(jt, slot.rotation_channels[static_cast<size_t>(angle)]) + (k % 2 ? ".sin" : ".cos");
          } else {
            e.name = jt.name + "." + std::string(slot.codec->suffix(k));
          }
          entries_.push_back(std::move(e));
        }
      }
      for (int c = 0; c < jt.num_dofs(); ++c) {
        if (is_rotation(jt.channels[static_cast<size_t>(c)])) continue;
        slot.translations.emplace_back(full_size(), c);
        entries_.push_back({joint_channel_name(jt, c), j, EntryKind::Translation, c, jt.first_dof + c});
      }
      slot_of_joint_[static_cast<size_t>(j)] = static_cast<int>(slots_.size());
      slots_.push_back(std::move(slot));
    }
  }
  dropped_.assign(entries_.size(), 0);
  fixed_.assign(entries_.size(), 0.0);
  rebuild_reduced_index();
}

void PoseLayout::rebuild_reduced_index() {
  kept_.clear();
  full_to_reduced_.assign(entries_.size(), -1);
  for (size_t f = 0; f < entries_.size(); ++f) {
    if (dropped_[f]) continue;
    full_to_reduced_[f] = static_cast<int>(kept_.size());
    kept_.push_back(static_cast<int>(f));
  }
}

std::vector<std::string> PoseLayout::names() const {
  std::vector<std::string> out;
  out.reserve(kept_.size());
  for (int f : kept_) out.push_back(entries_[static_cast<size_t>(f)].name);
  return out;
}

int PoseLayout::find_full(std::string_view name) const noexcept {
  for (size_t f = 0; f < entries_.size(); ++f)
    if (entries_[f].name == name) return static_cast<int>(f);
  return -1;
}

int PoseLayout::find(std::string_view name) const noexcept {
  const int f = find_full(name);
  return f < 0 ? -1 : full_to_reduced_[static_cast<size_t>(f)];
}

std::optional<double> PoseLayout::dropped_value(int full_index) const {
  if (full_index < 0 || full_index >= full_size())
    throw InvalidArgument("pose layout: full index " + std::to_string(full_index) + " out of range 0.." + std::to_string(full_size() - 1));
  if (!dropped_[static_cast<size_t>(full_index)]) return std::nullopt;
  return fixed_[static_cast<size_t>(full_index)];
}

const JointRotationCodec* PoseLayout::codec(int joint) const {
  if (joint < 0 || joint >= skeleton_.num_joints()) return nullptr;
  const int s = slot_of_joint_[static_cast<size_t>(joint)];
  if (s < 0 || !slots_[static_cast<size_t>(s)].codec) return nullptr;
  return &*slots_[static_cast<size_t>(s)].codec;
}

// ---- dropping -------------------------------------------------------------------------------

std::vector<int> PoseLayout::find_constant_entries(const Eigen::MatrixXd& training, double tolerance) const {
  if (training.cols() != full_size())
    throw InvalidArgument("pose layout of '" + skeleton_.name + "': training matrix has " + std::to_string(training.cols()) +
                          " columns, expected the full pose size " + std::to_string(full_size()));
  if (training.rows() == 0) throw InvalidArgument("pose layout of '" + skeleton_.name + "': empty training matrix");
  if (!(tolerance >= 0)) throw InvalidArgument("pose layout: constant tolerance must be >= 0, found " + std::to_string(tolerance));
  std::vector<int> out;
  for (Eigen::Index f = 0; f < training.cols(); ++f)
    if (training.col(f).maxCoeff() - training.col(f).minCoeff() <= tolerance) out.push_back(static_cast<int>(f));
  return out;
}

void PoseLayout::drop(int full_index, double value) {
  if (full_index < 0 || full_index >= full_size())
    throw InvalidArgument("pose layout: full index " + std::to_string(full_index) + " out of range 0.." + std::to_string(full_size() - 1));
  if (!std::isfinite(value)) throw InvalidArgument("pose layout: dropped entry '" + entries_[static_cast<size_t>(full_index)].name + "' needs a finite value");
  dropped_[static_cast<size_t>(full_index)] = 1;
  fixed_[static_cast<size_t>(full_index)] = value;
  mean_.resize(0);
  rebuild_reduced_index();
}

void PoseLayout::drop(std::string_view name, double value) {
  const int f = find_full(name);
  if (f < 0) throw InvalidArgument("pose layout of '" + skeleton_.name + "' has no entry named '" + std::string(name) + "'");
  drop(f, value);
}

void PoseLayout::restore(std::string_view name) {
  const int f = find_full(name);
  if (f < 0) throw InvalidArgument("pose layout of '" + skeleton_.name + "' has no entry named '" + std::string(name) + "'");
  dropped_[static_cast<size_t>(f)] = 0;
  mean_.resize(0);
  rebuild_reduced_index();
}

int PoseLayout::drop_constant_entries(const Eigen::MatrixXd& training, double tolerance) {
  int count = 0;
  for (int f : find_constant_entries(training, tolerance)) {
    if (dropped_[static_cast<size_t>(f)]) continue;
    dropped_[static_cast<size_t>(f)] = 1;
    fixed_[static_cast<size_t>(f)] = training.col(f).mean();
    ++count;
  }
  mean_.resize(0);
  rebuild_reduced_index();
  return count;
}

void PoseLayout::fit(const Eigen::MatrixXd& training, double tolerance) {
  drop_constant_entries(training, tolerance);
  set_mean(reduce_rows(training).colwise().mean().transpose());
}

Eigen::VectorXd PoseLayout::reduce(const Eigen::VectorXd& full) const {
  if (full.size() != full_size())
    throw InvalidArgument("pose layout: full pose vector has " + std::to_string(full.size()) + " entries, expected " + std::to_string(full_size()));
  Eigen::VectorXd out(size());
  for (int r = 0; r < size(); ++r) out[r] = full[kept_[static_cast<size_t>(r)]];
  return out;
}

Eigen::VectorXd PoseLayout::expand(const Eigen::VectorXd& reduced) const {
  if (reduced.size() != size())
    throw InvalidArgument("pose layout: pose vector has " + std::to_string(reduced.size()) + " entries, expected " + std::to_string(size()));
  Eigen::VectorXd out(full_size());
  for (int f = 0; f < full_size(); ++f) out[f] = full_value(reduced, f);
  return out;
}

Eigen::MatrixXd PoseLayout::reduce_rows(const Eigen::MatrixXd& full_rows) const {
  if (full_rows.cols() != full_size())
    throw InvalidArgument("pose layout: matrix has " + std::to_string(full_rows.cols()) + " columns, expected the full pose size " +
                          std::to_string(full_size()));
  Eigen::MatrixXd out(full_rows.rows(), size());
  for (int r = 0; r < size(); ++r) out.col(r) = full_rows.col(kept_[static_cast<size_t>(r)]);
  return out;
}

void PoseLayout::set_mean(const Eigen::VectorXd& reduced_mean) {
  if (reduced_mean.size() != size())
    throw InvalidArgument("pose layout: mean has " + std::to_string(reduced_mean.size()) + " entries, expected " + std::to_string(size()));
  if (!reduced_mean.allFinite()) throw InvalidArgument("pose layout: non-finite mean");
  mean_ = reduced_mean;
}

// ---- encoding -------------------------------------------------------------------------------

void PoseLayout::check_dofs(Eigen::Index n, const char* what) const {
  if (n != skeleton_.num_dofs())
    throw InvalidArgument("pose layout of '" + skeleton_.name + "': " + what + " has " + std::to_string(n) +
                          " DOF values, expected " + std::to_string(skeleton_.num_dofs()));
}

void PoseLayout::encode_positions(const Eigen::VectorXd& dofs, Eigen::VectorXd* full) const {
  const Kinematics fk(skeleton_);
  FkWorkspace ws;
  Eigen::Matrix3Xd p;
  fk.positions(dofs, fk.all_joints(), &ws, &p);
  const Eigen::Matrix3d h = options_.heading_frame ? heading_R_world(ws.world_R_joint[0], options_.up)
                                                   : Eigen::Matrix3d(Eigen::Matrix3d::Identity());
  for (size_t b = 0; b < position_joints_.size(); ++b) {
    const int j = position_joints_[b];
    const Eigen::Vector3d v = options_.include_root ? Eigen::Vector3d(p.col(j)) : Eigen::Vector3d(h * (p.col(j) - p.col(0)));
    full->segment<3>(static_cast<Eigen::Index>(3 * b)) = v;
  }
}

Eigen::VectorXd PoseLayout::encode_full(const Eigen::VectorXd& dofs, const Eigen::VectorXd* previous_full) const {
  check_dofs(dofs.size(), "the DOF vector");
  if (previous_full && previous_full->size() != full_size())
    throw InvalidArgument("pose layout: previous full pose vector has " + std::to_string(previous_full->size()) +
                          " entries, expected " + std::to_string(full_size()));
  Eigen::VectorXd full(full_size());
  if (options_.parameterization == Parameterization::Positions) {
    encode_positions(dofs, &full);
    return full;
  }
  for (const JointSlots& slot : slots_) {
    const Joint& jt = skeleton_.joint(slot.joint);
    if (slot.codec) {
      std::array<double, 3> angles{};
      const size_t na = slot.rotation_channels.size();
      for (size_t k = 0; k < na; ++k) angles[k] = dofs[jt.first_dof + slot.rotation_channels[k]];
      const auto m = static_cast<size_t>(slot.codec->size());
      const std::span<double> out(full.data() + slot.rotation_begin, m);
      std::span<const double> prev;
      if (previous_full) prev = std::span<const double>(previous_full->data() + slot.rotation_begin, m);
      slot.codec->encode(std::span<const double>(angles.data(), na), out, prev);
    }
    for (const auto& [f, c] : slot.translations) full[f] = dofs[jt.first_dof + c];
  }
  return full;
}

Eigen::MatrixXd PoseLayout::encode_full(const Motion& motion) const {
  if (const std::string diff = structure_difference(skeleton_, motion.skeleton); !diff.empty())
    throw InvalidArgument("pose layout of '" + skeleton_.name + "' cannot encode motion '" + motion.source +
                          "': its skeleton differs (" + diff + ")");
  Eigen::MatrixXd out(motion.num_frames(), full_size());
  Eigen::VectorXd prev;
  for (int t = 0; t < motion.num_frames(); ++t) {
    const Eigen::VectorXd full = encode_full(motion.frame(t), t > 0 ? &prev : nullptr);
    out.row(t) = full.transpose();
    prev = full;
  }
  return out;
}

Eigen::MatrixXd PoseLayout::encode(const Motion& motion) const { return reduce_rows(encode_full(motion)); }

Eigen::VectorXd PoseLayout::encode(const Eigen::VectorXd& dofs, const Eigen::VectorXd* previous_reduced) const {
  if (!previous_reduced) return reduce(encode_full(dofs));
  const Eigen::VectorXd prev = expand(*previous_reduced);
  return reduce(encode_full(dofs, &prev));
}

// ---- decoding -------------------------------------------------------------------------------

Eigen::VectorXd PoseLayout::decode(const Eigen::VectorXd& reduced, const Eigen::VectorXd& template_dofs) const {
  if (options_.parameterization == Parameterization::Positions)
    throw InvalidArgument("pose layout of '" + skeleton_.name + "': " + positions_not_decodable_reason());
  if (reduced.size() != size())
    throw InvalidArgument("pose layout: pose vector has " + std::to_string(reduced.size()) + " entries, expected " + std::to_string(size()));
  check_dofs(template_dofs.size(), "the template");
  Eigen::VectorXd out = template_dofs;
  for (const JointSlots& slot : slots_) {
    const Joint& jt = skeleton_.joint(slot.joint);
    if (slot.codec) {
      std::array<double, 6> params{};
      std::array<double, 3> angles{}, reference{};
      const int m = slot.codec->size();
      const size_t na = slot.rotation_channels.size();
      for (int k = 0; k < m; ++k) params[static_cast<size_t>(k)] = full_value(reduced, slot.rotation_begin + k);
      for (size_t k = 0; k < na; ++k) reference[k] = template_dofs[jt.first_dof + slot.rotation_channels[k]];
      slot.codec->decode(std::span<const double>(params.data(), static_cast<size_t>(m)), std::span<double>(angles.data(), na),
                         std::span<const double>(reference.data(), na));
      for (size_t k = 0; k < na; ++k) out[jt.first_dof + slot.rotation_channels[k]] = angles[k];
    }
    for (const auto& [f, c] : slot.translations) out[jt.first_dof + c] = full_value(reduced, f);
  }
  return out;
}

FrameMatrix PoseLayout::decode_rows(const Eigen::MatrixXd& rows, const Eigen::VectorXd& template_dofs) const {
  FrameMatrix out(rows.rows(), skeleton_.num_dofs());
  Eigen::VectorXd reference = template_dofs;
  for (Eigen::Index t = 0; t < rows.rows(); ++t) {
    reference = decode(rows.row(t).transpose(), reference);
    out.row(t) = reference.transpose();
  }
  return out;
}

void PoseLayout::decode_with_jacobian(const Eigen::VectorXd& reduced, const Eigen::VectorXd& template_dofs,
                                      std::vector<JointState>* states, std::vector<JointGenerator>* generators,
                                      const std::vector<unsigned char>* only) const {
  if (options_.parameterization == Parameterization::Positions)
    throw InvalidArgument("pose layout of '" + skeleton_.name + "': " + positions_not_decodable_reason());
  if (reduced.size() != size())
    throw InvalidArgument("pose layout: pose vector has " + std::to_string(reduced.size()) + " entries, expected " + std::to_string(size()));
  check_dofs(template_dofs.size(), "the template");
  const int n = skeleton_.num_joints();
  states->resize(static_cast<size_t>(n));
  generators->clear();
  if (only && only->size() != static_cast<size_t>(n))
    throw InvalidArgument("pose layout: expected a joint mask of " + std::to_string(n) + " flags, found " + std::to_string(only->size()));
  for (int j = 0; j < n; ++j) {
    if (slot_of_joint_[static_cast<size_t>(j)] >= 0 || (only && !(*only)[static_cast<size_t>(j)])) continue;
    const Joint& jt = skeleton_.joint(j);
    (*states)[static_cast<size_t>(j)].dof_rotation = joint_dof_rotation(jt, template_dofs.data() + jt.first_dof);
    (*states)[static_cast<size_t>(j)].translation = joint_translation(jt, template_dofs.data() + jt.first_dof);
  }
  JointAngularJacobian omega;
  for (const JointSlots& slot : slots_) {
    if (only && !(*only)[static_cast<size_t>(slot.joint)]) continue;
    const Joint& jt = skeleton_.joint(slot.joint);
    JointState& st = (*states)[static_cast<size_t>(slot.joint)];
    st.dof_rotation.setIdentity();
    if (slot.codec) {
      std::array<double, 6> params{};
      std::array<double, 3> reference{};
      const int m = slot.codec->size();
      const size_t na = slot.rotation_channels.size();
      for (int k = 0; k < m; ++k) params[static_cast<size_t>(k)] = full_value(reduced, slot.rotation_begin + k);
      for (size_t k = 0; k < na; ++k) reference[k] = template_dofs[jt.first_dof + slot.rotation_channels[k]];
      // Projected onto what the joint's channels can express, so the states are those of decode().
      st.dof_rotation = slot.codec->projected_rotation(std::span<const double>(params.data(), static_cast<size_t>(m)),
                                                       std::span<const double>(reference.data(), na), &omega);
      for (int k = 0; k < m; ++k) {
        const int r = full_to_reduced_[static_cast<size_t>(slot.rotation_begin + k)];
        if (r >= 0) generators->push_back({slot.joint, r, omega.col(k), Eigen::Vector3d::Zero()});
      }
    }
    st.translation.setZero();
    for (const auto& [f, c] : slot.translations) {
      const int axis = channel_axis(jt.channels[static_cast<size_t>(c)]);
      st.translation[axis] += full_value(reduced, f);
      const int r = full_to_reduced_[static_cast<size_t>(f)];
      if (r >= 0) generators->push_back({slot.joint, r, Eigen::Vector3d::Zero(), Eigen::Vector3d::Unit(axis)});
    }
  }
}

// ---- serialization --------------------------------------------------------------------------

std::string PoseLayout::to_json_string() const {
  json j;
  j["format"] = kFormatName;
  j["version"] = 1;
  j["parameterization"] = std::string(parameterization_name(options_.parameterization));
  j["include_root"] = options_.include_root;
  j["heading_frame"] = options_.heading_frame;
  j["up"] = {options_.up.x(), options_.up.y(), options_.up.z()};
  json joints = json::array(), dofs = json::array();
  for (const Joint& jt : skeleton_.joints()) joints.push_back(jt.name);
  for (int d = 0; d < skeleton_.num_dofs(); ++d) dofs.push_back(skeleton_.dof_name(d));
  j["skeleton"] = {{"name", skeleton_.name}, {"joints", joints}, {"dofs", dofs}};
  json names = json::array();
  for (const PoseEntry& e : entries_) names.push_back(e.name);
  j["entries"] = names;
  json dropped = json::array();
  for (size_t f = 0; f < entries_.size(); ++f)
    if (dropped_[f]) dropped.push_back({{"name", entries_[f].name}, {"value", fixed_[f]}});
  j["dropped"] = dropped;
  if (has_mean()) j["mean"] = std::vector<double>(mean_.data(), mean_.data() + mean_.size());
  else j["mean"] = nullptr;
  return j.dump(1);
}

namespace {

std::string shown(const json& v) { return quoted(v.dump()); }

}  // namespace

PoseLayout PoseLayout::from_json_string(std::string_view text, const Skeleton& skeleton, const std::string& source) {
  auto fail = [&](const std::string& key, const std::string& expected, const std::string& found) -> void {
    throw ParseError(source, line_of_key(text, key), "key '" + key + "': " + expected, found);
  };
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw json_parse_error(text, source, e);
  }
  if (!j.is_object()) throw ParseError(source, 0, "a JSON object holding a pose layout", shown(j));
  auto require = [&](const std::string& key) -> const json& {
    auto it = j.find(key);
    if (it == j.end()) fail(key, "the key to be present", "no such key");
    return *it;
  };
  if (const json& f = require("format"); !f.is_string() || f.get<std::string>() != kFormatName)
    fail("format", std::string("\"") + kFormatName + "\"", shown(f));
  if (const json& v = require("version"); !v.is_number_integer() || v.get<int>() != 1) fail("version", "1", shown(v));

  PoseLayoutOptions options;
  const json& p = require("parameterization");
  if (!p.is_string()) fail("parameterization", "a string", shown(p));
  try {
    options.parameterization = parse_parameterization(p.get<std::string>());
  } catch (const InvalidArgument&) {
    fail("parameterization", "one of euler, quaternion, expmap, cossin, positions", shown(p));
  }
  for (const char* key : {"include_root", "heading_frame"}) {
    const json& b = require(key);
    if (!b.is_boolean()) fail(key, "true or false", shown(b));
  }
  options.include_root = j["include_root"].get<bool>();
  options.heading_frame = j["heading_frame"].get<bool>();
  const json& up = require("up");
  if (!up.is_array() || up.size() != 3 || !up[0].is_number() || !up[1].is_number() || !up[2].is_number())
    fail("up", "an array of 3 numbers", shown(up));
  options.up = Eigen::Vector3d(up[0].get<double>(), up[1].get<double>(), up[2].get<double>());
  if (std::string why; !options.IsValid(&why)) fail("parameterization", "consistent options (" + why + ")", shown(p));

  // The skeleton signature must match the skeleton the caller supplies.
  const json& sk = require("skeleton");
  auto string_list = [&](const json& arr, const std::string& key) {
    if (!arr.is_array()) fail(key, "an array of strings", shown(arr));
    std::vector<std::string> out;
    for (const json& s : arr) {
      if (!s.is_string()) fail(key, "an array of strings", shown(s));
      out.push_back(s.get<std::string>());
    }
    return out;
  };
  if (!sk.is_object() || !sk.contains("joints") || !sk.contains("dofs"))
    fail("skeleton", "an object with 'joints' and 'dofs'", shown(sk));
  const std::vector<std::string> joints = string_list(sk["joints"], "joints");
  const std::vector<std::string> dofs = string_list(sk["dofs"], "dofs");
  if (static_cast<int>(joints.size()) != skeleton.num_joints())
    fail("joints", std::to_string(skeleton.num_joints()) + " joints as in skeleton '" + skeleton.name + "'",
         std::to_string(joints.size()));
  for (int i = 0; i < skeleton.num_joints(); ++i)
    if (joints[static_cast<size_t>(i)] != skeleton.joint(i).name)
      fail("joints", "joint " + std::to_string(i) + " named '" + skeleton.joint(i).name + "'", quoted(joints[static_cast<size_t>(i)]));
  if (static_cast<int>(dofs.size()) != skeleton.num_dofs())
    fail("dofs", std::to_string(skeleton.num_dofs()) + " DOFs as in skeleton '" + skeleton.name + "'", std::to_string(dofs.size()));
  for (int d = 0; d < skeleton.num_dofs(); ++d)
    if (dofs[static_cast<size_t>(d)] != skeleton.dof_name(d))
      fail("dofs", "DOF " + std::to_string(d) + " named '" + skeleton.dof_name(d) + "'", quoted(dofs[static_cast<size_t>(d)]));

  PoseLayout layout(skeleton, options);
  const std::vector<std::string> entries = string_list(require("entries"), "entries");
  if (static_cast<int>(entries.size()) != layout.full_size())
    fail("entries", std::to_string(layout.full_size()) + " entries", std::to_string(entries.size()));
  for (size_t f = 0; f < entries.size(); ++f)
    if (entries[f] != layout.entries_[f].name) fail("entries", "entry " + std::to_string(f) + " named '" + layout.entries_[f].name + "'", quoted(entries[f]));

  const json& dropped = require("dropped");
  if (!dropped.is_array()) fail("dropped", "an array of {name, value} objects", shown(dropped));
  for (const json& d : dropped) {
    if (!d.is_object() || !d.contains("name") || !d["name"].is_string() || !d.contains("value") || !d["value"].is_number())
      fail("dropped", "{\"name\": string, \"value\": number}", shown(d));
    const int f = layout.find_full(d["name"].get<std::string>());
    if (f < 0) fail("dropped", "the name of an entry", shown(d["name"]));
    layout.dropped_[static_cast<size_t>(f)] = 1;
    layout.fixed_[static_cast<size_t>(f)] = d["value"].get<double>();
  }
  layout.rebuild_reduced_index();

  const json& mean = require("mean");
  if (!mean.is_null()) {
    if (!mean.is_array() || static_cast<int>(mean.size()) != layout.size())
      fail("mean", "null or an array of " + std::to_string(layout.size()) + " numbers", shown(mean).substr(0, 60));
    Eigen::VectorXd m(layout.size());
    for (int i = 0; i < layout.size(); ++i) {
      if (!mean[static_cast<size_t>(i)].is_number()) fail("mean", "numbers", shown(mean[static_cast<size_t>(i)]));
      m[i] = mean[static_cast<size_t>(i)].get<double>();
    }
    layout.set_mean(m);
  }
  return layout;
}

PoseLayout PoseLayout::with_skeleton(const Skeleton& skeleton) const {
  std::string difference;
  if (!skeleton.same_structure(skeleton_, &difference))
    throw InvalidArgument("PoseLayout::with_skeleton: skeleton '" + skeleton.name +
                          "' does not have the joints and channels of the layout's skeleton '" + skeleton_.name +
                          "' (" + difference + ")");
  PoseLayout copy = *this;
  copy.skeleton_ = skeleton;
  return copy;
}

}  // namespace priortrack
