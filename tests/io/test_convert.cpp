// Convention conversions: to_bvh_form and transfer_to_skeleton keep world positions, keep angles
// continuous, copy values bit for bit when nothing changes, and report misfits honestly.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "io/io_test_util.h"
#include "priortrack/body/rotation.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/convert.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::fixture;
using testing::max_position_error;

// A random motion on the tiny ASF skeleton: smooth, large-angle curves (up to +-170 degrees on
// 3-DOF joints, so Euler re-expression passes near gimbal lock and through wrap-arounds).
Motion random_tiny_motion(int frames, unsigned seed, double max_amplitude = 3.0) {
  const Skeleton s = read_asf(fixture("asf/tiny.asf"));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> amp(0.1, max_amplitude), phase(0, 6.28), freq(0.01, 0.08);
  Motion m;
  m.skeleton = s;
  m.frames.resize(frames, s.num_dofs());
  for (int d = 0; d < s.num_dofs(); ++d) {
    const double a = d < 3 ? 500.0 : amp(rng), p = phase(rng), w = freq(rng);
    for (int f = 0; f < frames; ++f) m.frames(f, d) = a * std::sin(w * f + p);
  }
  return m;
}

TEST(ToBvhForm, KeepsWorldPositionsForEveryOrder) {
  const Motion m = random_tiny_motion(120, 3);
  for (const char* order : {"ZXY", "ZYX", "XYZ", "YXZ", "XZY", "YZX"}) {
    const Motion b = to_bvh_form(m, order);
    std::string why;
    EXPECT_TRUE(is_bvh_compatible(b.skeleton, &why)) << order << ": " << why;
    EXPECT_EQ(b.skeleton.num_joints(), m.skeleton.num_joints());
    EXPECT_LT(max_position_error(m, b), 1e-9) << order;
  }
}

TEST(ToBvhForm, ChannelLayoutAndContinuity) {
  // Amplitudes up to 1 rad keep the ZXY middle angle away from +-90 degrees, where the outer
  // angles legitimately change fast; any step beyond the source's own speed would be a flip.
  const Motion m = random_tiny_motion(400, 5, 1.0);
  const Motion b = to_bvh_form(m, "ZXY");
  const Skeleton& s = b.skeleton;
  const Joint& root = s.joint(0);
  EXPECT_EQ(root.channels, (std::vector<Channel>{Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation,
                                                 Channel::Xrotation, Channel::Yrotation}));
  EXPECT_EQ(s.joint(s.require("hip")).num_dofs(), 3);       // no DOFs in ASF: three zero channels
  EXPECT_EQ(s.joint(s.require("foot_end")).num_dofs(), 0);  // end sites stay end sites
  for (int f = 0; f < b.num_frames(); ++f)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(b.frames(f, s.joint(s.require("hip")).first_dof + c), 0.0);
  // Continuity: the source moves < 3 * 0.08 rad per frame and DOF; a branch flip or a 2 pi wrap
  // would jump by ~pi or more.
  double worst_step = 0;
  for (int d = 0; d < s.num_dofs(); ++d) {
    const auto [j, c] = s.dof_owner(d);
    if (!is_rotation(s.joint(j).channels[static_cast<size_t>(c)])) continue;
    for (int f = 1; f < b.num_frames(); ++f) worst_step = std::max(worst_step, std::abs(b.frames(f, d) - b.frames(f - 1, d)));
  }
  EXPECT_LT(worst_step, 0.5) << "Euler angles jump between frames";
}

TEST(ToBvhForm, SpinningRootIsUnwrapped) {
  // Three full turns about the vertical: the BVH yaw must reach 6 pi, not wrap at pi.
  Motion m = random_tiny_motion(300, 8, 0.3);
  const int yaw = m.skeleton.find_dof("root.Yrotation");
  for (int f = 0; f < m.num_frames(); ++f) m.frames(f, yaw) = 6 * std::numbers::pi * f / (m.num_frames() - 1);
  for (const char* dof : {"root.Xrotation", "root.Zrotation"})
    for (int f = 0; f < m.num_frames(); ++f) m.frames(f, m.skeleton.find_dof(dof)) = 0.0;
  const Motion b = to_bvh_form(m, "ZXY");  // Y is the last angle
  const int b_yaw = b.skeleton.find_dof("root.Yrotation");
  EXPECT_NEAR(b.frames(b.num_frames() - 1, b_yaw), 6 * std::numbers::pi, 1e-9);
  for (int f = 1; f < b.num_frames(); ++f) EXPECT_LT(std::abs(b.frames(f, b_yaw) - b.frames(f - 1, b_yaw)), 0.07) << "frame " << f;
  EXPECT_LT(max_position_error(m, b), 1e-9);
}

TEST(ToBvhForm, IdentityFrameWithTheSameOrderIsCopiedBitForBit) {
  const Motion m = read_bvh(fixture("bvh/cmu_motionbuilder_style.bvh"));
  const Motion b = to_bvh_form(m, "ZYX");  // the file's own order
  EXPECT_TRUE(b.frames == m.frames);
  EXPECT_THROW(to_bvh_form(m, "ZZY"), InvalidArgument);
  EXPECT_THROW(to_bvh_form(m, "AB"), InvalidArgument);
}

TEST(TransferToSkeleton, BvhFormBackToTheAsfIsExact) {
  const Motion m = random_tiny_motion(300, 11);
  const Motion b = to_bvh_form(m, "ZXY");
  double residual = -1;
  const Motion back = transfer_to_skeleton(b, m.skeleton, &residual);
  EXPECT_LT(residual, 1e-9);
  EXPECT_LT(max_position_error(m, back), 1e-9);
  // The 1- and 2-DOF ASF joints get their own values back (continuity keeps the same branch).
  for (const char* dof : {"shin.Xrotation", "foot.Xrotation", "foot.Zrotation", "thigh.Yrotation"}) {
    const int d = m.skeleton.find_dof(dof);
    EXPECT_LT((back.frames.col(d) - m.frames.col(d)).cwiseAbs().maxCoeff(), 1e-9) << dof;
  }
}

TEST(TransferToSkeleton, SameSkeletonIsCopied) {
  const Motion m = random_tiny_motion(10, 2);
  double residual = -1;
  const Motion t = transfer_to_skeleton(m, m.skeleton, &residual);
  EXPECT_TRUE(t.frames == m.frames);
  EXPECT_EQ(residual, 0.0);
}

TEST(TransferToSkeleton, UnrepresentableRotationReportsItsResidual) {
  // BVH-form 3-DOF knee rotation onto the 1-DOF ASF shin: the twist cannot be represented.
  Motion m = random_tiny_motion(20, 9);
  Motion b = to_bvh_form(m, "ZXY");
  const int knee_z = b.skeleton.find_dof("shin.Zrotation");
  for (int f = 0; f < b.num_frames(); ++f) b.frames(f, knee_z) += 0.3;
  double residual = 0;
  const Motion back = transfer_to_skeleton(b, m.skeleton, &residual);
  EXPECT_GT(residual, 0.2);
  EXPECT_LT(residual, 0.6);
  EXPECT_EQ(back.num_frames(), 20);
}

TEST(TransferToSkeleton, RootTranslationAbsorbsOffsetDifferences) {
  Motion m = random_tiny_motion(5, 4);
  Skeleton target = m.skeleton;
  target.mutable_joint(0).offset = Eigen::Vector3d(10, -20, 30);
  const Motion t = transfer_to_skeleton(m, target);
  EXPECT_LT(max_position_error(m, t), 1e-9);
}

TEST(TransferToSkeleton, MissingOrReparentedJointsAreRejected) {
  const Motion m = random_tiny_motion(3, 1);
  Skeleton other;
  other.name = "other";
  Joint r;
  r.name = "root";
  r.channels = {Channel::Xrotation};
  other.add_joint(r);
  Joint extra;
  extra.name = "not_in_source";
  extra.parent = 0;
  extra.channels = {Channel::Zrotation};
  other.add_joint(extra);
  try {
    transfer_to_skeleton(m, other);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("not_in_source"), std::string::npos) << e.what();
  }
  Skeleton reparented;
  reparented.name = "reparented";
  reparented.add_joint(r);
  Joint shin;
  shin.name = "shin";  // parent 'thigh' in the source
  shin.parent = 0;
  shin.channels = {Channel::Xrotation};
  reparented.add_joint(shin);
  EXPECT_THROW(transfer_to_skeleton(m, reparented), InvalidArgument);
}

TEST(TransferToSkeleton, CmuStyleBvhOntoItsAsfLayout) {
  // The MotionBuilder-style layout is the ASF layout renamed; written as ASF it takes the BVH
  // motion exactly (identity axes, ZYX BVH channels -> "dof rx ry rz").
  const Motion bvh = read_bvh(fixture("bvh/cmu_motionbuilder_style.bvh"));
  const Skeleton asf = parse_asf(format_asf(bvh.skeleton), "from_bvh.asf");
  double residual = -1;
  const Motion a = transfer_to_skeleton(bvh, asf, &residual);
  EXPECT_LT(residual, 1e-12);
  EXPECT_LT(max_position_error(bvh, a), 1e-8);
  const Motion again = parse_amc(format_amc(a), asf, "from_bvh.amc", bvh.frame_time);
  EXPECT_LT(max_position_error(bvh, again), 1e-6);
}

TEST(ToBvhForm, BvhFormOfAnAsfLayoutIsWritableAsAsf) {
  // ZXY channels compose as Rz Rx Ry, so the ASF writer lists them "dof ry rx rz" and the AMC
  // values in that order; reading both back must give the same poses.
  const Motion m = random_tiny_motion(50, 12);
  const Motion b = to_bvh_form(m, "ZXY");
  std::string why;
  ASSERT_TRUE(is_asf_compatible(b.skeleton, &why)) << why;
  const std::string asf = format_asf(b.skeleton);
  EXPECT_NE(asf.find("dof ry rx rz"), std::string::npos) << asf;
  const Skeleton s = parse_asf(asf, "bvh_form.asf");
  const Motion back = parse_amc(format_amc(b), s, "bvh_form.amc");
  EXPECT_LT(max_position_error(m, back), 1e-6);
}

}  // namespace
}  // namespace priortrack
