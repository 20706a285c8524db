// priortrack/body/skeleton.h — the articulated body: hierarchy, rest offsets, DOFs, limits.
//
// Thesis ch. 4.1: a pose is the position and orientation of the root plus a set of joint
// angles. One Skeleton represents both ASF and BVH bodies:
//
//   parent_T_joint(q) = Translate(offset + t(q)) * C * R(q) * C^T
//
// where `offset` (mm) is the joint's rest position in its parent's frame, t(q) the values of
// the joint's translation channels (mm, parent frame), C = `dof_frame` the constant rotation
// of the frame in which the joint's rotation channels act (ASF `axis`; identity for BVH), and
//
//   R(q) = R(channel[composition[0]]) * R(channel[composition[1]]) * ...
//
// the product of the elementary rotations of the rotation channels in composition order
// (left to right). BVH lists channels in composition order; ASF `dof rx ry rz` means
// R = Rz * Ry * Rx (the file order reversed). With C included, every joint frame is aligned
// with the world at the rest pose for ASF skeletons, and is the BVH joint frame for BVH.
//
// Joints are stored in topological order (parent index < child index); joint 0 is the root.
// End sites are joints without channels (`is_end_site`). The skeleton-wide DOF vector is the
// concatenation of every joint's channels in joint order and, within a joint, in file order,
// so a frame of a motion file maps to it directly. Units: mm and radians.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace priortrack {

/// One degree of freedom of a joint: a translation along, or a rotation about, a local axis.
enum class Channel : unsigned char { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

bool is_rotation(Channel c) noexcept;
/// 0, 1 or 2 for the X, Y or Z axis.
int channel_axis(Channel c) noexcept;
/// BVH spelling: "Xposition", "Zrotation", ...
std::string_view channel_name(Channel c) noexcept;
/// Parses BVH ("Xrotation") and ASF ("rx", "TX") spellings, case-insensitively; false if unknown.
bool parse_channel(std::string_view text, Channel* out) noexcept;

/// Joint range of one channel in native units (radians for rotations, mm for translations).
struct Limit {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool bounded() const noexcept { return lower > -std::numeric_limits<double>::infinity() || upper < std::numeric_limits<double>::infinity(); }
};

struct Joint {
  std::string name;
  int parent = -1;                                        ///< -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();       ///< rest position in parent frame, mm
  Eigen::Matrix3d dof_frame = Eigen::Matrix3d::Identity();///< C: frame of the rotation channels
  std::vector<Channel> channels;                          ///< in file (frame-value) order
  std::vector<Limit> limits;                              ///< one per channel
  std::vector<int> composition;                           ///< rotation channel indices, left to right
  int first_dof = 0;                                      ///< index of channels[0] in the DOF vector
  bool is_end_site = false;

  int num_dofs() const noexcept { return static_cast<int>(channels.size()); }
};

/// Which file dialect the skeleton came from; writers use it to pick defaults.
enum class SkeletonSource : unsigned char { Unknown, Asf, Bvh };

class Skeleton {
 public:
  Skeleton() = default;

  /// Appends a joint; its parent must already exist (or be -1 for the first joint only).
  /// `first_dof` is assigned here. If `composition` is empty, the rotation channels compose in
  /// file order (BVH convention). Throws InvalidArgument on inconsistent input.
  int add_joint(Joint joint);

  int num_joints() const noexcept { return static_cast<int>(joints_.size()); }
  int num_dofs() const noexcept { return num_dofs_; }
  const Joint& joint(int index) const { return joints_.at(static_cast<size_t>(index)); }
  Joint& mutable_joint(int index) { return joints_.at(static_cast<size_t>(index)); }
  const std::vector<Joint>& joints() const noexcept { return joints_; }

  /// Index of the joint with this exact name, or -1.
  int find(std::string_view name) const noexcept;
  /// Index of the joint with this name, or throws InvalidArgument naming the skeleton.
  int require(std::string_view name) const;
  std::vector<int> children(int joint) const;
  /// True if `ancestor` is `joint` or one of its ancestors.
  bool is_ancestor(int ancestor, int joint) const noexcept;
  /// The deepest joint that is an ancestor of both a and b (a joint is its own ancestor); -1 if none.
  int lowest_common_ancestor(int a, int b) const noexcept;

  /// True when DOF vectors of the two skeletons mean the same thing: the same joints in the same
  /// order, with the same names, parents, channels (in file order) and rotation composition.
  /// Offsets and DOF frames may differ (another subject with the same naming). On false,
  /// `difference` (when given) names the first joint that differs and how.
  bool same_structure(const Skeleton& other, std::string* difference = nullptr) const;
  /// same_structure() and the same rest geometry: every offset (mm) and DOF frame equal within
  /// `tolerance` relative to its norm (Eigen isApprox), so motions need no transfer between them.
  bool same_geometry(const Skeleton& other, double tolerance = 1e-12) const;

  /// DOF index -> (joint, channel index within the joint).
  std::pair<int, int> dof_owner(int dof) const;
  /// "joint.Xrotation" style name of DOF `dof`.
  std::string dof_name(int dof) const;
  /// Index of the DOF named "joint.Channel", or -1.
  int find_dof(std::string_view dof_name) const noexcept;
  /// Limits of every DOF, in DOF order.
  std::vector<Limit> dof_limits() const;

  /// World positions of every joint at the rest pose (all DOFs zero), mm, one column per joint.
  Eigen::Matrix3Xd rest_positions() const;

  std::string name;                          ///< skeleton name (ASF :name, file stem for BVH)
  SkeletonSource source = SkeletonSource::Unknown;
  double source_length_unit_mm = 1.0;        ///< mm per file length unit (ASF :units length, BVH unit)
  bool source_angles_in_degrees = true;

 private:
  std::vector<Joint> joints_;
  int num_dofs_ = 0;
};

/// Elementary rotation about the channel's axis (a rotation channel).
Eigen::Matrix3d channel_rotation(Channel c, double angle);

/// R(q) of the joint: product of the rotation channels in composition order, values taken from
/// `joint_values` (the joint's channel values in file order, radians).
Eigen::Matrix3d joint_dof_rotation(const Joint& joint, const double* joint_values);
/// t(q) of the joint (mm).
Eigen::Vector3d joint_translation(const Joint& joint, const double* joint_values);

}  // namespace priortrack
