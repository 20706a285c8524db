#include "priortrack/body/kinematics.h"

#include "priortrack/core/error.h"

namespace priortrack {

Kinematics::Kinematics(const Skeleton& skeleton) : skeleton_(&skeleton) {}

void Kinematics::forward(const Eigen::Ref<const Eigen::VectorXd>& dofs,
                         std::vector<Eigen::Isometry3d>* world_T_joint) const {
  const Skeleton& s = *skeleton_;
  if (dofs.size() != s.num_dofs())
    throw InvalidArgument("forward kinematics of '" + s.name + "': got " + std::to_string(dofs.size()) +
                          " DOF values, expected " + std::to_string(s.num_dofs()));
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

}  // namespace priortrack
