// priortrack/body/kinematics.h — forward kinematics of a Skeleton and its exact Jacobians.
//
// Forward kinematics (thesis ch. 4.1; convention of body/skeleton.h), for joint j with parent
// p (for the root: world_R_parent = I, world_p_parent = 0):
//
//   world_p_j = world_p_p + world_R_p * (offset_j + t_j)                               (K.1)
//   world_R_j = world_R_p * C_j * R_j * C_j^T                                           (K.2)
//
// with t_j the joint's translation channel values (mm, parent frame), C_j its `dof_frame` and
// R_j = R(q) the product of its elementary rotations in composition order. Positions in mm.
//
// Jacobians (thesis ch. 4.2.1, eq. 4.9 chains them to any parameterisation). Perturb R_j on
// the left in its DOF frame, R_j -> (I + [w]x) R_j, w in rad. By (K.2) the whole subtree below
// j then turns about the world axis
//
//   world_w = A_j w,      A_j = world_R_p * C_j          ("world_R_dof" of joint j)     (K.3)
//
// pivoting on world_p_j, and every joint i in j's subtree moves by
//
//   d world_p_i = (A_j w) x (world_p_i - world_p_j)                                     (K.4)
//
// (zero for i = j: a joint's own rotation does not move it). A change dt of j's translation
// channels moves its whole subtree, j included, by world_R_p * dt.
//
// For an Euler channel b of joint j (R_j = R_a(q_a) R_b(q_b) R_c(q_c) in composition order),
// dR_j/dq_b = R_a [e_b]x R_b R_c = [R_a e_b]x R_j, i.e. w = R_a e_b: the channel's axis after
// the channels composed before it. So the DOF Jacobian column of q_b for target i is
// (A_j R_a e_b) x (p_i - p_j), computed here for every DOF in one pass over the chain.
//
// The generalised entry point takes R_j directly (JointState) plus JointGenerators that say
// how each caller parameter moves each joint (w per unit parameter in the DOF frame, and a
// translation rate): a pose vector in any parameterisation (motion/parameterization.h,
// motion/pose_layout.h) chains to d world_p / d parameter without ever forming Euler angles.
//
// Speed: a FkWorkspace holds every buffer, so repeated calls with the same joint subset do not
// allocate; only the target joints and their ancestors are evaluated, and each Jacobian column
// costs one cross product per affected target. bench/bench_kinematics.cpp measures it.
//
// Example:
//   Kinematics fk(skeleton);
//   FkWorkspace ws;
//   const std::vector<int> joints = {skeleton.require("ltibia"), skeleton.require("head")};
//   Eigen::Matrix3Xd p;   // 3 x 2, mm
//   Eigen::MatrixXd J;    // 6 x num_dofs: rows 3i..3i+2 are d p_i / d dofs
//   fk.positions_and_jacobian(dofs, joints, &ws, &p, &J);
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "priortrack/body/skeleton.h"

namespace priortrack {

/// Input of the generalised FK: one joint's rotation and translation channel values.
struct JointState {
  Eigen::Matrix3d dof_rotation = Eigen::Matrix3d::Identity();  ///< R_j of (K.2), in the DOF frame
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();       ///< t_j of (K.1), mm, parent frame
};

/// How one scalar caller parameter moves one joint, per unit of the parameter:
///   d R_j = [omega]x R_j        (omega in joint j's DOF frame, rad per unit)
///   d t_j = velocity            (mm per unit, parent frame)
/// A parameter may have generators on several joints; their effects add up.
struct JointGenerator {
  int joint = 0;
  int param = 0;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

/// Reusable buffers for Kinematics. After a call, the frames of the evaluated joints (the
/// targets and all their ancestors; `evaluated` lists them in topological order) are valid and
/// may be read, e.g. to chain (K.4) by hand. Other entries hold stale values.
struct FkWorkspace {
  std::vector<Eigen::Matrix3d> world_R_joint;  ///< world_R_j of (K.2)
  std::vector<Eigen::Vector3d> world_p_joint;  ///< world_p_j of (K.1), mm
  std::vector<Eigen::Matrix3d> world_R_dof;    ///< A_j of (K.3): DOF-frame angular velocity -> world
  /// DOF-vector path only: per skeleton DOF, the world axis of a rotation channel (unit, rad^-1
  /// per rad) or the world direction of a translation channel (unit).
  std::vector<Eigen::Vector3d> dof_axis_world;
  std::vector<int> evaluated;  ///< joints evaluated by the last call, parents before children

  // Cache of the last joint subset (so that the same subset costs no set-up).
  std::vector<int> cached_targets;
  bool cache_valid = false;
  std::uint64_t cached_for = 0;  ///< id of the Kinematics that filled the cache
};

class Kinematics {
 public:
  /// Keeps a pointer to `skeleton`, which must outlive this object; precomputes ancestor tables.
  explicit Kinematics(const Skeleton& skeleton);

  const Skeleton& skeleton() const noexcept { return *skeleton_; }
  int num_joints() const noexcept { return skeleton_->num_joints(); }
  int num_dofs() const noexcept { return skeleton_->num_dofs(); }
  /// 0, 1, ..., num_joints() - 1: pass as `joints` to evaluate every joint.
  std::span<const int> all_joints() const noexcept { return all_joints_; }

  /// World transforms of every joint (and end site) for the DOF vector `dofs`.
  void forward(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::vector<Eigen::Isometry3d>* world_T_joint) const;

  /// World positions (mm), one column per joint.
  Eigen::Matrix3Xd positions(const Eigen::Ref<const Eigen::VectorXd>& dofs) const;

  // ---- DOF-vector path: dofs in the skeleton's DOF order (radians, mm) ----------------------

  /// World positions of `joints` (3 x k, mm). Frames of evaluated joints are left in `ws`.
  void positions(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::span<const int> joints, FkWorkspace* ws,
                 Eigen::Matrix3Xd* positions) const;

  /// As positions(), plus (when J is not null) the exact Jacobian J (3k x num_dofs): rows
  /// 3i..3i+2 hold d world_p_{joints[i]} / d dofs, in mm/rad for rotation channels and mm/mm
  /// for translation channels (root ones included). DOFs not above a target give zeros.
  /// `positions` may be null too. Throws InvalidArgument on a wrong DOF count or joint index.
  void positions_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::span<const int> joints,
                              FkWorkspace* ws, Eigen::Matrix3Xd* positions, Eigen::MatrixXd* J) const;

  // ---- generalised path: per-joint rotations given directly -------------------------------

  /// Evaluates (K.1)-(K.3) for `joints` and their ancestors from `states` (one per joint of the
  /// skeleton, in joint order; rotations must be orthonormal). Results are left in `ws`.
  void forward(std::span<const JointState> states, std::span<const int> joints, FkWorkspace* ws) const;

  /// forward(states, ...) plus positions (3 x k) and, when J is not null, J (3k x num_params)
  /// by (K.4): column `param` of target i sums, over the generators g of that parameter whose
  /// joint j is i or an ancestor of i, (A_j g.omega) x (p_i - p_j) + world_R_parent(j) g.velocity.
  void positions_and_jacobian(std::span<const JointState> states, std::span<const JointGenerator> generators,
                              int num_params, std::span<const int> joints, FkWorkspace* ws,
                              Eigen::Matrix3Xd* positions, Eigen::MatrixXd* J) const;

  /// JointStates of a DOF vector (R_j = R(q), t_j = t(q) of every joint), so that both paths
  /// can be mixed; `states` is resized to num_joints().
  void states_from_dofs(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::vector<JointState>* states) const;

  /// True if `ancestor` is `joint` or above it (table lookup).
  bool is_ancestor_or_self(int ancestor, int joint) const noexcept {
    return ancestor_or_self_[static_cast<size_t>(ancestor) * static_cast<size_t>(num_joints()) +
                             static_cast<size_t>(joint)] != 0;
  }

 private:
  const std::vector<int>& prepare(std::span<const int> joints, FkWorkspace* ws) const;
  void check_dofs(Eigen::Index size) const;

  const Skeleton* skeleton_;
  std::uint64_t id_;  ///< unique per constructed object, keys FkWorkspace caches
  std::vector<int> all_joints_;
  std::vector<unsigned char> ancestor_or_self_;   ///< num_joints^2, [ancestor * n + joint]
  std::vector<std::vector<int>> affecting_dofs_;  ///< per joint: DOFs that move it
  std::vector<int> dof_joint_;                    ///< per DOF: owning joint
  std::vector<unsigned char> dof_is_rotation_;    ///< per DOF
  std::vector<unsigned char> identity_dof_frame_; ///< per joint: C == I exactly (BVH), skips products
};

}  // namespace priortrack
