// Time warping and slerp resampling: phases (eq. 4.3), the piecewise-linear warp, exactness at
// the original times, slerp properties (constant angular speed, shorter arc across the +-180
// degree Euler wrap), exact 1-DOF joints, dof-frame invariance, 2-DOF residuals, translations,
// and round-trip error figures.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/resample.h"
#include "test_cycles_walk.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::kPi;
using testing::kDeg;

double rotation_distance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// A skeleton exercising every joint kind: 6-DOF root (ZXY), a 3-DOF joint with a non-identity
// ASF-style dof frame and composition reversed from the file order, a 2-DOF joint, a 1-DOF
// joint and an end site.
Motion make_motion(int frames, unsigned seed) {
  Motion m;
  m.source = "resample_fixture";
  m.frame_time = 1.0 / 120;
  Skeleton& s = m.skeleton;
  s.name = "kinds";
  Joint root;
  root.name = "root";
  root.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation, Channel::Xrotation,
                   Channel::Yrotation};
  s.add_joint(root);
  Joint ball;
  ball.name = "ball";
  ball.parent = 0;
  ball.offset = Eigen::Vector3d(0, -400, 30);
  ball.dof_frame = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  ball.channels = {Channel::Xrotation, Channel::Yrotation, Channel::Zrotation};
  ball.composition = {2, 1, 0};  // ASF: dof rx ry rz means R = Rz Ry Rx
  s.add_joint(ball);
  Joint saddle;
  saddle.name = "saddle";
  saddle.parent = 1;
  saddle.offset = Eigen::Vector3d(0, -300, 0);
  saddle.channels = {Channel::Xrotation, Channel::Zrotation};
  s.add_joint(saddle);
  Joint hinge;
  hinge.name = "hinge";
  hinge.parent = 2;
  hinge.offset = Eigen::Vector3d(0, -250, 0);
  hinge.channels = {Channel::Xrotation};
  s.add_joint(hinge);
  Joint tip;
  tip.name = "hinge_end";
  tip.parent = 3;
  tip.offset = Eigen::Vector3d(0, -100, 0);
  tip.is_end_site = true;
  s.add_joint(tip);

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 2 * kPi);
  std::vector<double> phase(10);
  for (double& p : phase) p = u(rng);
  m.frames.resize(frames, s.num_dofs());
  for (int f = 0; f < frames; ++f) {
    const double w = 2 * kPi * f / 130.0;  // one cycle per 130 frames, like a CMU walk
    m.frames.row(f) << 10 * f, 900 + 20 * std::sin(2 * w + phase[0]), 5 * f, 0.1 * std::sin(w + phase[1]),
        0.05 * std::sin(w + phase[2]), 0.6 * std::sin(w + phase[3]), 0.7 * std::sin(w + phase[4]),
        0.3 * std::sin(w + phase[5]), 0.2 * std::sin(2 * w + phase[6]), 0.5 * std::sin(w + phase[7]),
        0.15 * std::sin(w + phase[8]), 0.6 + 0.6 * std::sin(w + phase[9]);
  }
  return m;
}

TEST(Resample, SamplePhasesAreEquation43) {
  const std::vector<double> mu = sample_phases(33);
  ASSERT_EQ(mu.size(), 33u);
  EXPECT_EQ(mu.front(), 0.0);
  EXPECT_EQ(mu.back(), 1.0);
  for (int n = 0; n < 33; ++n) EXPECT_NEAR(mu[static_cast<size_t>(n)], n / 32.0, 1e-15) << "n " << n;
  EXPECT_THROW(sample_phases(1), InvalidArgument);
}

TEST(Resample, TimeWarpIsPiecewiseLinearThroughTheKeys) {
  const TimeWarp warp({10, 30, 90}, {0, 0.5, 1});
  EXPECT_EQ(warp.frame_at(0), 10);
  EXPECT_EQ(warp.frame_at(0.5), 30);
  EXPECT_EQ(warp.frame_at(1), 90);
  EXPECT_NEAR(warp.frame_at(0.25), 20, 1e-12);
  EXPECT_NEAR(warp.frame_at(0.75), 60, 1e-12);
  for (double f : {10.0, 17.5, 30.0, 44.0, 89.0}) EXPECT_NEAR(warp.frame_at(warp.phase_at(f)), f, 1e-12) << f;
  EXPECT_EQ(warp.phase_at(0), 0.0);
  EXPECT_EQ(warp.phase_at(100), 1.0);
  // Default key phases are equally spaced.
  EXPECT_NEAR(TimeWarp({0, 10, 40}).frame_at(0.5), 10, 1e-12);
  EXPECT_THROW(TimeWarp({5}), InvalidArgument);
  EXPECT_THROW(TimeWarp({5, 5}), InvalidArgument);
  EXPECT_THROW(TimeWarp({5, 9}, {0, 0.9}), InvalidArgument);
  EXPECT_THROW(TimeWarp({5, 9, 12}, {0, 1}), InvalidArgument);
  EXPECT_THROW(TimeWarp({5, 9, 12}, {0, 0.7, 0.6}), InvalidArgument);
  EXPECT_THROW(warp.frame_at(1.01), InvalidArgument);
}

TEST(Resample, OriginalTimesAreReproducedExactly) {
  const Motion m = make_motion(131, 4);
  const ResampledMotion r = resample(m, 0, 130, 131);
  ASSERT_EQ(r.motion.num_frames(), 131);
  for (int f = 0; f < 131; ++f) {
    for (int c = 0; c < m.frames.cols(); ++c)
      ASSERT_EQ(r.motion.frames(f, c), m.frames(f, c)) << "frame " << f << " DOF " << m.skeleton.dof_name(c);
  }
  EXPECT_NEAR(r.motion.frame_time, m.frame_time, 1e-15);
  // A sub-range at twice the spacing hits every other source frame exactly.
  const ResampledMotion half = resample(m, 20, 60, 21);
  for (int n = 0; n < 21; ++n) {
    EXPECT_EQ(half.source_frame[static_cast<size_t>(n)], 20 + 2 * n);
    EXPECT_TRUE((half.motion.frames.row(n).array() == m.frames.row(20 + 2 * n).array()).all()) << "sample " << n;
  }
}

TEST(Resample, SlerpHasConstantAngularSpeedAndFitsExactly) {
  const Motion m = make_motion(3, 9);
  const Skeleton& s = m.skeleton;
  const Joint& ball = s.joint(1);
  const double* qa = m.frames.row(0).data() + ball.first_dof;
  const double* qb = m.frames.row(1).data() + ball.first_dof;
  const Eigen::Matrix3d ra = joint_dof_rotation(ball, qa), rb = joint_dof_rotation(ball, qb);
  const double total = rotation_distance(ra, rb);
  ASSERT_GT(total, 1e-3);
  for (double t : {0.1, 0.25, 0.5, 0.8, 0.99}) {
    const Eigen::VectorXd q = interpolate_frame(m, t);
    const Eigen::Matrix3d r = joint_dof_rotation(ball, q.data() + ball.first_dof);
    EXPECT_NEAR(rotation_distance(ra, r), t * total, 1e-10) << "t " << t;
    EXPECT_NEAR(rotation_distance(r, rb), (1 - t) * total, 1e-10) << "t " << t;
    // Linear translations.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(q[c], (1 - t) * m.frames(0, c) + t * m.frames(1, c), 1e-9);
  }
}

TEST(Resample, DofFrameCommutesWithSlerp) {
  // The joint's full local rotation C R(q) C^T must be the slerp of the endpoint rotations too.
  const Motion m = make_motion(2, 11);
  const Joint& ball = m.skeleton.joint(1);
  auto local = [&](const Eigen::VectorXd& q) {
    return Eigen::Matrix3d(ball.dof_frame * joint_dof_rotation(ball, q.data() + ball.first_dof) * ball.dof_frame.transpose());
  };
  const Eigen::Quaterniond a(local(m.frame(0))), b(local(m.frame(1)));
  for (double t : {0.2, 0.5, 0.7}) {
    const Eigen::Matrix3d want = a.slerp(t, b).toRotationMatrix();
    EXPECT_LT(rotation_distance(local(interpolate_frame(m, t)), want), 1e-10) << "t " << t;
  }
}

TEST(Resample, OneDofJointsStayExactAndTakeTheShorterArc) {
  Motion m = make_motion(2, 5);
  const int hinge = m.skeleton.joint(3).first_dof;
  m.frames(0, hinge) = 0.2;
  m.frames(1, hinge) = 0.9;
  for (double t : {0.1, 0.5, 0.75}) EXPECT_NEAR(interpolate_frame(m, t)[hinge], 0.2 + t * 0.7, 1e-15) << "t " << t;
  // 3.0 -> -3.0 rad is 0.28 rad through pi, not 6 rad through 0.
  m.frames(0, hinge) = 3.0;
  m.frames(1, hinge) = -3.0;
  const double gap = 2 * kPi - 6.0;
  EXPECT_NEAR(interpolate_frame(m, 0.25)[hinge], 3.0 + 0.25 * gap, 1e-12);
  EXPECT_NEAR(interpolate_frame(m, 0.75)[hinge], -3.0 - 0.25 * gap, 1e-12);
}

TEST(Resample, SlerpAcrossTheEulerWrapStaysSmooth) {
  // The root yaw crosses +-180 degrees between two frames (170 -> -170 degrees as stored, a
  // 20 degree turn); naive Euler interpolation would spin through 0.
  Motion m = make_motion(2, 3);
  const int yaw = 5;  // root Yrotation (ZXY channels)
  m.frames(0, yaw) = 170 * kDeg;
  m.frames(1, yaw) = -170 * kDeg;
  const Joint& root = m.skeleton.joint(0);
  auto rot = [&](const Eigen::VectorXd& q) { return joint_dof_rotation(root, q.data() + root.first_dof); };
  const Eigen::Matrix3d r0 = rot(m.frame(0)), r1 = rot(m.frame(1));
  const double total = rotation_distance(r0, r1);
  EXPECT_LT(total, 21 * kDeg);
  Eigen::Matrix3d previous = r0;
  Eigen::VectorXd previous_q = m.frame(0);
  for (int i = 1; i <= 20; ++i) {
    const double t = i / 20.0;
    const Eigen::VectorXd q = i == 20 ? m.frame(1) : interpolate_frame(m, t);
    const Eigen::Matrix3d r = rot(q);
    EXPECT_NEAR(rotation_distance(previous, r), total / 20, 1e-9) << "step " << i;
    // Channel values move by small steps except the one 2 pi relabelling at the midpoint.
    const double dy = std::abs(q[yaw] - previous_q[yaw]);
    EXPECT_TRUE(dy < 2 * kDeg || std::abs(dy - 2 * kPi) < 2 * kDeg) << "step " << i << " yaw jump " << dy;
    previous = r;
    previous_q = q;
  }
}

TEST(Resample, TwoDofJointsReportTheirFitResidual) {
  Motion m = make_motion(2, 8);
  const Joint& saddle = m.skeleton.joint(2);
  // Endpoints rotating about one of the two axes only: the slerp stays in the family.
  m.frames(0, saddle.first_dof) = 0.3;
  m.frames(1, saddle.first_dof) = 0.8;
  m.frames(0, saddle.first_dof + 1) = 0.4;
  m.frames(1, saddle.first_dof + 1) = 0.4;
  double residual = -1;
  interpolate_frame_residual(m, 0.5, &residual);
  EXPECT_LT(residual, 1e-12);
  // Both axes moving by 0.1 rad between frames (fast for 120 Hz mocap): the geodesic leaves the
  // Rx Rz family, but only to second order.
  m.frames(0, saddle.first_dof) = 0.25;
  m.frames(1, saddle.first_dof) = 0.35;
  m.frames(0, saddle.first_dof + 1) = 0.45;
  m.frames(1, saddle.first_dof + 1) = 0.35;
  interpolate_frame_residual(m, 0.5, &residual);
  EXPECT_GT(residual, 1e-7);
  EXPECT_LT(residual, 2e-3);
  // Far apart endpoints: a large residual, and it is the angle the fitted channels miss.
  m.frames(0, saddle.first_dof) = -0.8;
  m.frames(1, saddle.first_dof) = 0.8;
  m.frames(0, saddle.first_dof + 1) = 0.9;
  m.frames(1, saddle.first_dof + 1) = -0.9;
  const Eigen::VectorXd q = interpolate_frame_residual(m, 0.5, &residual);
  EXPECT_GT(residual, 0.05);
  const Eigen::Quaterniond a(joint_dof_rotation(saddle, m.frames.row(0).data() + saddle.first_dof));
  const Eigen::Quaterniond b(joint_dof_rotation(saddle, m.frames.row(1).data() + saddle.first_dof));
  const Eigen::Matrix3d fitted = joint_dof_rotation(saddle, q.data() + saddle.first_dof);
  EXPECT_NEAR(rotation_distance(fitted, a.slerp(0.5, b).toRotationMatrix()), residual, 1e-9);
}

TEST(Resample, PhasesAndSourceFramesOfAWarpedResampling) {
  const Motion m = make_motion(200, 2);
  const TimeWarp warp({12.5, 40, 170.25}, {0, 0.25, 1});
  const ResampledMotion r = resample(m, warp, 33);
  ASSERT_EQ(r.phase.size(), 33u);
  ASSERT_EQ(r.source_frame.size(), 33u);
  for (size_t n = 0; n < 33; ++n) {
    EXPECT_DOUBLE_EQ(r.phase[n], n / 32.0);
    EXPECT_DOUBLE_EQ(r.source_frame[n], warp.frame_at(r.phase[n]));
  }
  EXPECT_DOUBLE_EQ(r.source_frame[8], 40);
  EXPECT_NEAR(r.motion.frame_time, (170.25 - 12.5) * m.frame_time / 32, 1e-15);
  // Equal to interpolating the source at those positions.
  for (size_t n : {0u, 5u, 8u, 20u, 32u})
    EXPECT_TRUE(r.motion.frame(static_cast<int>(n)).isApprox(interpolate_frame(m, r.source_frame[n]), 1e-14)) << n;
  EXPECT_THROW(resample(m, TimeWarp({-1, 50}), 10), InvalidArgument);
  EXPECT_THROW(resample(m, TimeWarp({0, 199.5}), 10), InvalidArgument);
  EXPECT_THROW(interpolate_frame(m, 199.01), InvalidArgument);
}

// Round trip: a 130-frame cycle resampled to M samples, then read back at the original frame
// times from the M samples (interpolate_frame on the resampled motion). Reports the worst and
// RMS joint-rotation error and the worst end-site position error.
struct RoundTrip {
  double max_rotation_deg = 0, rms_rotation_deg = 0, max_position_mm = 0;
};

RoundTrip round_trip(const Motion& m, int samples) {
  const int last = m.num_frames() - 1;
  const ResampledMotion r = resample(m, 0, last, samples);
  const Kinematics fk(m.skeleton);
  RoundTrip out;
  double sum = 0;
  int count = 0;
  for (int f = 0; f <= last; ++f) {
    const double back = static_cast<double>(f) / last * (samples - 1);
    const Eigen::VectorXd q = interpolate_frame(r.motion, back);
    const Eigen::VectorXd q0 = m.frame(f);
    for (const Joint& j : m.skeleton.joints()) {
      if (j.composition.empty()) continue;
      const double e = rotation_distance(joint_dof_rotation(j, q.data() + j.first_dof),
                                         joint_dof_rotation(j, q0.data() + j.first_dof)) / kDeg;
      out.max_rotation_deg = std::max(out.max_rotation_deg, e);
      sum += e * e;
      ++count;
    }
    const Eigen::Matrix3Xd p = fk.positions(q), p0 = fk.positions(q0);
    out.max_position_mm = std::max(out.max_position_mm, (p - p0).colwise().norm().maxCoeff());
  }
  out.rms_rotation_deg = std::sqrt(sum / count);
  return out;
}

TEST(Resample, RoundTripErrorFigures) {
  const Motion m = make_motion(131, 21);
  const RoundTrip m33 = round_trip(m, 33), m100 = round_trip(m, 100);
  std::printf("[ figures  ] round trip 131 -> 33 -> 131 frames: max %.4f deg, rms %.4f deg, max %.3f mm\n",
              m33.max_rotation_deg, m33.rms_rotation_deg, m33.max_position_mm);
  std::printf("[ figures  ] round trip 131 -> 100 -> 131 frames: max %.4f deg, rms %.4f deg, max %.3f mm\n",
              m100.max_rotation_deg, m100.rms_rotation_deg, m100.max_position_mm);
  // Sinusoids with 1 and 2 periods per cycle: chordal error ~ (pi h / T)^2 / 2 of the amplitude.
  EXPECT_LT(m33.max_rotation_deg, 0.6);
  EXPECT_LT(m100.max_rotation_deg, 0.08);
  EXPECT_LT(m100.max_rotation_deg, m33.max_rotation_deg / 5);
  EXPECT_LT(m33.max_position_mm, 10.0);
}

TEST(Resample, WalkingCycleOfTheSyntheticWalker) {
  // The cycle between two synthetic heel strikes resampled to M = 33 starts and ends at the
  // heel strike pose and passes the opposite heel strike at mu = 0.5.
  testing::WalkSpec w;
  const Motion m = testing::synthetic_walk(w);
  const std::vector<double> left = testing::synthetic_heel_strikes(w, true);
  const std::vector<double> right = testing::synthetic_heel_strikes(w, false);
  const ResampledMotion r = resample(m, left[0], left[1], 33);
  const int lhip = m.skeleton.joint(m.skeleton.require("LeftUpLeg")).first_dof + 1;
  EXPECT_NEAR(r.motion.frames(0, lhip), -w.hip_amplitude, 5e-4);  // linear between frames at a peak
  EXPECT_NEAR(r.motion.frames(32, lhip), -w.hip_amplitude, 5e-4);
  EXPECT_NEAR(r.motion.frames(16, lhip), w.hip_amplitude, 5e-4);
  EXPECT_NEAR(r.source_frame[16], right[0] > left[0] ? right[0] : right[1], 1e-9);
}

}  // namespace
}  // namespace priortrack
