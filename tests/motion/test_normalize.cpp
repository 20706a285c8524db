// Size and speed normalisation (thesis 4.5.2.1, 4.5.4.1): leg length, hip height, up axis from
// the frames, root translation scaling, walking speed and its normalisations.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "priortrack/core/error.h"
#include "priortrack/motion/normalize.h"
#include "test_cycles_walk.h"

namespace priortrack {
namespace {

using testing::synthetic_walk;
using testing::WalkSpec;

TEST(Normalize, LegLengthIsTheHipToAnkleChain) {
  WalkSpec w;
  w.thigh_mm = 410;
  w.shank_mm = 395;
  const LegLength l = leg_length(testing::synthetic_walker_skeleton(w));
  EXPECT_DOUBLE_EQ(l.left_mm, 805);
  EXPECT_DOUBLE_EQ(l.right_mm, 805);
  EXPECT_DOUBLE_EQ(l.mean_mm, 805);
  // Unequal legs are averaged.
  Skeleton s = testing::synthetic_walker_skeleton(w);
  s.mutable_joint(s.require("RightFoot")).offset = Eigen::Vector3d(0, -300, 0);
  const LegLength u = leg_length(s);
  EXPECT_DOUBLE_EQ(u.right_mm, 710);
  EXPECT_DOUBLE_EQ(u.mean_mm, 757.5);
}

TEST(Normalize, LegLengthNeedsLegs) {
  Skeleton s;
  s.name = "stick";
  Joint j;
  j.name = "pelvis";
  s.add_joint(j);
  try {
    leg_length(s);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("stick"), std::string::npos) << e.what();
  }
}

TEST(Normalize, HipHeightAboveTheLowestFootPoint) {
  WalkSpec w;
  const Skeleton s = testing::synthetic_walker_skeleton(w);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(s.num_dofs());
  // Rest pose: hips 60 mm below the root, feet: ankle - 60 (toe) -> the toe is lowest.
  EXPECT_NEAR(hip_height(s, rest, Eigen::Vector3d::UnitY()), w.thigh_mm + w.shank_mm + 60, 1e-9);
  EXPECT_THROW(hip_height(s, rest, Eigen::Vector3d(0, 2, 0)), InvalidArgument);
}

TEST(Normalize, UpAxisFromTheFrames) {
  WalkSpec w;
  EXPECT_TRUE(detect_up_axis(synthetic_walk(w)).isApprox(Eigen::Vector3d::UnitY()));
  w.world_R_body = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Motion z_up = synthetic_walk(w);
  EXPECT_TRUE(detect_up_axis(z_up).isApprox(Eigen::Vector3d::UnitZ()));
  // Upside-down world: -y.
  w.world_R_body = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(detect_up_axis(synthetic_walk(w)).isApprox(-Eigen::Vector3d::UnitY()));
  // A range, and an empty range (rest pose, which is y up for this skeleton).
  EXPECT_TRUE(detect_up_axis(z_up, 10, 20).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(detect_up_axis(z_up, 5, 5).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(Normalize, RootTranslationScalesAndRoundTrips) {
  WalkSpec w;
  const Motion m = synthetic_walk(w);
  const double leg = leg_length(m.skeleton).mean_mm;
  const Motion n = normalize_root_translation(m, leg);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(n.frames(50, c), m.frames(50, c) / leg, 1e-12);
  // Rotations are untouched.
  EXPECT_TRUE((n.frames.rightCols(m.frames.cols() - 3).array() == m.frames.rightCols(m.frames.cols() - 3).array()).all());
  const Motion back = denormalize_root_translation(n, leg);
  EXPECT_LT((back.frames - m.frames).cwiseAbs().maxCoeff(), 1e-9);
  // Animating a taller subject (thesis 4.5.4.1): translations scale with the new leg length.
  const Motion tall = denormalize_root_translation(n, 1.2 * leg);
  EXPECT_NEAR(tall.frames(90, 2), 1.2 * m.frames(90, 2), 1e-9);
  EXPECT_THROW(normalize_root_translation(m, 0), InvalidArgument);
  EXPECT_THROW(denormalize_root_translation(m, -3), InvalidArgument);
  EXPECT_THROW(scale_root_translation(m, std::nan("")), InvalidArgument);
}

TEST(Normalize, WalkingSpeedAndItsNormalisations) {
  WalkSpec w;
  w.speed_mm_s = 1400;
  w.heading = 0.4;
  const Motion m = synthetic_walk(w);
  const double leg = leg_length(m.skeleton).mean_mm;
  // Fractional frame positions; the pelvis moves at a constant horizontal velocity.
  const double start = 20.25, end = start + w.period_s * w.fps;
  const WalkingSpeed v = walking_speed(m, start, end, Eigen::Vector3d::UnitY(), leg);
  EXPECT_NEAR(v.speed_mm_per_s, 1400, 1e-6);
  EXPECT_NEAR(v.duration_s, w.period_s, 1e-12);
  EXPECT_NEAR(v.displacement_mm, 1400 * w.period_s, 1e-6);
  EXPECT_NEAR(v.normalized, 1400 / leg, 1e-9);
  const WalkingSpeed f = walking_speed(m, start, end, Eigen::Vector3d::UnitY(), leg, SpeedNormalization::Froude);
  EXPECT_NEAR(f.normalized, 1400 / std::sqrt(9806.65 * leg), 1e-9);
  EXPECT_NEAR(normalize_speed(1000, 800), 1.25, 1e-15);
  EXPECT_THROW(normalize_speed(1000, 0), InvalidArgument);
  EXPECT_THROW(walking_speed(m, 50, 40, Eigen::Vector3d::UnitY(), leg), InvalidArgument);
  EXPECT_THROW(walking_speed(m, 0, m.num_frames(), Eigen::Vector3d::UnitY(), leg), InvalidArgument);
}

TEST(Normalize, WalkingSpeedIgnoresVerticalMotionAndIsZeroOnATreadmill) {
  WalkSpec w;
  w.world_R_body = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Motion m = synthetic_walk(w);
  // A quarter bob period apart: the pelvis moves vertically by the bob, which must not count.
  const double start = 10, end = 10 + w.period_s * w.fps / 4;
  const WalkingSpeed v = walking_speed(m, start, end, Eigen::Vector3d::UnitZ(), 900);
  EXPECT_NEAR(v.speed_mm_per_s, w.speed_mm_s, 1e-6);
  w.speed_mm_s = 0;
  EXPECT_NEAR(walking_speed(synthetic_walk(w), start, end, Eigen::Vector3d::UnitZ(), 900).speed_mm_per_s, 0, 1e-9);
}

}  // namespace
}  // namespace priortrack
