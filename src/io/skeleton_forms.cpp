#include "io/skeleton_forms.h"

#include <algorithm>

#include "io/text_scan.h"

namespace priortrack::io_detail {

std::vector<int> asf_dof_order(const Joint& joint) {
  std::vector<int> order(joint.channels.size());
  std::vector<int> rotation_slots;
  for (int c = 0; c < joint.num_dofs(); ++c) {
    order[static_cast<size_t>(c)] = c;
    if (is_rotation(joint.channels[static_cast<size_t>(c)])) rotation_slots.push_back(c);
  }
  // Reversed composition fills the rotation slots in file order.
  const size_t n = std::min(rotation_slots.size(), joint.composition.size());
  for (size_t k = 0; k < n; ++k) order[static_cast<size_t>(rotation_slots[k])] = joint.composition[joint.composition.size() - 1 - k];
  return order;
}

bool composition_is_permutation(const Joint& joint) {
  std::vector<int> rotations;
  for (int c = 0; c < joint.num_dofs(); ++c)
    if (is_rotation(joint.channels[static_cast<size_t>(c)])) rotations.push_back(c);
  std::vector<int> comp = joint.composition;
  std::sort(comp.begin(), comp.end());
  return comp == rotations;
}

bool is_rotation_matrix(const Eigen::Matrix3d& m, double tolerance) {
  if (!m.allFinite()) return false;
  return (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= tolerance &&
         std::abs(m.determinant() - 1.0) <= tolerance;
}

bool is_plain_name(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v' || c == '{' || c == '}' || c == '(' ||
        c == ')')
      return false;
  }
  return true;
}

bool is_asf_bone_name(const std::string& name) {
  if (name.empty() || name[0] == ':' || name[0] == '#') return false;
  for (char c : name)
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') return false;
  if (iequals(name, "begin") || iequals(name, "end") || iequals(name, "root")) return false;
  long long ignored = 0;
  return !parse_int(name, &ignored);
}

}  // namespace priortrack::io_detail
