// concatenate_motions (motion/concatenate.h): each part continues where the previous ended,
// with the joint angles below the root untouched.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/concatenate.h"
#include "priortrack/motion/parameterization.h"
#include "motion_test_data.h"

namespace priortrack {
namespace {

Motion walker(int frames, double heading, Eigen::Vector3d start, unsigned seed) {
  testing::WalkerOptions o;
  o.heading = heading;
  o.start = start;
  o.seed = seed;
  return testing::walker_motion(frames, o);
}

Eigen::Matrix3d root_rotation(const Motion& m, int f) {
  Kinematics fk(m.skeleton);
  std::vector<Eigen::Isometry3d> T;
  fk.forward(m.frame(f), &T);
  return T[0].linear();
}

TEST(Concatenate, PartsContinueWhereThePreviousEnded) {
  const Motion a = walker(30, 0.3, Eigen::Vector3d(0, 0, 0), 1);
  const Motion b = walker(25, -1.2, Eigen::Vector3d(5000, 0, -3000), 2);
  const Motion c = concatenate_motions({a, b});
  ASSERT_EQ(c.num_frames(), 55);
  // Part 1 is unchanged.
  EXPECT_EQ(c.frames.topRows(30), a.frames);
  // Part 2 starts at part 1's last horizontal position, its height kept.
  EXPECT_NEAR(c.frames(30, 0), a.frames(29, 0), 1e-9);
  EXPECT_NEAR(c.frames(30, 2), a.frames(29, 2), 1e-9);
  EXPECT_NEAR(c.frames(30, 1), b.frames(0, 1), 1e-9);
  // ... facing part 1's last heading.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d h_last = heading_R_world(root_rotation(a, 29), up);
  const Eigen::Matrix3d h_first = heading_R_world(root_rotation(c, 30), up);
  EXPECT_LT((h_last - h_first).cwiseAbs().maxCoeff(), 1e-9);
  // The motion of part 2 is moved rigidly: its steps keep their length, its leg its angles.
  for (int f = 31; f < 55; ++f) {
    const double step_c = Eigen::Vector2d(c.frames(f, 0) - c.frames(f - 1, 0), c.frames(f, 2) - c.frames(f - 1, 2)).norm();
    const double step_b = Eigen::Vector2d(b.frames(f - 30, 0) - b.frames(f - 31, 0), b.frames(f - 30, 2) - b.frames(f - 31, 2)).norm();
    EXPECT_NEAR(step_c, step_b, 1e-9) << "frame " << f;
    EXPECT_EQ(c.frames(f, 6), b.frames(f - 30, 6)) << "frame " << f;
    // Relative rotation between consecutive frames is preserved.
    const Eigen::Matrix3d dc = root_rotation(c, f) * root_rotation(c, f - 1).transpose();
    const Eigen::Matrix3d db = root_rotation(b, f - 30) * root_rotation(b, f - 31).transpose();
    const Eigen::Matrix3d turn = root_rotation(c, 30) * root_rotation(b, 0).transpose();
    EXPECT_LT((dc - turn * db * turn.transpose()).cwiseAbs().maxCoeff(), 1e-9) << "frame " << f;
  }
}

TEST(Concatenate, RejectsMismatchedParts) {
  const Motion a = walker(10, 0, Eigen::Vector3d::Zero(), 1);
  Motion other_rate = a;
  other_rate.frame_time = 1.0 / 120;
  EXPECT_THROW(concatenate_motions({a, other_rate}), InvalidArgument);
  Motion other_skeleton = a;
  other_skeleton.skeleton.mutable_joint(1).name = "arm";
  EXPECT_THROW(concatenate_motions({a, other_skeleton}), InvalidArgument);
  EXPECT_THROW(concatenate_motions({}), InvalidArgument);
}

}  // namespace
}  // namespace priortrack
