#include "priortrack/body/skeleton.h"

#include <algorithm>
#include <cctype>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack {

bool is_rotation(Channel c) noexcept {
  return c == Channel::Xrotation || c == Channel::Yrotation || c == Channel::Zrotation;
}

int channel_axis(Channel c) noexcept {
  switch (c) {
    case Channel::Xposition:
    case Channel::Xrotation: return 0;
    case Channel::Yposition:
    case Channel::Yrotation: return 1;
    default: return 2;
  }
}

std::string_view channel_name(Channel c) noexcept {
  switch (c) {
    case Channel::Xposition: return "Xposition";
    case Channel::Yposition: return "Yposition";
    case Channel::Zposition: return "Zposition";
    case Channel::Xrotation: return "Xrotation";
    case Channel::Yrotation: return "Yrotation";
    case Channel::Zrotation: return "Zrotation";
  }
  return "?";
}

bool parse_channel(std::string_view text, Channel* out) noexcept {
  std::string t(text);
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char ch) { return std::tolower(ch); });
  static constexpr std::pair<const char*, Channel> kNames[] = {
      {"xposition", Channel::Xposition}, {"yposition", Channel::Yposition},
      {"zposition", Channel::Zposition}, {"xrotation", Channel::Xrotation},
      {"yrotation", Channel::Yrotation}, {"zrotation", Channel::Zrotation},
      {"tx", Channel::Xposition},        {"ty", Channel::Yposition},
      {"tz", Channel::Zposition},        {"rx", Channel::Xrotation},
      {"ry", Channel::Yrotation},        {"rz", Channel::Zrotation}};
  for (const auto& [name, channel] : kNames) {
    if (t == name) {
      *out = channel;
      return true;
    }
  }
  return false;
}

int Skeleton::add_joint(Joint joint) {
  const int index = num_joints();
  if (index == 0 && joint.parent != -1) throw InvalidArgument("skeleton '" + name + "': the first joint must be the root (parent -1)");
  if (index > 0 && (joint.parent < 0 || joint.parent >= index)) {
    throw InvalidArgument("skeleton '" + name + "': joint '" + joint.name + "' has parent index " +
                          std::to_string(joint.parent) + ", expected 0.." + std::to_string(index - 1));
  }
  if (joint.name.empty()) throw InvalidArgument("skeleton '" + name + "': joint " + std::to_string(index) + " has an empty name");
  if (find(joint.name) >= 0) throw InvalidArgument("skeleton '" + name + "': duplicate joint name '" + joint.name + "'");
  if (joint.limits.empty()) joint.limits.resize(joint.channels.size());
  if (joint.limits.size() != joint.channels.size()) {
    throw InvalidArgument("skeleton '" + name + "': joint '" + joint.name + "' has " + std::to_string(joint.limits.size()) +
                          " limits for " + std::to_string(joint.channels.size()) + " channels");
  }
  if (joint.composition.empty()) {
    for (int c = 0; c < joint.num_dofs(); ++c)
      if (is_rotation(joint.channels[static_cast<size_t>(c)])) joint.composition.push_back(c);
  }
  for (int c : joint.composition) {
    if (c < 0 || c >= joint.num_dofs() || !is_rotation(joint.channels[static_cast<size_t>(c)]))
      throw InvalidArgument("skeleton '" + name + "': joint '" + joint.name + "' has an invalid rotation composition entry");
  }
  if (!joint.offset.allFinite() || !joint.dof_frame.allFinite())
    throw InvalidArgument("skeleton '" + name + "': joint '" + joint.name + "' has a non-finite offset or axis");
  joint.first_dof = num_dofs_;
  num_dofs_ += joint.num_dofs();
  joints_.push_back(std::move(joint));
  return index;
}

int Skeleton::find(std::string_view joint_name) const noexcept {
  for (size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

int Skeleton::require(std::string_view joint_name) const {
  int j = find(joint_name);
  if (j < 0) throw InvalidArgument("skeleton '" + name + "' has no joint named '" + std::string(joint_name) + "'");
  return j;
}

std::vector<int> Skeleton::children(int joint) const {
  std::vector<int> out;
  for (size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].parent == joint) out.push_back(static_cast<int>(i));
  return out;
}

bool Skeleton::is_ancestor(int ancestor, int joint) const noexcept {
  for (int j = joint; j >= 0; j = joints_[static_cast<size_t>(j)].parent)
    if (j == ancestor) return true;
  return false;
}

int Skeleton::lowest_common_ancestor(int a, int b) const noexcept {
  for (int p = a; p >= 0; p = joints_[static_cast<size_t>(p)].parent)
    if (is_ancestor(p, b)) return p;
  return -1;
}

bool Skeleton::same_structure(const Skeleton& other, std::string* difference) const {
  const auto differ = [&](const std::string& why) {
    if (difference) *difference = why;
    return false;
  };
  if (num_joints() != other.num_joints() || num_dofs() != other.num_dofs())
    return differ(std::to_string(num_joints()) + " joints and " + std::to_string(num_dofs()) + " DOFs against " +
                  std::to_string(other.num_joints()) + " joints and " + std::to_string(other.num_dofs()) + " DOFs");
  for (int j = 0; j < num_joints(); ++j) {
    const Joint &a = joint(j), &b = other.joint(j);
    const std::string at = "joint " + std::to_string(j) + " '" + a.name + "'";
    if (a.name != b.name) return differ(at + " is '" + b.name + "' in the other skeleton");
    if (a.parent != b.parent) return differ(at + " has another parent");
    if (a.channels != b.channels) return differ(at + " has other channels");
    if (a.composition != b.composition) return differ(at + " composes its rotation channels in another order");
  }
  return true;
}

bool Skeleton::same_geometry(const Skeleton& other, double tolerance) const {
  if (!same_structure(other)) return false;
  for (int j = 0; j < num_joints(); ++j) {
    const Joint &a = joint(j), &b = other.joint(j);
    // isApprox is relative to the smaller norm, so a zero offset (a root) matches only zero.
    if (!a.offset.isApprox(b.offset, tolerance) || !a.dof_frame.isApprox(b.dof_frame, tolerance)) return false;
  }
  return true;
}

std::pair<int, int> Skeleton::dof_owner(int dof) const {
  if (dof < 0 || dof >= num_dofs_) throw InvalidArgument("DOF index " + std::to_string(dof) + " out of range 0.." + std::to_string(num_dofs_ - 1));
  for (size_t j = 0; j < joints_.size(); ++j) {
    const Joint& jt = joints_[j];
    if (dof >= jt.first_dof && dof < jt.first_dof + jt.num_dofs()) return {static_cast<int>(j), dof - jt.first_dof};
  }
  throw InternalError("DOF table inconsistent");
}

std::string Skeleton::dof_name(int dof) const {
  auto [j, c] = dof_owner(dof);
  const Joint& jt = joints_[static_cast<size_t>(j)];
  return jt.name + "." + std::string(channel_name(jt.channels[static_cast<size_t>(c)]));
}

int Skeleton::find_dof(std::string_view full) const noexcept {
  auto dot = full.rfind('.');
  if (dot == std::string_view::npos) return -1;
  int j = find(full.substr(0, dot));
  Channel ch;
  if (j < 0 || !parse_channel(full.substr(dot + 1), &ch)) return -1;
  const Joint& jt = joints_[static_cast<size_t>(j)];
  for (int c = 0; c < jt.num_dofs(); ++c)
    if (jt.channels[static_cast<size_t>(c)] == ch) return jt.first_dof + c;
  return -1;
}

std::vector<Limit> Skeleton::dof_limits() const {
  std::vector<Limit> out;
  out.reserve(static_cast<size_t>(num_dofs_));
  for (const Joint& j : joints_) out.insert(out.end(), j.limits.begin(), j.limits.end());
  return out;
}

Eigen::Matrix3Xd Skeleton::rest_positions() const {
  Eigen::Matrix3Xd p(3, num_joints());
  std::vector<Eigen::Matrix3d> rot(joints_.size());
  for (size_t j = 0; j < joints_.size(); ++j) {
    const Joint& jt = joints_[j];
    if (jt.parent < 0) {
      p.col(0) = jt.offset;
      rot[j].setIdentity();
    } else {
      const auto parent = static_cast<size_t>(jt.parent);
      p.col(static_cast<Eigen::Index>(j)) = p.col(jt.parent) + rot[parent] * jt.offset;
      rot[j] = rot[parent];
    }
  }
  return p;
}

Eigen::Matrix3d channel_rotation(Channel c, double angle) { return axis_rotation(channel_axis(c), angle); }

Eigen::Matrix3d joint_dof_rotation(const Joint& joint, const double* values) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (int c : joint.composition) r = r * channel_rotation(joint.channels[static_cast<size_t>(c)], values[c]);
  return r;
}

Eigen::Vector3d joint_translation(const Joint& joint, const double* values) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int c = 0; c < joint.num_dofs(); ++c) {
    Channel ch = joint.channels[static_cast<size_t>(c)];
    if (!is_rotation(ch)) t[channel_axis(ch)] += values[c];
  }
  return t;
}

}  // namespace priortrack
