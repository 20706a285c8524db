// tests/body/test_kinematics_skeletons.h — hand-built skeletons for kinematics and
// parameterisation tests, mimicking the two file conventions (body/skeleton.h):
//
// * asf_like_skeleton(): ASF conventions — a root with TX TY TZ RX RY RZ composing as
//   Rz Ry Rx, non-identity dof_frame C on most joints (ASF `axis`), 1-, 2- and 3-DOF joints
//   whose rotations compose in reversed file order, DOF-less joints and end sites.
// * bvh_like_skeleton(): BVH conventions — identity C, 3 channels in file = composition order
//   (ZXY, YXZ, XYZ...), 6 channels on the root and on one non-root joint (translation
//   channels below the root), end sites.
// Offsets are in mm, of human size, and never zero so that every rotation moves something.
#pragma once

#include <numbers>
#include <random>

#include "priortrack/body/rotation.h"
#include "priortrack/body/skeleton.h"

namespace priortrack::testing {

inline Joint make_joint(const std::string& name, int parent, const Eigen::Vector3d& offset,
                        std::vector<Channel> channels, std::vector<int> composition = {},
                        const Eigen::Matrix3d& dof_frame = Eigen::Matrix3d::Identity()) {
  Joint j;
  j.name = name;
  j.parent = parent;
  j.offset = offset;
  j.channels = std::move(channels);
  j.composition = std::move(composition);
  j.dof_frame = dof_frame;
  j.is_end_site = j.channels.empty() && name.size() > 4 && name.substr(name.size() - 4) == "_end";
  return j;
}

inline Eigen::Matrix3d asf_axis(double x_deg, double y_deg, double z_deg) {
  const double d = std::numbers::pi / 180.0;
  return euler_to_matrix(parse_axis_order("ZYX"), Eigen::Vector3d(z_deg * d, y_deg * d, x_deg * d));
}

inline Skeleton asf_like_skeleton() {
  using C = Channel;
  Skeleton s;
  s.name = "asf_like";
  s.source = SkeletonSource::Asf;
  s.add_joint(make_joint("root", -1, Eigen::Vector3d(10, 900, -20),
                         {C::Xposition, C::Yposition, C::Zposition, C::Xrotation, C::Yrotation, C::Zrotation}, {5, 4, 3}));
  s.add_joint(make_joint("lhipjoint", 0, Eigen::Vector3d(0, 0, 0.5), {}, {}, asf_axis(0, 0, 0)));
  s.add_joint(make_joint("lfemur", 1, Eigen::Vector3d(85, -80, 40), {C::Xrotation, C::Yrotation, C::Zrotation},
                         {2, 1, 0}, asf_axis(0, 0, 20)));
  s.add_joint(make_joint("ltibia", 2, Eigen::Vector3d(135, -370, 0), {C::Xrotation}, {}, asf_axis(0, 0, 20)));
  s.add_joint(make_joint("lfoot", 3, Eigen::Vector3d(145, -400, 0), {C::Xrotation, C::Zrotation}, {1, 0},
                         asf_axis(-90, 7.6e-16, 20)));
  s.add_joint(make_joint("ltoes", 4, Eigen::Vector3d(9, -25, 110), {C::Xrotation}, {}, asf_axis(-90, 0, 20)));
  s.add_joint(make_joint("ltoes_end", 5, Eigen::Vector3d(0, 0, 57), {}));
  s.add_joint(make_joint("lowerback", 0, Eigen::Vector3d(0.3, 0.2, -0.1), {C::Xrotation, C::Yrotation, C::Zrotation},
                         {2, 1, 0}, asf_axis(0, 0, 0)));
  s.add_joint(make_joint("thorax", 7, Eigen::Vector3d(1, 115, -4), {C::Xrotation, C::Yrotation, C::Zrotation},
                         {2, 1, 0}, asf_axis(5, -3, 2)));
  s.add_joint(make_joint("head", 8, Eigen::Vector3d(-0.5, 230, 10), {C::Yrotation, C::Xrotation, C::Zrotation},
                         {2, 0, 1}, asf_axis(10, 0, 0)));
  s.add_joint(make_joint("head_end", 9, Eigen::Vector3d(0, 120, 5), {}));
  s.add_joint(make_joint("lclavicle", 8, Eigen::Vector3d(-0.4, 230, 2), {C::Yrotation, C::Zrotation}, {1, 0},
                         asf_axis(0, 0, -30)));
  s.add_joint(make_joint("lhumerus", 11, Eigen::Vector3d(170, 45, -5), {C::Xrotation, C::Yrotation, C::Zrotation},
                         {2, 1, 0}, asf_axis(0, 0, 90)));
  s.add_joint(make_joint("lradius", 12, Eigen::Vector3d(290, 0, 0), {C::Xrotation}, {}, asf_axis(0, 0, 90)));
  s.add_joint(make_joint("lwrist", 13, Eigen::Vector3d(150, 0, 0), {C::Yrotation}, {}, asf_axis(0, 0, 90)));
  s.add_joint(make_joint("lwrist_end", 14, Eigen::Vector3d(75, 0, 0), {}));
  return s;
}

inline Skeleton bvh_like_skeleton() {
  using C = Channel;
  Skeleton s;
  s.name = "bvh_like";
  s.source = SkeletonSource::Bvh;
  s.add_joint(make_joint("Hips", -1, Eigen::Vector3d(0, 950, 0),
                         {C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(make_joint("LeftUpLeg", 0, Eigen::Vector3d(90, -10, 5), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(make_joint("LeftLeg", 1, Eigen::Vector3d(0, -420, 10), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(make_joint("LeftFoot", 2, Eigen::Vector3d(5, -410, -30), {C::Yrotation, C::Xrotation, C::Zrotation}));
  s.add_joint(make_joint("LeftFoot_end", 3, Eigen::Vector3d(0, -40, 140), {}));
  s.add_joint(make_joint("Spine", 0, Eigen::Vector3d(0, 100, -10), {C::Xrotation, C::Yrotation, C::Zrotation}));
  // Translation channels below the root (some BVH exporters put 6 channels on every joint).
  s.add_joint(make_joint("Neck", 5, Eigen::Vector3d(0, 320, 15),
                         {C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(make_joint("Head", 6, Eigen::Vector3d(0, 110, 20), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(make_joint("Head_end", 7, Eigen::Vector3d(0, 180, 0), {}));
  s.add_joint(make_joint("RightArm", 5, Eigen::Vector3d(-180, 280, 0), {C::Zrotation, C::Yrotation, C::Xrotation}));
  s.add_joint(make_joint("RightForeArm", 9, Eigen::Vector3d(-280, 0, 0), {C::Zrotation, C::Yrotation, C::Xrotation}));
  s.add_joint(make_joint("RightForeArm_end", 10, Eigen::Vector3d(-250, 0, 0), {}));
  return s;
}

/// A random DOF vector: rotations uniform in [-pi, pi], translations in [-500, 500] mm.
inline Eigen::VectorXd random_dofs(const Skeleton& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> length(-500.0, 500.0);
  Eigen::VectorXd q(s.num_dofs());
  for (int d = 0; d < s.num_dofs(); ++d) {
    const auto [j, c] = s.dof_owner(d);
    q[d] = is_rotation(s.joint(j).channels[static_cast<size_t>(c)]) ? angle(rng) : length(rng);
  }
  return q;
}

}  // namespace priortrack::testing
