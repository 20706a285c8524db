#include "priortrack/io/convert.h"

#include <algorithm>
#include <cmath>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack {

namespace {

Eigen::Matrix3d local_rotation(const Joint& j, const double* q) {
  return j.dof_frame * joint_dof_rotation(j, q) * j.dof_frame.transpose();
}

// Axes of the rotation channels in composition order.
std::vector<int> composition_axes(const Joint& j) {
  std::vector<int> axes;
  for (int c : j.composition) axes.push_back(channel_axis(j.channels[static_cast<size_t>(c)]));
  return axes;
}

// Angle of the rotation r (radians, 0..pi).
double rotation_angle(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d w(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(0.5 * w.norm(), 0.5 * (r.trace() - 1.0));
}

std::string where(const Motion& m) { return m.source.empty() ? std::string("motion") : m.source; }

}  // namespace

Motion to_bvh_form(const Motion& motion, std::string_view order) {
  const AxisOrder axes = parse_axis_order(order);
  const Skeleton& src = motion.skeleton;
  if (motion.frames.cols() != src.num_dofs()) motion.validate();  // throws with the details

  Skeleton out;
  out.name = src.name;
  out.source = SkeletonSource::Bvh;
  out.source_length_unit_mm = src.source_length_unit_mm;
  out.source_angles_in_degrees = true;

  struct Plan {
    std::vector<int> translations;  // source channel indices, copied in order
    bool rotates = false;           // gets three rotation channels
    bool copy_rotations = false;    // source already is `order` in an identity frame
    std::vector<int> copy_from;     // source channel index of each new rotation channel
  };
  std::vector<Plan> plans(static_cast<size_t>(src.num_joints()));
  for (int j = 0; j < src.num_joints(); ++j) {
    const Joint& s = src.joint(j);
    Plan& p = plans[static_cast<size_t>(j)];
    Joint t;
    t.name = s.name;
    t.parent = s.parent;
    t.offset = s.offset;
    t.is_end_site = s.is_end_site;
    for (int c = 0; c < s.num_dofs(); ++c) {
      if (is_rotation(s.channels[static_cast<size_t>(c)])) continue;
      p.translations.push_back(c);
      t.channels.push_back(s.channels[static_cast<size_t>(c)]);
      t.limits.push_back(s.limits[static_cast<size_t>(c)]);
    }
    if (!s.is_end_site) {
      p.rotates = true;
      static constexpr Channel kRot[3] = {Channel::Xrotation, Channel::Yrotation, Channel::Zrotation};
      for (int a : axes) {
        t.channels.push_back(kRot[a]);
        t.limits.emplace_back();
      }
      const std::vector<int> src_axes = composition_axes(s);
      p.copy_rotations = s.dof_frame == Eigen::Matrix3d::Identity() && src_axes.size() == 3 &&
                         std::equal(src_axes.begin(), src_axes.end(), axes.begin());
      if (p.copy_rotations) p.copy_from = s.composition;
    }
    out.add_joint(std::move(t));
  }

  Motion m;
  m.skeleton = std::move(out);
  m.frame_time = motion.frame_time;
  m.source = motion.source;
  m.frames.resize(motion.frames.rows(), m.skeleton.num_dofs());
  std::vector<Eigen::Vector3d> previous(static_cast<size_t>(src.num_joints()), Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < motion.frames.rows(); ++f) {
    const double* q = motion.frames.row(f).data();
    double* o = m.frames.row(f).data();
    for (int j = 0; j < src.num_joints(); ++j) {
      const Joint& s = src.joint(j);
      const Joint& t = m.skeleton.joint(j);
      const Plan& p = plans[static_cast<size_t>(j)];
      const double* qj = q + s.first_dof;
      double* oj = o + t.first_dof;
      int k = 0;
      for (int c : p.translations) oj[k++] = qj[c];
      if (!p.rotates) continue;
      Eigen::Vector3d angles;
      if (p.copy_rotations) {
        for (int a = 0; a < 3; ++a) angles[a] = qj[p.copy_from[static_cast<size_t>(a)]];
      } else {
        angles = matrix_to_euler(local_rotation(s, qj), axes, &previous[static_cast<size_t>(j)]);
      }
      previous[static_cast<size_t>(j)] = angles;
      for (int a = 0; a < 3; ++a) oj[k++] = angles[a];
    }
  }
  return m;
}

Motion transfer_to_skeleton(const Motion& motion, const Skeleton& target, double* max_residual_rad) {
  const Skeleton& src = motion.skeleton;
  if (motion.frames.cols() != src.num_dofs()) motion.validate();
  if (target.num_joints() == 0) throw InvalidArgument("transfer_to_skeleton(" + where(motion) + "): the target skeleton has no joints");

  struct Plan {
    int source = -1;
    std::vector<int> axes;       // target rotation axes, composition order
    bool copy = false;           // same frame and axes: copy the values
    std::vector<int> src_comp;   // source composition (for copy)
    std::vector<int> trans;      // target translation channel indices
  };
  std::vector<Plan> plans(static_cast<size_t>(target.num_joints()));
  std::vector<int> source_of(static_cast<size_t>(target.num_joints()), -1);
  for (int j = 0; j < target.num_joints(); ++j) {
    const Joint& t = target.joint(j);
    Plan& p = plans[static_cast<size_t>(j)];
    p.source = src.find(t.name);
    if (j == 0 && p.source < 0) p.source = 0;
    source_of[static_cast<size_t>(j)] = p.source;
    if (p.source < 0) {
      if (t.num_dofs() > 0) {
        throw InvalidArgument("transfer_to_skeleton(" + where(motion) + "): target joint '" + t.name +
                              "' has DOFs but skeleton '" + src.name + "' has no joint of that name");
      }
      continue;
    }
    const Joint& s = src.joint(p.source);
    if (j > 0 && !t.is_end_site) {
      const int want = source_of[static_cast<size_t>(t.parent)];
      if (want >= 0 && s.parent != want) {
        throw InvalidArgument("transfer_to_skeleton(" + where(motion) + "): joint '" + t.name + "' has parent '" +
                              target.joint(t.parent).name + "' in the target but '" +
                              (s.parent >= 0 ? src.joint(s.parent).name : std::string("none")) + "' in the source");
      }
    }
    p.axes = composition_axes(t);
    if (p.axes.size() > 3) {
      throw InvalidArgument("transfer_to_skeleton: target joint '" + t.name + "' has " + std::to_string(p.axes.size()) +
                            " rotation channels; at most three can be fitted");
    }
    p.copy = !p.axes.empty() && t.dof_frame == s.dof_frame && composition_axes(s) == p.axes;
    p.src_comp = s.composition;
    for (int c = 0; c < t.num_dofs(); ++c)
      if (!is_rotation(t.channels[static_cast<size_t>(c)])) p.trans.push_back(c);
  }

  Motion m;
  m.skeleton = target;
  m.frame_time = motion.frame_time;
  m.source = motion.source;
  m.frames = FrameMatrix::Zero(motion.frames.rows(), target.num_dofs());
  double worst = 0.0;
  std::vector<std::vector<double>> previous(static_cast<size_t>(target.num_joints()));
  for (int j = 0; j < target.num_joints(); ++j) previous[static_cast<size_t>(j)].assign(plans[static_cast<size_t>(j)].axes.size(), 0.0);
  std::vector<double> angles(3);
  for (Eigen::Index f = 0; f < motion.frames.rows(); ++f) {
    const double* q = motion.frames.row(f).data();
    double* o = m.frames.row(f).data();
    for (int j = 0; j < target.num_joints(); ++j) {
      const Plan& p = plans[static_cast<size_t>(j)];
      const Joint& t = target.joint(j);
      if (p.source < 0 || t.is_end_site) continue;
      const Joint& s = src.joint(p.source);
      const double* qs = q + s.first_dof;
      double* ot = o + t.first_dof;
      // Translation: offset_t + t' = offset_s + t_s on the axes the target can move along.
      const Eigen::Vector3d want = s.offset + joint_translation(s, qs) - t.offset;
      bool used[3] = {false, false, false};
      for (int c : p.trans) {
        const int a = channel_axis(t.channels[static_cast<size_t>(c)]);
        ot[c] = used[a] ? 0.0 : want[a];
        used[a] = true;
      }
      const size_t n = p.axes.size();
      if (p.copy) {
        for (size_t k = 0; k < n; ++k) ot[t.composition[k]] = qs[p.src_comp[k]];
        continue;
      }
      const Eigen::Matrix3d r = t.dof_frame.transpose() * local_rotation(s, qs) * t.dof_frame;
      if (n == 0) {
        worst = std::max(worst, rotation_angle(r));
        continue;
      }
      double residual = 0.0;
      std::vector<double>& ref = previous[static_cast<size_t>(j)];
      fit_axis_angles(r, p.axes, std::span<double>(angles.data(), n), ref, &residual);
      worst = std::max(worst, residual);
      for (size_t k = 0; k < n; ++k) {
        ot[t.composition[k]] = angles[k];
        ref[k] = angles[k];
      }
    }
  }
  if (max_residual_rad) *max_residual_rad = worst;
  return m;
}

}  // namespace priortrack

namespace priortrack {

int body_root(const Skeleton& skeleton) {
  int j = 0;
  for (;;) {
    const std::vector<int> kids = skeleton.children(j);
    if (kids.size() != 1 || skeleton.children(kids.front()).empty()) return j;
    j = kids.front();
  }
}

Motion canonicalize_root(const Motion& motion) {
  const Skeleton& src = motion.skeleton;
  const int body = body_root(src);
  if (body == 0) return motion;
  motion.validate();
  const Joint& b = src.joint(body);
  std::vector<int> rot_axes = composition_axes(b);
  if (rot_axes.size() != 3 || rot_axes[0] == rot_axes[2]) rot_axes = {2, 1, 0};
  const AxisOrder order{rot_axes[0], rot_axes[1], rot_axes[2]};

  Skeleton out;
  out.name = src.name;
  out.source = src.source;
  out.source_length_unit_mm = src.source_length_unit_mm;
  out.source_angles_in_degrees = src.source_angles_in_degrees;
  std::vector<int> new_index(static_cast<size_t>(src.num_joints()), -1);
  {
    Joint root;
    root.name = b.name;
    root.parent = -1;
    root.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    static constexpr Channel kRot[3] = {Channel::Xrotation, Channel::Yrotation, Channel::Zrotation};
    for (int a : rot_axes) root.channels.push_back(kRot[a]);
    new_index[static_cast<size_t>(body)] = out.add_joint(std::move(root));
  }
  for (int j = body + 1; j < src.num_joints(); ++j) {
    const Joint& s = src.joint(j);
    if (s.parent < 0 || new_index[static_cast<size_t>(s.parent)] < 0) continue;  // not below the body root
    Joint t = s;
    t.parent = new_index[static_cast<size_t>(s.parent)];
    new_index[static_cast<size_t>(j)] = out.add_joint(std::move(t));
  }

  Motion result;
  result.skeleton = std::move(out);
  result.frame_time = motion.frame_time;
  result.source = motion.source;
  result.frames.resize(motion.num_frames(), result.skeleton.num_dofs());
  // World transform of the body root per frame: the product of the collapsed chain.
  std::vector<int> chain;
  for (int j = body; j >= 0; j = src.joint(j).parent) chain.push_back(j);
  std::reverse(chain.begin(), chain.end());
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (int f = 0; f < motion.num_frames(); ++f) {
    const double* q = motion.frames.row(f).data();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int j : chain) {
      const Joint& jt = src.joint(j);
      p += R * (jt.offset + joint_translation(jt, q + jt.first_dof));
      R = R * local_rotation(jt, q + jt.first_dof);
    }
    const Eigen::Vector3d angles = matrix_to_euler(R, order, f > 0 ? &previous : nullptr);
    previous = angles;
    auto row = result.frames.row(f);
    row.head<3>() = p;
    row.segment<3>(3) = angles;
    for (int j = body + 1; j < src.num_joints(); ++j) {
      const int nj = new_index[static_cast<size_t>(j)];
      if (nj < 0) continue;
      const Joint& s = src.joint(j);
      const Joint& t = result.skeleton.joint(nj);
      for (int c = 0; c < s.num_dofs(); ++c) row[t.first_dof + c] = q[s.first_dof + c];
    }
  }
  return result;
}

}  // namespace priortrack
