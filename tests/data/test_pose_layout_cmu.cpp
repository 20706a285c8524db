// Pose layouts on real CMU motions (07_01 walk on the 07 ASF skeleton, an iClone BVH walk):
// constant channels found, every angular parameterization round-trips the poses, encodings are
// continuous, and the decode Jacobian chains to the thesis9 joint positions.
//
#include <gtest/gtest.h>


#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "priortrack/motion/pose_layout.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

const Parameterization kAngular[] = {Parameterization::Euler, Parameterization::Quaternion, Parameterization::ExpMap,
                                     Parameterization::CosSin};

void check_layouts(const Motion& m, const std::string& what) {
  const Kinematics fk(m.skeleton);
  std::vector<int> joints;
  for (int j : map_keypoints_to_joints(m.skeleton, thesis9()))
    if (j >= 0) joints.push_back(j);
  for (Parameterization p : kAngular) {
    const std::string name = what + " " + std::string(parameterization_name(p));
    PoseLayoutOptions options;
    options.parameterization = p;
    PoseLayout layout(m.skeleton, options);
    const Eigen::MatrixXd full = layout.encode_full(m);
    layout.fit(full);
    EXPECT_LT(layout.size(), layout.full_size()) << name << ": real data has constant entries";
    const Eigen::MatrixXd Y = layout.encode(m);
    // Continuity: no entry jumps between consecutive frames by more than a walk's motion allows.
    double worst = 0;
    for (Eigen::Index t = 1; t < Y.rows(); ++t) worst = std::max(worst, (Y.row(t) - Y.row(t - 1)).cwiseAbs().maxCoeff());
    EXPECT_LT(worst, 0.5) << name;
    // Round trip through the reduced vector keeps every joint position, up to the entries
    // dropped as constant: they vary by up to kConstantTolerance (1e-6 rad; iClone files carry
    // such jitter on helper bones) over lever arms below 2 m, i.e. at most ~2e-3 mm.
    const FrameMatrix back = layout.decode_rows(Y, m.frame(0));
    for (int t = 0; t < m.num_frames(); t += 11) {
      Eigen::VectorXd expected = m.frame(t);
      const int root_dofs = m.skeleton.joint(0).num_dofs();
      expected.head(root_dofs) = m.frame(0).head(root_dofs);
      EXPECT_LT((fk.positions(back.row(t).transpose()) - fk.positions(expected)).cwiseAbs().maxCoeff(), 5e-3)
          << name << " frame " << t;
    }
    // d thesis9 positions / d y, against central differences through decode().
    std::vector<JointState> states;
    std::vector<JointGenerator> gens;
    FkWorkspace ws;
    const int t = m.num_frames() / 3;
    const Eigen::VectorXd y = Y.row(t).transpose(), templ = m.frame(t);
    layout.decode_with_jacobian(y, templ, &states, &gens);
    Eigen::MatrixXd J;
    fk.positions_and_jacobian(states, gens, layout.size(), joints, &ws, nullptr, &J);
    const Eigen::MatrixXd N = testing::numeric_jacobian(
        [&](const Eigen::VectorXd& x) {
          const Eigen::Matrix3Xd all = fk.positions(layout.decode(x, templ));
          Eigen::VectorXd out(3 * static_cast<Eigen::Index>(joints.size()));
          for (size_t i = 0; i < joints.size(); ++i) out.segment<3>(3 * static_cast<Eigen::Index>(i)) = all.col(joints[i]);
          return out;
        },
        y);
    EXPECT_TRUE(testing::jacobians_match(J, N, 1e-6, name + " decode Jacobian"));
    // The layout survives serialization.
    const PoseLayout restored = PoseLayout::from_json_string(layout.to_json_string(), m.skeleton, name);
    EXPECT_TRUE(restored.encode(m) == Y) << name;
  }
}

TEST(PoseLayoutCmu, AsfWalk) {
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_01.amc");
  const Motion m = read_amc(amc, read_asf(asf));
  check_layouts(m, "07_01");
  // ASF 1-DOF joints: exp-map keeps one component (thesis 7.1.1: constants removed).
  PoseLayoutOptions options;
  PoseLayout layout(m.skeleton, options);
  layout.fit(layout.encode_full(m));
  EXPECT_GE(layout.find("ltibia.ex"), 0);
  EXPECT_EQ(layout.find("ltibia.ey"), -1);
  EXPECT_EQ(layout.find("ltibia.ez"), -1);
}

TEST(PoseLayoutCmu, IcloneBvhWalk) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/05/005_01.bvh");
  const Motion m = read_bvh(bvh);
  check_layouts(m.slice(1, std::min(m.num_frames(), 120)), "005_01");  // frame 0 is an added T-pose
}

}  // namespace
}  // namespace priortrack
