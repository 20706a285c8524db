// The default volumetric body (body/volume.h) on the bundled skeleton dialects: CMU ASF, the
// iClone / CC retargets and the CMU BVH fixtures get every part, and at frames of their own
// motions every keypoint lies in (or on) the body while the body stays near its bones.
#include <gtest/gtest.h>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/volume.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

void check_body(const Motion& m, const std::string& what) {
  const Eigen::VectorXd frame0 = m.frame(0);
  const BodyVolume v = default_body_volume(m.skeleton, {}, &frame0);
  // Human widths: the chest 220-400 mm across, the thigh's top 100-200 mm.
  double chest = 0, thigh = 0;
  for (const Metaball& mb : v.metaballs) {
    if (mb.part == BodyPart::Torso) chest = std::max(chest, 2 * mb.radii[1]);
    if (mb.part == BodyPart::LeftThigh) thigh = std::max(thigh, 2 * mb.radii[1]);
  }
  EXPECT_GT(chest, 220.0) << what;
  EXPECT_LT(chest, 400.0) << what;
  EXPECT_GT(thigh, 100.0) << what;
  EXPECT_LT(thigh, 200.0) << what;
  const auto parts = v.part_metaballs();
  for (int b = 0; b < kNumBodyParts; ++b)
    EXPECT_FALSE(parts[static_cast<size_t>(b)].empty()) << what << ": no " << body_part_name(static_cast<BodyPart>(b));
  VolumeKinematics vk(m.skeleton, v);
  const SkeletonKeypoints kp = resolve_keypoints(m.skeleton);
  const int step = std::max(1, m.num_frames() / 5);
  for (int f = 0; f < m.num_frames(); f += step) {
    const PosedVolume& posed = vk.update(m.frame(f));
    for (Keypoint k : all_keypoints()) {
      if (!kp.has(k) || k == Keypoint::LeftEye || k == Keypoint::RightEye) continue;
      const Eigen::Vector3d p = vk.workspace().world_p_joint[static_cast<size_t>(kp[k])];
      double best = 1e300;
      for (const PosedMetaball& mb : posed.metaballs) best = std::min(best, mb.algebraic_distance(p));
      // The head keypoint is the top of the head (on the surface, d = 1) in the CMU namings.
      EXPECT_LT(best, 1.05) << what << " frame " << f << ": " << keypoint_name(k) << " outside the body";
    }
    // No metaball strays from the skeleton: every centre within 0.4 m of some joint.
    for (size_t i = 0; i < posed.metaballs.size(); ++i) {
      double nearest = 1e300;
      for (const Eigen::Vector3d& p : vk.workspace().world_p_joint) nearest = std::min(nearest, (p - posed.metaballs[i].center).norm());
      EXPECT_LT(nearest, 400.0) << what << ": metaball " << i << " (" << body_part_name(posed.metaballs[i].part) << ")";
      EXPECT_LT(posed.metaballs[i].radii.maxCoeff(), 450.0) << what << ": metaball " << i;
    }
  }
}

TEST(VolumeData, CmuAsfBody) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const Skeleton s = read_asf(asf);
  check_body(read_amc(amc, s), "cmu 07_11");
}

TEST(VolumeData, ICloneBody) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/07/007_01.bvh");
  check_body(read_bvh(bvh), "iclone 007_01");
}

TEST(VolumeData, CmuBvhFixtures) {
  for (const char* name : {"bvh/cmu_motionbuilder_style.bvh", "bvh/cmu_3dsmax_style.bvh"}) {
    const Motion m = read_bvh(testing::fixture(name));
    check_body(m, name);
  }
}

}  // namespace
}  // namespace priortrack
