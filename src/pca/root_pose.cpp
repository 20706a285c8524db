#include "pca/root_pose.h"

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack::pca::detail {

void require_free_root(const Skeleton& skeleton, const char* who) {
  if (skeleton.num_joints() == 0) throw InvalidArgument(std::string(who) + ": the skeleton has no joints");
  const Joint& r = skeleton.joint(0);
  int t = 0, rot = 0;
  for (Channel c : r.channels) (is_rotation(c) ? rot : t)++;
  if (t != 3 || rot != 3)
    throw InvalidArgument(std::string(who) + ": skeleton '" + skeleton.name + "': expected a root '" + r.name +
                          "' with 3 translation and 3 rotation channels (the global pose g), found " + std::to_string(t) +
                          " and " + std::to_string(rot));
}

void root_of_dofs(const Skeleton& skeleton, const Eigen::VectorXd& dofs, Eigen::Matrix3d* world_R_root,
                  Eigen::Vector3d* world_p_root) {
  const Joint& r = skeleton.joint(0);
  *world_R_root = r.dof_frame * joint_dof_rotation(r, dofs.data() + r.first_dof) * r.dof_frame.transpose();
  *world_p_root = r.offset + joint_translation(r, dofs.data() + r.first_dof);
}

void set_root_dofs(const Skeleton& skeleton, const Eigen::Matrix3d& world_R_root, const Eigen::Vector3d& world_p_root,
                   Eigen::VectorXd* dofs) {
  const Joint& r = skeleton.joint(0);
  const Eigen::Vector3d t = world_p_root - r.offset;
  std::vector<int> axes;
  std::vector<double> reference, angles;
  for (int k : r.composition) {
    axes.push_back(channel_axis(r.channels[static_cast<size_t>(k)]));
    reference.push_back((*dofs)[r.first_dof + k]);
  }
  for (int c = 0; c < r.num_dofs(); ++c)
    if (!is_rotation(r.channels[static_cast<size_t>(c)])) (*dofs)[r.first_dof + c] = t[channel_axis(r.channels[static_cast<size_t>(c)])];
  if (axes.empty()) return;
  angles.resize(axes.size());
  const Eigen::Matrix3d local = r.dof_frame.transpose() * world_R_root * r.dof_frame;
  fit_axis_angles(local, axes, angles, reference);
  for (size_t k = 0; k < axes.size(); ++k) (*dofs)[r.first_dof + r.composition[k]] = angles[k];
}

}  // namespace priortrack::pca::detail
