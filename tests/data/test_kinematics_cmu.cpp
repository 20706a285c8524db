// Kinematics and camera checks on the real skeletons: CMU ASF subjects 07, 35, 49 and the
// iClone BVH retargets (RL_BoneRoot and CC_Base_Hip layouts), read through io/asf_amc.h and
// io/bvh.h from PRIORTRACK_DATA.
//
#include <gtest/gtest.h>


#include <random>

#include "body/test_kinematics_skeletons.h"
#include "priortrack/body/camera.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

Eigen::VectorXd stacked(const Kinematics& fk, const Eigen::VectorXd& q) {
  const Eigen::Matrix3Xd p = fk.positions(q);
  return Eigen::Map<const Eigen::VectorXd>(p.data(), p.size());
}

void check_dof_jacobian(const Motion& m, const std::vector<int>& frames, unsigned seed, const std::string& what) {
  const Kinematics fk(m.skeleton);
  FkWorkspace ws;
  std::mt19937 rng(seed);
  std::vector<Eigen::VectorXd> poses;
  for (int t : frames) poses.push_back(m.frame(t));
  poses.push_back(testing::random_dofs(m.skeleton, rng));  // far from the data as well
  for (size_t i = 0; i < poses.size(); ++i) {
    Eigen::MatrixXd J;
    fk.positions_and_jacobian(poses[i], fk.all_joints(), &ws, nullptr, &J);
    const Eigen::MatrixXd N = testing::numeric_jacobian([&](const Eigen::VectorXd& x) { return stacked(fk, x); }, poses[i]);
    EXPECT_TRUE(testing::jacobians_match(J, N, 1e-6, what + " pose " + std::to_string(i)));
  }
  // The thesis9 subset gives the same rows as the full Jacobian.
  std::vector<int> subset;
  for (int j : map_keypoints_to_joints(m.skeleton, thesis9()))
    if (j >= 0) subset.push_back(j);
  ASSERT_FALSE(subset.empty()) << what;
  Eigen::MatrixXd full, part;
  fk.positions_and_jacobian(poses[0], fk.all_joints(), &ws, nullptr, &full);
  fk.positions_and_jacobian(poses[0], subset, &ws, nullptr, &part);
  for (size_t i = 0; i < subset.size(); ++i)
    EXPECT_LT((part.middleRows<3>(3 * static_cast<Eigen::Index>(i)) - full.middleRows<3>(3 * subset[i])).norm(), 1e-9) << what;
}

TEST(KinematicsCmu, DofJacobianOnAsfSkeletons) {
  for (const char* subject : {"07", "35", "49"}) {
    const std::string dir = std::string("cmu/") + subject + "/";
    PRIORTRACK_DATA_OR_SKIP(asf, dir + subject + ".asf");
    const Skeleton s = read_asf(asf);
    const std::string amc_name = std::string(subject) + (std::string(subject) == "49" ? "_18.amc" : "_01.amc");
    PRIORTRACK_DATA_OR_SKIP(amc, dir + amc_name);
    const Motion m = read_amc(amc, s);
    check_dof_jacobian(m, {0, m.num_frames() / 2, m.num_frames() - 1}, 61, std::string(subject) + ".asf");
  }
}

TEST(KinematicsCmu, DofJacobianOnIcloneBvh) {
  for (const char* file : {"cmu-bvh-iclone/02/002_01.bvh", "cmu-bvh-iclone/03/003_01.bvh"}) {
    PRIORTRACK_DATA_OR_SKIP(path, file);
    const Motion m = read_bvh(path);
    check_dof_jacobian(m, {0, m.num_frames() / 2}, 62, file);
  }
}

TEST(CameraCmu, UpAxisOfRealSkeletons) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  EXPECT_EQ(estimate_up_axis(read_asf(asf)), Eigen::Vector3d::UnitY()) << "CMU ASF is Y-up";
  // iClone files, both root layouts: the motion is Y-up (RL_BoneRoot files hold Z-up offsets
  // under a root turned by -90 deg about X). Their all-zero rest pose is not upright, so the
  // estimate is taken on a posed frame.
  for (const char* file : {"cmu-bvh-iclone/02/002_01.bvh", "cmu-bvh-iclone/03/003_01.bvh"}) {
    PRIORTRACK_DATA_OR_SKIP(path, file);
    const Motion m = read_bvh(path);
    for (int t : {0, m.num_frames() / 2}) {
      const Eigen::VectorXd q = m.frame(t);
      EXPECT_EQ(estimate_up_axis(m.skeleton, &q), Eigen::Vector3d::UnitY()) << file << " frame " << t;
    }
  }
}

void check_synthetic_camera(const Motion& m, const Eigen::Vector3d& up, const std::string& what) {
  const Kinematics fk(m.skeleton);
  const int n = m.skeleton.num_joints();
  Eigen::Matrix3Xd all(3, static_cast<Eigen::Index>(m.num_frames()) * n);
  for (int t = 0; t < m.num_frames(); ++t) all.middleCols(static_cast<Eigen::Index>(t) * n, n) = fk.positions(m.frame(t));
  SyntheticCameraOptions o;
  o.up = up;
  o.facing = estimate_facing(m.skeleton, all.leftCols(n), up);
  SyntheticCameraSummary summary;
  const PinholeCamera cam = synthetic_camera(all, n, all.col(0), o, &summary);
  EXPECT_LT((cam.project(all.col(0)) - Eigen::Vector2d(320, 240)).norm(), 1e-9) << what;
  for (Eigen::Index i = 0; i < all.cols(); ++i) {
    ASSERT_TRUE(cam.in_front(all.col(i))) << what;
    ASSERT_TRUE(cam.in_image(cam.project(all.col(i)), o.margin_px - 1e-6)) << what << " column " << i;
  }
  EXPECT_NEAR(summary.min_margin_px, o.margin_px, 1e-6) << what;
  EXPECT_NEAR(cam.view_direction_world().dot(up), 0.0, 1e-12) << what;
  EXPECT_EQ(summary.basis, SyntheticCameraSummary::Basis::Travel) << what << ": a walk travels";
  // A walk travels roughly along the facing: the camera looks at the body's side.
  ASSERT_TRUE(o.facing.has_value()) << what;
  EXPECT_LT(std::abs(cam.view_direction_world().dot(*o.facing)), 0.5) << what;
}

TEST(CameraCmu, SyntheticCameraOnWalks) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_01.amc");
  check_synthetic_camera(read_amc(amc, read_asf(asf)), Eigen::Vector3d::UnitY(), "07_01");
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/07/007_01.bvh");
  const Motion b = read_bvh(bvh);
  const Eigen::VectorXd b0 = b.frame(0);
  check_synthetic_camera(b.slice(1, b.num_frames()), estimate_up_axis(b.skeleton, &b0), "007_01");
}

}  // namespace
}  // namespace priortrack
