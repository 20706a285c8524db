// tests/motion/test_cycles_walk.h — a synthetic walker with known gait events, for the cycle,
// resampling and normalisation tests.
//
// Body frame: +y up, +z forward, +x to the walker's left (right-handed). Each hip flexes about
// x with angle -A sin(w t + phi) for the left leg and +A sin(w t + phi) for the right (negative
// x rotation swings the leg forward), so the left foot is furthest ahead — the synthetic left
// heel strike — at w t + phi = pi/2 (mod 2 pi). The knee flexes only in mid-swing
// (K max(0, cos - 0.35)^2 for the swinging leg), which lifts the foot and keeps both knees
// straight for +-20 degrees of phase around each heel strike, so the separation maximum sits
// exactly on the event. The body frame is mapped to the world by `world_R_body` (identity:
// y up; Rx(90 deg): z up), headed at `heading` about the body up, and the root translates
// forward at `speed_mm_s` (0: treadmill) with a small vertical bob.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "priortrack/body/rotation.h"
#include "priortrack/motion/motion.h"

namespace priortrack::testing {

struct WalkNames {
  std::string pelvis = "Hips", spine = "Spine", neck = "Neck", head = "Head";
  std::string lhip = "LeftUpLeg", lknee = "LeftLeg", lankle = "LeftFoot", ltoe = "LeftToeBase";
  std::string rhip = "RightUpLeg", rknee = "RightLeg", rankle = "RightFoot", rtoe = "RightToeBase";
};

inline WalkNames generic_walk_names() {
  WalkNames n;
  n.pelvis = "pelvis";
  n.spine = "torso_mid";
  n.neck = "neck_base";
  n.head = "skull";
  n.lhip = "thigh.L";
  n.lknee = "shin.L";
  n.lankle = "foot.L";
  n.ltoe = "toe.L";
  n.rhip = "thigh.R";
  n.rknee = "shin.R";
  n.rankle = "foot.R";
  n.rtoe = "toe.R";
  return n;
}

struct WalkSpec {
  double fps = 120;
  double period_s = 1.1;
  double duration_s = 3.6;
  double speed_mm_s = 1300;     ///< 0: treadmill
  double hip_amplitude = 0.45;  ///< rad
  double knee_amplitude = 1.2;  ///< rad
  double phase0 = 0.3;          ///< phi, rad
  double heading = 0;           ///< rad about the body up
  double turn_rate = 0;         ///< rad/s (curved walk)
  double noise_rad = 0;         ///< Gaussian noise on every rotation channel
  unsigned seed = 1;
  Eigen::Matrix3d world_R_body = Eigen::Matrix3d::Identity();
  bool mirrored = false;        ///< x offsets negated: left joints at -x (a left-handed frame)
  WalkNames names;
  double thigh_mm = 430, shank_mm = 420;
};

/// Frame positions of the synthetic left (or right) heel strikes inside [0, frames - 1].
inline std::vector<double> synthetic_heel_strikes(const WalkSpec& w, bool left = true) {
  std::vector<double> out;
  const double omega = 2 * std::numbers::pi / w.period_s;
  const int frames = static_cast<int>(std::lround(w.duration_s * w.fps));
  const double target = left ? std::numbers::pi / 2 : 3 * std::numbers::pi / 2;
  for (int k = -2; k < 100; ++k) {
    const double t = (target + 2 * std::numbers::pi * k - w.phase0) / omega;
    const double f = t * w.fps;
    if (f >= 0 && f <= frames - 1) out.push_back(f);
  }
  return out;
}

inline Skeleton synthetic_walker_skeleton(const WalkSpec& w) {
  const WalkNames& n = w.names;
  const double side = w.mirrored ? -1.0 : 1.0;
  Skeleton s;
  s.name = "walker";
  s.source = SkeletonSource::Bvh;
  auto add = [&](const std::string& name, const std::string& parent, Eigen::Vector3d offset, bool root = false) {
    Joint j;
    j.name = name;
    j.parent = parent.empty() ? -1 : s.require(parent);
    j.offset = offset;
    if (root) j.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    j.channels.insert(j.channels.end(), {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation});
    s.add_joint(std::move(j));
  };
  auto end_site = [&](const std::string& parent, Eigen::Vector3d offset) {
    Joint j;
    j.name = parent + "_end";
    j.parent = s.require(parent);
    j.offset = offset;
    j.is_end_site = true;
    s.add_joint(std::move(j));
  };
  add(n.pelvis, "", Eigen::Vector3d::Zero(), true);
  add(n.lhip, n.pelvis, Eigen::Vector3d(side * 90, -60, 0));
  add(n.lknee, n.lhip, Eigen::Vector3d(0, -w.thigh_mm, 0));
  add(n.lankle, n.lknee, Eigen::Vector3d(0, -w.shank_mm, 0));
  add(n.ltoe, n.lankle, Eigen::Vector3d(0, -60, 120));
  end_site(n.ltoe, Eigen::Vector3d(0, 0, 50));
  add(n.rhip, n.pelvis, Eigen::Vector3d(-side * 90, -60, 0));
  add(n.rknee, n.rhip, Eigen::Vector3d(0, -w.thigh_mm, 0));
  add(n.rankle, n.rknee, Eigen::Vector3d(0, -w.shank_mm, 0));
  add(n.rtoe, n.rankle, Eigen::Vector3d(0, -60, 120));
  end_site(n.rtoe, Eigen::Vector3d(0, 0, 50));
  add(n.spine, n.pelvis, Eigen::Vector3d(0, 250, 0));
  add(n.neck, n.spine, Eigen::Vector3d(0, 300, 0));
  add(n.head, n.neck, Eigen::Vector3d(0, 100, 0));
  end_site(n.head, Eigen::Vector3d(0, 180, 0));
  return s;
}

inline Motion synthetic_walk(const WalkSpec& w) {
  Motion m;
  m.skeleton = synthetic_walker_skeleton(w);
  m.frame_time = 1.0 / w.fps;
  m.source = "synthetic_walk";
  const int frames = static_cast<int>(std::lround(w.duration_s * w.fps));
  m.frames = FrameMatrix::Zero(frames, m.skeleton.num_dofs());
  const double omega = 2 * std::numbers::pi / w.period_s;
  const double leg = w.thigh_mm + w.shank_mm + 60;
  std::mt19937 rng(w.seed);
  std::normal_distribution<double> noise(0.0, w.noise_rad);
  const AxisOrder zxy = parse_axis_order("ZXY");
  Eigen::Vector3d body_position(0, leg + 55, 0);
  double heading = w.heading;
  const WalkNames& n = w.names;
  auto set_rot = [&](int f, const std::string& joint, double x_rotation) {
    const Joint& j = m.skeleton.joint(m.skeleton.require(joint));
    m.frames(f, j.first_dof + 1) = x_rotation;  // channels Zrotation Xrotation Yrotation
  };
  for (int f = 0; f < frames; ++f) {
    const double t = f / w.fps;
    const double phase = omega * t + w.phase0;
    // Root: position and orientation in the world.
    const Eigen::Matrix3d body_R = axis_rotation(1, heading);
    const Eigen::Vector3d bob(0, 12 * std::cos(2 * phase), 0);
    const Eigen::Vector3d p = w.world_R_body * (body_position + bob);
    const Eigen::Vector3d euler = matrix_to_euler(w.world_R_body * body_R, zxy);
    for (int c = 0; c < 3; ++c) m.frames(f, c) = p[c];
    for (int c = 0; c < 3; ++c) m.frames(f, 3 + c) = euler[c];
    body_position += body_R * Eigen::Vector3d(0, 0, w.speed_mm_s / w.fps);
    heading += w.turn_rate / w.fps;
    // Legs.
    const double sn = std::sin(phase), cs = std::cos(phase);
    auto knee = [&](double c) { return w.knee_amplitude * std::pow(std::max(0.0, c - 0.35), 2) / (0.65 * 0.65); };
    set_rot(f, n.lhip, -w.hip_amplitude * sn);
    set_rot(f, n.rhip, w.hip_amplitude * sn);
    set_rot(f, n.lknee, knee(cs));
    set_rot(f, n.rknee, knee(-cs));
    set_rot(f, n.lankle, 0.1 * cs);
    set_rot(f, n.rankle, -0.1 * cs);
    if (w.noise_rad > 0) {
      for (const Joint& j : m.skeleton.joints())
        for (int c = 0; c < j.num_dofs(); ++c)
          if (is_rotation(j.channels[static_cast<size_t>(c)])) m.frames(f, j.first_dof + c) += noise(rng);
    }
  }
  return m;
}

}  // namespace priortrack::testing
