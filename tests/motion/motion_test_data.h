// tests/motion/motion_test_data.h — what several motion tests share.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <string>

#include "priortrack/motion/motion.h"
#include "priortrack/motion/parameterization.h"

namespace priortrack::testing {

/// The angular parameterisations (every one but Positions).
inline constexpr Parameterization kAngular[] = {Parameterization::Euler, Parameterization::Quaternion,
                                                Parameterization::ExpMap, Parameterization::CosSin};

/// A 2-joint walker (a 6-DOF root and a swinging leg) for root-motion tests.
struct WalkerOptions {
  double heading = 0.0;                                  ///< rad about +Y (the root's +Z walks forward)
  double speed = 20.0;                                   ///< mm per frame along the heading
  Eigen::Vector3d start = Eigen::Vector3d::Zero();       ///< root position of frame 0 (y added to 900)
  double wobble = 0.05;                                  ///< sd of the orientation noise per frame, rad
  double bob = 10.0;                                     ///< amplitude of the vertical bob, mm
  unsigned seed = 1;
};

/// `frames` frames at 60 Hz of a body walking along its heading, its orientation jittered by
/// independent Gaussian noise, the leg swinging. Deterministic in `o.seed`.
inline Motion walker_motion(int frames, const WalkerOptions& o) {
  Motion m;
  m.source = "walker" + std::to_string(o.seed);
  m.frame_time = 1.0 / 60;
  Joint root;
  root.name = "hips";
  root.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation, Channel::Yrotation,
                   Channel::Xrotation};
  m.skeleton.add_joint(root);
  Joint leg;
  leg.name = "leg";
  leg.parent = 0;
  leg.offset = Eigen::Vector3d(100, -450, 0);
  leg.channels = {Channel::Xrotation};
  m.skeleton.add_joint(leg);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n(0.0, o.wobble);
  m.frames = FrameMatrix::Zero(frames, m.skeleton.num_dofs());
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d p = o.start + o.speed * f * Eigen::Vector3d(std::sin(o.heading), 0, std::cos(o.heading));
    m.frames(f, 0) = p.x();
    m.frames(f, 1) = 900 + o.bob * std::sin(0.3 * f);
    m.frames(f, 2) = p.z();
    m.frames(f, 3) = n(rng);              // Z roll
    m.frames(f, 4) = o.heading + n(rng);  // Y heading
    m.frames(f, 5) = n(rng);              // X
    m.frames(f, 6) = 0.5 * std::sin(0.2 * f);
  }
  return m;
}

}  // namespace priortrack::testing
