#include <gtest/gtest.h>

#include "priortrack/body/kinematics.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

// Max distance between joints of the same name, over all frames (mm).
double max_position_difference(const Motion& a, const Motion& b) {
  const Kinematics fa(a.skeleton), fb(b.skeleton);
  double worst = 0.0;
  for (int f = 0; f < a.num_frames(); ++f) {
    const Eigen::Matrix3Xd pa = fa.positions(a.frame(f)), pb = fb.positions(b.frame(f));
    for (int j = 0; j < b.skeleton.num_joints(); ++j) {
      const int ja = a.skeleton.require(b.skeleton.joint(j).name);
      worst = std::max(worst, (pa.col(ja) - pb.col(j)).norm());
    }
  }
  return worst;
}

TEST(CanonicalRoot, CollapsesBoneRootKeepingPositions) {
  PRIORTRACK_DATA_OR_SKIP(file, "cmu-bvh-iclone/02/002_01.bvh");
  const Motion m = read_bvh(file);
  ASSERT_EQ(m.skeleton.joint(0).name, "RL_BoneRoot");
  EXPECT_EQ(m.skeleton.joint(body_root(m.skeleton)).name, "CC_Base_Hip");
  const Motion c = canonicalize_root(m);
  EXPECT_EQ(c.skeleton.joint(0).name, "CC_Base_Hip");
  EXPECT_EQ(c.skeleton.num_joints(), m.skeleton.num_joints() - 1);
  EXPECT_EQ(c.skeleton.joint(0).num_dofs(), 6);
  EXPECT_LT(max_position_difference(m, c), 1e-9) << "canonicalisation must not move any joint";
}

TEST(CanonicalRoot, BothIcloneLayoutsShareThePoseDofs) {
  PRIORTRACK_DATA_OR_SKIP(a_file, "cmu-bvh-iclone/02/002_01.bvh");
  PRIORTRACK_DATA_OR_SKIP(b_file, "cmu-bvh-iclone/05/005_01.bvh");
  const Motion a = canonicalize_root(read_bvh(a_file)), b = canonicalize_root(read_bvh(b_file));
  ASSERT_EQ(a.skeleton.num_dofs(), b.skeleton.num_dofs());
  for (int d = 0; d < a.skeleton.num_dofs(); ++d) EXPECT_EQ(a.skeleton.dof_name(d), b.skeleton.dof_name(d)) << d;
  // Below the root, the rest offsets are the same skeleton.
  for (int j = 1; j < a.skeleton.num_joints(); ++j)
    EXPECT_LT((a.skeleton.joint(j).offset - b.skeleton.joint(j).offset).norm(), 1e-3) << a.skeleton.joint(j).name;
}

TEST(CanonicalRoot, AsfIsUnchanged) {
  PRIORTRACK_DATA_OR_SKIP(file, "cmu/07/07_01.amc");
  const Motion m = load_motion(file.string() + ":0:5");
  EXPECT_EQ(body_root(m.skeleton), 0);
  const Motion c = canonicalize_root(m);
  EXPECT_EQ(c.frames, m.frames);
}

}  // namespace
}  // namespace priortrack
