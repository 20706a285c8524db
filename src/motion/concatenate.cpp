#include "priortrack/motion/concatenate.h"

#include <cmath>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/parameterization.h"

namespace priortrack {

namespace {

struct RootChannels {
  int translation[3] = {-1, -1, -1};  ///< DOF index of X, Y, Z position
  std::vector<int> rotation_axes;     ///< composition order
  std::vector<int> rotation_dofs;
};

RootChannels root_channels(const Skeleton& s) {
  const Joint& root = s.joint(0);
  RootChannels rc;
  for (int c = 0; c < root.num_dofs(); ++c) {
    const Channel ch = root.channels[static_cast<size_t>(c)];
    if (!is_rotation(ch)) rc.translation[channel_axis(ch)] = root.first_dof + c;
  }
  for (int c : root.composition) {
    rc.rotation_axes.push_back(channel_axis(root.channels[static_cast<size_t>(c)]));
    rc.rotation_dofs.push_back(root.first_dof + c);
  }
  if (rc.translation[0] < 0 || rc.translation[1] < 0 || rc.translation[2] < 0 || rc.rotation_axes.size() != 3)
    throw InvalidArgument("concatenate_motions: skeleton '" + s.name +
                          "' needs a root with X, Y, Z position and three rotation channels (canonicalize_root)");
  return rc;
}

Eigen::Matrix3d root_rotation(const Joint& root, const RootChannels& rc, const Eigen::VectorXd& dofs) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (size_t i = 0; i < rc.rotation_axes.size(); ++i) R = R * axis_rotation(rc.rotation_axes[i], dofs[rc.rotation_dofs[i]]);
  return root.dof_frame * R * root.dof_frame.transpose();
}

}  // namespace

Motion concatenate_motions(const std::vector<Motion>& parts, const Eigen::Vector3d& up_in) {
  if (parts.empty()) throw InvalidArgument("concatenate_motions: no motion given");
  const Eigen::Vector3d up = up_in.normalized();
  const Skeleton& s = parts[0].skeleton;
  const RootChannels rc = root_channels(s);
  const Joint& root = s.joint(0);
  int frames = 0;
  for (size_t p = 0; p < parts.size(); ++p) {
    std::string difference;
    if (!parts[p].skeleton.same_structure(s, &difference))
      throw InvalidArgument("concatenate_motions: part " + std::to_string(p + 1) + " (" + parts[p].source +
                            ") does not have the skeleton of part 1 (" + parts[0].source + "): " + difference);
    if (std::abs(parts[p].frame_time - parts[0].frame_time) > 1e-9)
      throw InvalidArgument("concatenate_motions: part " + std::to_string(p + 1) + " (" + parts[p].source +
                            ") has another frame rate than part 1");
    if (parts[p].num_frames() == 0)
      throw InvalidArgument("concatenate_motions: part " + std::to_string(p + 1) + " (" + parts[p].source + ") has no frame");
    frames += parts[p].num_frames();
  }
  Motion out;
  out.skeleton = s;
  out.frame_time = parts[0].frame_time;
  out.source = "concatenation of " + std::to_string(parts.size()) + " motions";
  out.frames.resize(frames, s.num_dofs());
  int row = 0;
  for (size_t p = 0; p < parts.size(); ++p) {
    const Motion& m = parts[p];
    Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    if (p > 0) {
      const Eigen::VectorXd last = out.frames.row(row - 1).transpose();
      const Eigen::VectorXd first = m.frame(0);
      const Eigen::Matrix3d H_last = heading_R_world(root_rotation(root, rc, last), up).transpose();   // world_R_heading
      const Eigen::Matrix3d H_first = heading_R_world(root_rotation(root, rc, first), up).transpose();
      turn = H_last * H_first.transpose();
      const Eigen::Vector3d p_last(last[rc.translation[0]], last[rc.translation[1]], last[rc.translation[2]]);
      const Eigen::Vector3d p_first(first[rc.translation[0]], first[rc.translation[1]], first[rc.translation[2]]);
      shift = p_last - turn * p_first;
      shift -= up * up.dot(shift);  // horizontal only
    }
    Eigen::VectorXd previous_angles;
    for (int f = 0; f < m.num_frames(); ++f, ++row) {
      Eigen::VectorXd d = m.frame(f);
      if (p > 0) {
        const Eigen::Vector3d pos(d[rc.translation[0]], d[rc.translation[1]], d[rc.translation[2]]);
        const Eigen::Vector3d moved = turn * pos + shift;
        for (int a = 0; a < 3; ++a) d[rc.translation[a]] = moved[a];
        const Eigen::Matrix3d R = root.dof_frame.transpose() * (turn * root_rotation(root, rc, d)) * root.dof_frame;
        std::vector<double> angles(3), reference(3);
        for (int i = 0; i < 3; ++i) reference[static_cast<size_t>(i)] = f > 0 ? previous_angles[i] : d[rc.rotation_dofs[static_cast<size_t>(i)]];
        fit_axis_angles(R, rc.rotation_axes, angles, reference);
        previous_angles = Eigen::Vector3d(angles[0], angles[1], angles[2]);
        for (int i = 0; i < 3; ++i) d[rc.rotation_dofs[static_cast<size_t>(i)]] = angles[static_cast<size_t>(i)];
      }
      out.frames.row(row) = d.transpose();
    }
  }
  return out;
}

}  // namespace priortrack
