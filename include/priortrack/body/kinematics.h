// priortrack/body/kinematics.h — forward kinematics of a Skeleton.
//
//   world_T_joint = world_T_parent * Translate(offset + t(q)) * C * R(q) * C^T
//
// (see body/skeleton.h). Positions are in mm in the world frame of the motion file.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "priortrack/body/skeleton.h"

namespace priortrack {

class Kinematics {
 public:
  explicit Kinematics(const Skeleton& skeleton);

  const Skeleton& skeleton() const noexcept { return *skeleton_; }

  /// World transforms of every joint (and end site) for the DOF vector `dofs`.
  void forward(const Eigen::Ref<const Eigen::VectorXd>& dofs, std::vector<Eigen::Isometry3d>* world_T_joint) const;

  /// World positions (mm), one column per joint.
  Eigen::Matrix3Xd positions(const Eigen::Ref<const Eigen::VectorXd>& dofs) const;

 private:
  const Skeleton* skeleton_;
};

}  // namespace priortrack
