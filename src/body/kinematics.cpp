#include "priortrack/body/kinematics.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "priortrack/core/error.h"

namespace priortrack {

namespace {

// m <- m * R_axis(angle), touching only the two columns the elementary rotation mixes.
inline void right_multiply_axis_rotation(Eigen::Matrix3d& m, int axis, double angle) {
  const double s = std::sin(angle), c = std::cos(angle);
  const int i = (axis + 1) % 3, k = (axis + 2) % 3;  // R_axis maps e_i -> c e_i + s e_k
  const Eigen::Vector3d mi = m.col(i), mk = m.col(k);
  m.col(i) = c * mi + s * mk;
  m.col(k) = c * mk - s * mi;
}

}  // namespace

Kinematics::Kinematics(const Skeleton& skeleton) : skeleton_(&skeleton) {
  // A workspace remembers which Kinematics prepared it; an address could be reused by a later
  // object with another skeleton, an id cannot.
  static std::atomic<std::uint64_t> next_id{1};
  id_ = next_id.fetch_add(1, std::memory_order_relaxed);
  const int n = skeleton.num_joints();
  all_joints_.resize(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) all_joints_[static_cast<size_t>(j)] = j;
  ancestor_or_self_.assign(static_cast<size_t>(n) * static_cast<size_t>(n), 0);
  for (int j = 0; j < n; ++j)
    for (int a = j; a >= 0; a = skeleton.joint(a).parent)
      ancestor_or_self_[static_cast<size_t>(a) * static_cast<size_t>(n) + static_cast<size_t>(j)] = 1;

  dof_joint_.resize(static_cast<size_t>(skeleton.num_dofs()));
  dof_is_rotation_.resize(static_cast<size_t>(skeleton.num_dofs()));
  identity_dof_frame_.resize(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const Joint& jt = skeleton.joint(j);
    identity_dof_frame_[static_cast<size_t>(j)] = jt.dof_frame == Eigen::Matrix3d::Identity() ? 1 : 0;
    for (int c = 0; c < jt.num_dofs(); ++c) {
      dof_joint_[static_cast<size_t>(jt.first_dof + c)] = j;
      dof_is_rotation_[static_cast<size_t>(jt.first_dof + c)] = is_rotation(jt.channels[static_cast<size_t>(c)]) ? 1 : 0;
    }
  }
  // A rotation channel of joint a moves joint i when a is a strict ancestor of i (K.4 is zero
  // for i = a); a translation channel of a moves a and everything below it.
  affecting_dofs_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < skeleton.num_dofs(); ++d) {
      const int a = dof_joint_[static_cast<size_t>(d)];
      if (!is_ancestor_or_self(a, i)) continue;
      if (dof_is_rotation_[static_cast<size_t>(d)] && a == i) continue;
      affecting_dofs_[static_cast<size_t>(i)].push_back(d);
    }
  }
}

void Kinematics::check_dofs(Eigen::Index size) const {
  if (size != skeleton_->num_dofs())
    throw InvalidArgument("forward kinematics of '" + skeleton_->name + "': got " + std::to_string(size) +
                          " DOF values, expected " + std::to_string(skeleton_->num_dofs()));
}

void Kinematics::forward(const Eigen::Ref<const Eigen::VectorXd>& dofs,
                         std::vector<Eigen::Isometry3d>* world_T_joint) const {
  const Skeleton& s = *skeleton_;
  check_dofs(dofs.size());
  world_T_joint->resize(static_cast<size_t>(s.num_joints()));
  for (int j = 0; j < s.num_joints(); ++j) {
    const Joint& jt = s.joint(j);
    const double* q = dofs.data() + jt.first_dof;
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.translation() = jt.offset + joint_translation(jt, q);
    local.linear() = jt.dof_frame * joint_dof_rotation(jt, q) * jt.dof_frame.transpose();
    (*world_T_joint)[static_cast<size_t>(j)] =
        jt.parent < 0 ? local : (*world_T_joint)[static_cast<size_t>(jt.parent)] * local;
  }
}

Eigen::Matrix3Xd Kinematics::positions(const Eigen::Ref<const Eigen::VectorXd>& dofs) const {
  std::vector<Eigen::Isometry3d> t;
  forward(dofs, &t);
  Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(t.size()));
  for (size_t j = 0; j < t.size(); ++j) p.col(static_cast<Eigen::Index>(j)) = t[j].translation();
  return p;
}

const std::vector<int>& Kinematics::prepare(std::span<const int> joints, FkWorkspace* ws) const {
  ensure(ws != nullptr, "Kinematics: null FkWorkspace");
  const int n = num_joints();
  if (ws->cache_valid && ws->cached_for == id_ && ws->cached_targets.size() == joints.size() &&
      std::equal(joints.begin(), joints.end(), ws->cached_targets.begin()))
    return ws->evaluated;

  for (int j : joints)
    if (j < 0 || j >= n)
      throw InvalidArgument("forward kinematics of '" + skeleton_->name + "': joint index " + std::to_string(j) +
                            " out of range 0.." + std::to_string(n - 1));
  ws->world_R_joint.resize(static_cast<size_t>(n));
  ws->world_p_joint.resize(static_cast<size_t>(n));
  ws->world_R_dof.resize(static_cast<size_t>(n));
  ws->dof_axis_world.resize(static_cast<size_t>(num_dofs()));
  // Evaluated set: the targets and their ancestors, in joint (= topological) order.
  std::vector<unsigned char> needed(static_cast<size_t>(n), 0);
  for (int j : joints)
    for (int a = j; a >= 0 && !needed[static_cast<size_t>(a)]; a = skeleton_->joint(a).parent)
      needed[static_cast<size_t>(a)] = 1;
  ws->evaluated.clear();
  for (int j = 0; j < n; ++j)
    if (needed[static_cast<size_t>(j)]) ws->evaluated.push_back(j);
  ws->cached_targets.assign(joints.begin(), joints.end());
  ws->cached_for = id_;
  ws->cache_valid = true;
  return ws->evaluated;
}

void Kinematics::positions(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::span<const int> joints,
                           FkWorkspace* ws, Eigen::Matrix3Xd* out) const {
  positions_and_jacobian(dofs, joints, ws, out, nullptr);
}

void Kinematics::positions_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::span<const int> joints,
                                        FkWorkspace* ws, Eigen::Matrix3Xd* positions, Eigen::MatrixXd* J) const {
  check_dofs(dofs.size());
  const std::vector<int>& chain = prepare(joints, ws);
  const Skeleton& s = *skeleton_;
  const double* q_all = dofs.data();
  for (int j : chain) {
    const Joint& jt = s.joint(j);
    const double* q = q_all + jt.first_dof;
    const auto ju = static_cast<size_t>(j);
    Eigen::Vector3d t = jt.offset;
    const Eigen::Matrix3d parent_R =
        jt.parent < 0 ? Eigen::Matrix3d::Identity() : ws->world_R_joint[static_cast<size_t>(jt.parent)];
    const Eigen::Vector3d parent_p =
        jt.parent < 0 ? Eigen::Vector3d::Zero() : ws->world_p_joint[static_cast<size_t>(jt.parent)];
    for (int c = 0; c < jt.num_dofs(); ++c) {
      const Channel ch = jt.channels[static_cast<size_t>(c)];
      if (is_rotation(ch)) continue;
      t[channel_axis(ch)] += q[c];
      ws->dof_axis_world[static_cast<size_t>(jt.first_dof + c)] = parent_R.col(channel_axis(ch));
    }
    ws->world_p_joint[ju] = parent_p + parent_R * t;
    const bool identity_c = identity_dof_frame_[ju] != 0;
    Eigen::Matrix3d m = identity_c ? parent_R : Eigen::Matrix3d(parent_R * jt.dof_frame);
    ws->world_R_dof[ju] = m;
    // Walk the composition: before channel b is applied, m = A_j R_a, whose column axis(b) is
    // the world axis of channel b (header, paragraph on Euler channels).
    for (int c : jt.composition) {
      const int axis = channel_axis(jt.channels[static_cast<size_t>(c)]);
      ws->dof_axis_world[static_cast<size_t>(jt.first_dof + c)] = m.col(axis);
      right_multiply_axis_rotation(m, axis, q[c]);
    }
    ws->world_R_joint[ju] = identity_c ? m : Eigen::Matrix3d(m * jt.dof_frame.transpose());
  }

  const auto k = static_cast<Eigen::Index>(joints.size());
  if (positions) {
    positions->resize(3, k);
    for (Eigen::Index i = 0; i < k; ++i) positions->col(i) = ws->world_p_joint[static_cast<size_t>(joints[static_cast<size_t>(i)])];
  }
  if (!J) return;
  J->setZero(3 * k, s.num_dofs());
  for (Eigen::Index i = 0; i < k; ++i) {
    const int target = joints[static_cast<size_t>(i)];
    const Eigen::Vector3d& p = ws->world_p_joint[static_cast<size_t>(target)];
    for (int d : affecting_dofs_[static_cast<size_t>(target)]) {
      const Eigen::Vector3d& axis = ws->dof_axis_world[static_cast<size_t>(d)];
      if (dof_is_rotation_[static_cast<size_t>(d)]) {
        const Eigen::Vector3d& pivot = ws->world_p_joint[static_cast<size_t>(dof_joint_[static_cast<size_t>(d)])];
        J->block<3, 1>(3 * i, d) = axis.cross(p - pivot);
      } else {
        J->block<3, 1>(3 * i, d) = axis;
      }
    }
  }
}

void Kinematics::forward(std::span<const JointState> states, std::span<const int> joints, FkWorkspace* ws) const {
  if (static_cast<int>(states.size()) != num_joints())
    throw InvalidArgument("forward kinematics of '" + skeleton_->name + "': got " + std::to_string(states.size()) +
                          " joint states, expected one per joint (" + std::to_string(num_joints()) + ")");
  const std::vector<int>& chain = prepare(joints, ws);
  const Skeleton& s = *skeleton_;
  for (int j : chain) {
    const Joint& jt = s.joint(j);
    const auto ju = static_cast<size_t>(j);
    const JointState& st = states[ju];
    if (jt.parent < 0) {
      ws->world_p_joint[ju] = jt.offset + st.translation;
      ws->world_R_dof[ju] = jt.dof_frame;
    } else {
      const auto pu = static_cast<size_t>(jt.parent);
      ws->world_p_joint[ju] = ws->world_p_joint[pu] + ws->world_R_joint[pu] * (jt.offset + st.translation);
      ws->world_R_dof[ju] = identity_dof_frame_[ju] ? ws->world_R_joint[pu] : Eigen::Matrix3d(ws->world_R_joint[pu] * jt.dof_frame);
    }
    ws->world_R_joint[ju] = identity_dof_frame_[ju] ? Eigen::Matrix3d(ws->world_R_dof[ju] * st.dof_rotation)
                                                    : Eigen::Matrix3d(ws->world_R_dof[ju] * st.dof_rotation * jt.dof_frame.transpose());
  }
}

void Kinematics::positions_and_jacobian(std::span<const JointState> states, std::span<const JointGenerator> generators,
                                        int num_params, std::span<const int> joints, FkWorkspace* ws,
                                        Eigen::Matrix3Xd* positions, Eigen::MatrixXd* J) const {
  forward(states, joints, ws);
  const auto k = static_cast<Eigen::Index>(joints.size());
  if (positions) {
    positions->resize(3, k);
    for (Eigen::Index i = 0; i < k; ++i) positions->col(i) = ws->world_p_joint[static_cast<size_t>(joints[static_cast<size_t>(i)])];
  }
  if (!J) return;
  if (num_params < 0) throw InvalidArgument("forward kinematics: negative parameter count");
  J->setZero(3 * k, num_params);
  const Skeleton& s = *skeleton_;
  for (const JointGenerator& g : generators) {
    if (g.joint < 0 || g.joint >= num_joints() || g.param < 0 || g.param >= num_params)
      throw InvalidArgument("forward kinematics of '" + s.name + "': generator for joint " + std::to_string(g.joint) +
                            ", parameter " + std::to_string(g.param) + " out of range (" + std::to_string(num_joints()) +
                            " joints, " + std::to_string(num_params) + " parameters)");
    const auto ju = static_cast<size_t>(g.joint);
    bool have_world = false;
    Eigen::Vector3d world_omega, world_velocity;
    for (Eigen::Index i = 0; i < k; ++i) {
      const int target = joints[static_cast<size_t>(i)];
      if (!is_ancestor_or_self(g.joint, target)) continue;
      if (!have_world) {  // the generator's joint is evaluated: it is an ancestor of a target
        world_omega = ws->world_R_dof[ju] * g.omega;
        const int parent = s.joint(g.joint).parent;
        world_velocity = parent < 0 ? g.velocity : Eigen::Vector3d(ws->world_R_joint[static_cast<size_t>(parent)] * g.velocity);
        have_world = true;
      }
      J->block<3, 1>(3 * i, g.param) +=
          world_omega.cross(ws->world_p_joint[static_cast<size_t>(target)] - ws->world_p_joint[ju]) + world_velocity;
    }
  }
}

void Kinematics::states_from_dofs(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::vector<JointState>* states) const {
  check_dofs(dofs.size());
  const Skeleton& s = *skeleton_;
  states->resize(static_cast<size_t>(s.num_joints()));
  for (int j = 0; j < s.num_joints(); ++j) {
    const Joint& jt = s.joint(j);
    JointState& st = (*states)[static_cast<size_t>(j)];
    st.dof_rotation = joint_dof_rotation(jt, dofs.data() + jt.first_dof);
    st.translation = joint_translation(jt, dofs.data() + jt.first_dof);
  }
}

}  // namespace priortrack
