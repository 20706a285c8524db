// Body proportions (body/proportions.h): segments found through the keypoints of every skeleton
// dialect, offsets rescaled exactly, lengths averaged over the sides.
#include <gtest/gtest.h>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/proportions.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

TEST(Proportions, CmuSegmentsAreTheAnatomicalBones) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  const Skeleton s = read_asf(asf);
  const SegmentMap map = segment_map(s);
  auto seg = [&](const char* joint) { return map.segment_of_joint[static_cast<size_t>(s.require(joint))]; };
  EXPECT_EQ(seg("ltibia"), static_cast<int>(BodySegment::Thigh)) << "ltibia's offset is the femur";
  EXPECT_EQ(seg("rfoot"), static_cast<int>(BodySegment::Shin)) << "rfoot's offset is the tibia";
  EXPECT_EQ(seg("lradius"), static_cast<int>(BodySegment::UpperArm));
  EXPECT_EQ(seg("lhumerus"), static_cast<int>(BodySegment::Shoulder));
  EXPECT_EQ(seg("lfemur"), static_cast<int>(BodySegment::Pelvis));
  EXPECT_EQ(map.segment_of_joint[0], -1) << "the root keeps its offset";
  for (int k = 0; k < kNumBodySegments; ++k)
    EXPECT_TRUE(map.present[static_cast<size_t>(k)]) << segment_name(static_cast<BodySegment>(k));
  EXPECT_EQ(map.paths[static_cast<size_t>(BodySegment::Thigh)], 2);
  EXPECT_EQ(map.paths[static_cast<size_t>(BodySegment::Torso)], 1);
}

TEST(Proportions, ApplyScalesEverySegmentByItsFactor) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  const Skeleton s = read_asf(asf);
  BodyProportions p;
  p.scale = 1.1;
  p.factor[static_cast<size_t>(BodySegment::Shin)] = 0.8;
  p.factor[static_cast<size_t>(BodySegment::UpperArm)] = 1.25;
  const Skeleton t = apply_proportions(s, p);
  const auto before = segment_lengths(s), after = segment_lengths(t);
  for (int k = 0; k < kNumBodySegments; ++k) {
    ASSERT_GT(before[static_cast<size_t>(k)], 0) << segment_name(static_cast<BodySegment>(k));
    EXPECT_NEAR(after[static_cast<size_t>(k)] / before[static_cast<size_t>(k)], 1.1 * p.factor[static_cast<size_t>(k)], 1e-12)
        << segment_name(static_cast<BodySegment>(k));
  }
  EXPECT_EQ(t.joint(0).offset, s.joint(0).offset) << "root offset is a world position";
  EXPECT_EQ(t.num_dofs(), s.num_dofs());
  // Joints outside every segment (fingers) follow the global scale only.
  const int finger = s.require("lfingers");
  EXPECT_LT(segment_map(s).segment_of_joint[static_cast<size_t>(finger)], 0);
  EXPECT_NEAR(t.joint(finger).offset.norm(), 1.1 * s.joint(finger).offset.norm(), 1e-9);
  EXPECT_FALSE(p.is_identity());
  EXPECT_TRUE(BodyProportions{}.is_identity());
}

TEST(Proportions, ICloneSkeletonHasTheSameSegments) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/02/002_01.bvh");
  const Motion m = read_bvh(bvh);
  const SegmentMap map = segment_map(m.skeleton);
  for (int k = 0; k < kNumBodySegments; ++k)
    EXPECT_TRUE(map.present[static_cast<size_t>(k)]) << "iClone " << segment_name(static_cast<BodySegment>(k));
  const auto len = segment_lengths(m.skeleton);
  // An adult's shin and thigh are 300-550 mm.
  EXPECT_GT(len[static_cast<size_t>(BodySegment::Shin)], 300);
  EXPECT_LT(len[static_cast<size_t>(BodySegment::Shin)], 550);
  EXPECT_GT(len[static_cast<size_t>(BodySegment::Thigh)], 300);
  EXPECT_LT(len[static_cast<size_t>(BodySegment::Thigh)], 550);
}

}  // namespace
}  // namespace priortrack
