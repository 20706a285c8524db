// Tests of track/evaluation.h's alignments: root-aligned, Procrustes, and the split of each error
// into its components along and across the camera's line of sight.
#include <gtest/gtest.h>

#include <cmath>

#include "priortrack/io/motion_file.h"
#include "priortrack/track/evaluation.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

// Joint `j`'s rotation DOF about `axis` (0 = X, 1 = Y, 2 = Z), -1 if it has none.
int rotation_dof(const Skeleton& s, int j, int axis) {
  for (int d = 0; d < s.num_dofs(); ++d) {
    const auto [joint, channel] = s.dof_owner(d);
    const Channel c = s.joint(joint).channels[static_cast<size_t>(channel)];
    if (joint == j && is_rotation(c) && channel_axis(c) == axis) return d;
  }
  return -1;
}

struct Case {
  Motion truth;
  ObservationSequence obs;  // only the camera is used: far away on -Z, looking along +Z
  Case() {
    truth = load_motion(testing::fixture("bvh/cmu_motionbuilder_style.bvh").string()).slice(0, 6);
    obs.camera.camera_R_world.setIdentity();
    obs.camera.camera_t_world = Eigen::Vector3d(0, 0, 1e6);  // centre at z = -1e6 mm: parallel lines of sight
  }
  Motion rotated(int axis, double angle) const {
    Motion m = truth;
    const int d = rotation_dof(m.skeleton, 0, axis);
    EXPECT_GE(d, 0) << "the fixture's root has a rotation about axis " << axis;
    m.frames.col(d).array() += angle;
    return m;
  }
};

TEST(Evaluation, ProcrustesRemovesTheBodysOrientationAndPosition) {
  const Case c;
  Motion m = c.rotated(1, 0.4);
  m.frames.col(0).array() += 250.0;  // the root's X position, mm
  const Evaluation e = evaluate_motion(c.truth, m);
  EXPECT_GT(e.mpjpe_mm, 20.0) << "a 0.4 rad turn of the whole body is an error root-aligned";
  EXPECT_LT(e.procrustes_mm, 1e-6) << "and none after the per-frame similarity alignment";
  EXPECT_FALSE(e.depth_mm.has_value()) << "no camera, no split along the line of sight";
  // Articulation is not removed: a bent knee stays an error after the alignment.
  Motion bent = c.truth;
  const int knee = rotation_dof(bent.skeleton, bent.skeleton.find("LeftLeg"), 0);
  ASSERT_GE(knee, 0) << "LeftLeg's X rotation";
  bent.frames.col(knee).array() += 0.8;
  const Evaluation eb = evaluate_motion(c.truth, bent);
  EXPECT_GT(eb.procrustes_mm, 0.2 * eb.mpjpe_mm) << "root-aligned " << eb.mpjpe_mm << " mm, Procrustes " << eb.procrustes_mm;
}

TEST(Evaluation, ErrorsSplitAlongAndAcrossTheLineOfSight) {
  const Case c;
  EvaluationOptions eo;
  eo.observations = &c.obs;
  // A turn about the optical axis (Z) moves every joint across the lines of sight.
  const Evaluation roll = evaluate_motion(c.truth, c.rotated(2, 0.3), eo);
  ASSERT_TRUE(roll.depth_mm && roll.image_plane_mm);
  EXPECT_LT(*roll.depth_mm, 1e-3 * roll.mpjpe_mm) << "roll: along " << *roll.depth_mm << " mm";
  EXPECT_NEAR(*roll.image_plane_mm, roll.mpjpe_mm, 1e-3 * roll.mpjpe_mm) << "roll: across";
  // A small turn about the vertical (Y) of a T-pose seen from the front moves the arms and hips
  // mostly along the lines of sight.
  const Evaluation yaw = evaluate_motion(c.truth, c.rotated(1, 0.05), eo);
  EXPECT_GT(*yaw.depth_mm, 0.8 * yaw.mpjpe_mm) << "yaw: along " << *yaw.depth_mm << " of " << yaw.mpjpe_mm << " mm";
  EXPECT_LT(*yaw.image_plane_mm, 0.5 * yaw.mpjpe_mm) << "yaw: across";
  ASSERT_EQ(yaw.per_joint_depth_mm.size(), yaw.joints.size());
  for (size_t k = 0; k < yaw.joints.size(); ++k)
    EXPECT_LE(yaw.per_joint_depth_mm[k], yaw.per_joint_mm[k] + 1e-9) << yaw.joints[k] << ": a component is no longer than the error";
  // The same motion as the truth: every figure is zero.
  const Evaluation same = evaluate_motion(c.truth, c.truth, eo);
  EXPECT_LT(same.mpjpe_mm + same.procrustes_mm + *same.depth_mm + *same.image_plane_mm, 1e-6);
}

}  // namespace
}  // namespace priortrack
