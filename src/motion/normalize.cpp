#include "priortrack/motion/normalize.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "priortrack/body/camera.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "motion/motion_messages.h"

namespace priortrack {

namespace {

constexpr double kGravityMmPerS2 = 9806.65;

double chain_length(const Skeleton& s, int hip, int ankle, const char* side) {
  if (!s.is_ancestor(hip, ankle) || hip == ankle) {
    throw InvalidArgument("skeleton '" + s.name + "': expected the " + side + " ankle '" + s.joint(ankle).name +
                          "' to descend from the " + side + " hip '" + s.joint(hip).name + "', found it does not");
  }
  double len = 0;
  for (int j = ankle; j != hip; j = s.joint(j).parent) len += s.joint(j).offset.norm();
  return len;
}

// Every joint of the foot subtree (ankle and below, end sites included).
std::vector<int> foot_joints(const Skeleton& s, int ankle) {
  std::vector<int> out;
  for (int j = 0; j < s.num_joints(); ++j)
    if (s.is_ancestor(ankle, j)) out.push_back(j);
  return out;
}

// Signed world axis nearest to v.
Eigen::Vector3d snap_to_axis(const Eigen::Vector3d& v) {
  Eigen::Index axis = 0;
  v.cwiseAbs().maxCoeff(&axis);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  up[axis] = v[axis] >= 0 ? 1.0 : -1.0;
  return up;
}

// Top and bottom keypoints used for the up direction, with fallbacks for partial skeletons.
struct UpJoints {
  int top = -1;
  int left_bottom = -1, right_bottom = -1;
};

UpJoints up_joints(const Skeleton& s) {
  const SkeletonKeypoints k = resolve_keypoints(s);
  UpJoints u;
  for (Keypoint t : {Keypoint::Head, Keypoint::Neck, Keypoint::Chest})
    if (u.top < 0 && k.has(t)) u.top = k[t];
  u.left_bottom = k.has(Keypoint::LeftAnkle) ? k[Keypoint::LeftAnkle] : k[Keypoint::LeftToe];
  u.right_bottom = k.has(Keypoint::RightAnkle) ? k[Keypoint::RightAnkle] : k[Keypoint::RightToe];
  if (u.top < 0 || u.left_bottom < 0 || u.right_bottom < 0) {
    throw InvalidArgument("skeleton '" + s.name + "': expected a head (or neck / chest) and both ankles (or toes) to "
                          "find the up direction, found naming " + std::string(naming_name(k.naming)) +
                          " without them");
  }
  return u;
}

Eigen::Vector3d body_axis(const Eigen::Matrix3Xd& p, const UpJoints& u) {
  return p.col(u.top) - 0.5 * (p.col(u.left_bottom) + p.col(u.right_bottom));
}

Eigen::Vector3d pelvis_position(const Kinematics& fk, int pelvis, const Eigen::VectorXd& dofs) {
  return fk.positions(dofs).col(pelvis);
}

}  // namespace

LegLength leg_length(const Skeleton& skeleton) {
  const SkeletonKeypoints k = resolve_keypoints(skeleton);
  LegLength out;
  out.left_mm = chain_length(skeleton, require_keypoint(k, Keypoint::LeftHip, skeleton),
                             require_keypoint(k, Keypoint::LeftAnkle, skeleton), "left");
  out.right_mm = chain_length(skeleton, require_keypoint(k, Keypoint::RightHip, skeleton),
                              require_keypoint(k, Keypoint::RightAnkle, skeleton), "right");
  out.mean_mm = 0.5 * (out.left_mm + out.right_mm);
  return out;
}

double hip_height(const Skeleton& skeleton, const Eigen::VectorXd& dofs, const Eigen::Vector3d& up) {
  if (!(std::abs(up.norm() - 1.0) < 1e-6))
    throw InvalidArgument("hip_height: expected a unit up vector, found norm " + std::to_string(up.norm()));
  const SkeletonKeypoints k = resolve_keypoints(skeleton);
  const int lh = require_keypoint(k, Keypoint::LeftHip, skeleton), rh = require_keypoint(k, Keypoint::RightHip, skeleton);
  const int la = require_keypoint(k, Keypoint::LeftAnkle, skeleton), ra = require_keypoint(k, Keypoint::RightAnkle, skeleton);
  const Eigen::Matrix3Xd p = Kinematics(skeleton).positions(dofs);
  double floor = 1e300;
  for (int ankle : {la, ra})
    for (int j : foot_joints(skeleton, ankle)) floor = std::min(floor, up.dot(p.col(j)));
  return up.dot(0.5 * (p.col(lh) + p.col(rh))) - floor;
}

Eigen::Vector3d detect_up_axis(const Motion& motion, int first_frame, int end_frame) {
  const Skeleton& s = motion.skeleton;
  if (end_frame < 0 || end_frame > motion.num_frames()) end_frame = motion.num_frames();
  first_frame = std::clamp(first_frame, 0, end_frame);
  if (first_frame == end_frame) return estimate_up_axis(s);
  const UpJoints u = up_joints(s);
  const Kinematics fk(s);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  // Unit vectors so that a few wild frames (a prepended T-pose, a fall) cannot dominate.
  for (int f = first_frame; f < end_frame; ++f) {
    const Eigen::Vector3d v = body_axis(fk.positions(motion.frame(f)), u);
    if (v.norm() > 0) sum += v.normalized();
  }
  if (!(sum.norm() > 0)) throw InvalidArgument(detail::motion_name(motion) + ": head and ankles coincide in every frame, no up direction");
  return snap_to_axis(sum);
}

Motion scale_root_translation(const Motion& motion, double factor) {
  if (!std::isfinite(factor)) throw InvalidArgument(detail::motion_name(motion) + ": expected a finite translation scale, found " + std::to_string(factor));
  Motion out = motion;
  if (out.skeleton.num_joints() == 0) return out;
  const Joint& root = out.skeleton.joint(0);
  for (int c = 0; c < root.num_dofs(); ++c)
    if (!is_rotation(root.channels[static_cast<size_t>(c)])) out.frames.col(root.first_dof + c) *= factor;
  return out;
}

Motion normalize_root_translation(const Motion& motion, double leg_length_mm) {
  if (!(leg_length_mm > 0) || !std::isfinite(leg_length_mm))
    throw InvalidArgument(detail::motion_name(motion) + ": expected a positive leg length in mm, found " + std::to_string(leg_length_mm));
  return scale_root_translation(motion, 1.0 / leg_length_mm);
}

Motion denormalize_root_translation(const Motion& motion, double leg_length_mm) {
  if (!(leg_length_mm > 0) || !std::isfinite(leg_length_mm))
    throw InvalidArgument(detail::motion_name(motion) + ": expected a positive leg length in mm, found " + std::to_string(leg_length_mm));
  return scale_root_translation(motion, leg_length_mm);
}

double normalize_speed(double speed_mm_per_s, double leg_length_mm, SpeedNormalization normalization) {
  if (!(leg_length_mm > 0) || !std::isfinite(leg_length_mm))
    throw InvalidArgument("normalize_speed: expected a positive leg length in mm, found " + std::to_string(leg_length_mm));
  switch (normalization) {
    case SpeedNormalization::LegLengthsPerSecond: return speed_mm_per_s / leg_length_mm;
    case SpeedNormalization::Froude: return speed_mm_per_s / std::sqrt(kGravityMmPerS2 * leg_length_mm);
  }
  return 0.0;
}

WalkingSpeed walking_speed(const Motion& motion, double start_frame, double end_frame, const Eigen::Vector3d& up,
                           double leg_length_mm, SpeedNormalization normalization) {
  const int n = motion.num_frames();
  if (!(start_frame >= 0 && end_frame > start_frame && end_frame <= n - 1 + 1e-9)) {
    throw InvalidArgument(detail::motion_name(motion) + ": expected frame positions 0 <= start < end <= " + std::to_string(n - 1) +
                          ", found [" + std::to_string(start_frame) + ", " + std::to_string(end_frame) + "]");
  }
  if (!(std::abs(up.norm() - 1.0) < 1e-6))
    throw InvalidArgument("walking_speed: expected a unit up vector, found norm " + std::to_string(up.norm()));
  const SkeletonKeypoints k = resolve_keypoints(motion.skeleton);
  const int pelvis = k.has(Keypoint::Pelvis) ? k[Keypoint::Pelvis] : 0;
  const Kinematics fk(motion.skeleton);
  auto at = [&](double f) {
    const int a = std::clamp(static_cast<int>(std::floor(f)), 0, n - 1);
    const int b = std::min(a + 1, n - 1);
    const double t = f - a;
    const Eigen::Vector3d pa = pelvis_position(fk, pelvis, motion.frame(a));
    if (t <= 0 || a == b) return pa;
    return Eigen::Vector3d((1 - t) * pa + t * pelvis_position(fk, pelvis, motion.frame(b)));
  };
  Eigen::Vector3d d = at(end_frame) - at(start_frame);
  d -= up * up.dot(d);
  WalkingSpeed out;
  out.displacement_mm = d.norm();
  out.duration_s = (end_frame - start_frame) * motion.frame_time;
  out.speed_mm_per_s = out.displacement_mm / out.duration_s;
  out.normalized = normalize_speed(out.speed_mm_per_s, leg_length_mm, normalization);
  return out;
}

}  // namespace priortrack
