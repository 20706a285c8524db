// Forward kinematics and its Jacobians (body/kinematics.h) on hand-built skeletons that
// mimic the ASF and BVH conventions (tests/body/test_kinematics_skeletons.h).
#include <gtest/gtest.h>

#include <random>

#include "body/test_kinematics_skeletons.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::asf_like_skeleton;
using testing::bvh_like_skeleton;
using testing::jacobians_match;
using testing::numeric_jacobian;
using testing::random_dofs;

// Relative tolerance of the analytic-vs-central-difference comparisons (brief: < 1e-6).
constexpr double kJacobianTol = 1e-6;

// (K.1)/(K.2) written out with Eigen transforms, independently of the library's loop.
std::vector<Eigen::Isometry3d> reference_fk(const Skeleton& s, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> out(static_cast<size_t>(s.num_joints()));
  for (int j = 0; j < s.num_joints(); ++j) {
    const Joint& jt = s.joint(j);
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (int c : jt.composition) r = r * axis_rotation(channel_axis(jt.channels[static_cast<size_t>(c)]), q[jt.first_dof + c]);
    Eigen::Vector3d t = jt.offset;
    for (int c = 0; c < jt.num_dofs(); ++c)
      if (!is_rotation(jt.channels[static_cast<size_t>(c)])) t[channel_axis(jt.channels[static_cast<size_t>(c)])] += q[jt.first_dof + c];
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.translate(t);
    local.rotate(Eigen::Matrix3d(jt.dof_frame * r * jt.dof_frame.transpose()));
    out[static_cast<size_t>(j)] = jt.parent < 0 ? local : out[static_cast<size_t>(jt.parent)] * local;
  }
  return out;
}

Eigen::VectorXd stacked_positions(const Kinematics& fk, const Eigen::VectorXd& q, const std::vector<int>& joints) {
  const Eigen::Matrix3Xd all = fk.positions(q);
  Eigen::VectorXd out(3 * static_cast<Eigen::Index>(joints.size()));
  for (size_t i = 0; i < joints.size(); ++i) out.segment<3>(3 * static_cast<Eigen::Index>(i)) = all.col(joints[i]);
  return out;
}

class KinematicsBothConventions : public ::testing::TestWithParam<const char*> {
 protected:
  Skeleton make() const { return std::string(GetParam()) == "asf" ? asf_like_skeleton() : bvh_like_skeleton(); }
};

TEST_P(KinematicsBothConventions, ForwardMatchesExplicitComposition) {
  const Skeleton s = make();
  const Kinematics fk(s);
  std::mt19937 rng(11);
  FkWorkspace ws;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_dofs(s, rng);
    const auto ref = reference_fk(s, q);
    std::vector<Eigen::Isometry3d> world_T_joint;
    fk.forward(q, &world_T_joint);
    Eigen::Matrix3Xd p;
    fk.positions(q, fk.all_joints(), &ws, &p);
    for (int j = 0; j < s.num_joints(); ++j) {
      const auto ju = static_cast<size_t>(j);
      EXPECT_LT((world_T_joint[ju].matrix() - ref[ju].matrix()).norm(), 1e-9) << s.name << " trial " << trial << " joint " << j;
      EXPECT_LT((p.col(j) - ref[ju].translation()).norm(), 1e-9) << s.name << " trial " << trial << " joint " << j;
      EXPECT_LT((ws.world_R_joint[ju] - ref[ju].linear()).norm(), 1e-12) << s.name << " joint " << j;
      // A_j = world_R_parent * C_j (K.3).
      const Eigen::Matrix3d parent_R = s.joint(j).parent < 0
                                           ? Eigen::Matrix3d(Eigen::Matrix3d::Identity())
                                           : Eigen::Matrix3d(ref[static_cast<size_t>(s.joint(j).parent)].linear());
      EXPECT_LT((ws.world_R_dof[ju] - parent_R * s.joint(j).dof_frame).norm(), 1e-12) << s.name << " joint " << j;
    }
    EXPECT_LT((fk.positions(q) - p).norm(), 1e-9);
  }
}

TEST_P(KinematicsBothConventions, DofJacobianMatchesCentralDifferences) {
  const Skeleton s = make();
  const Kinematics fk(s);
  std::mt19937 rng(12);
  FkWorkspace ws;
  const std::vector<int> joints(fk.all_joints().begin(), fk.all_joints().end());
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_dofs(s, rng);
    Eigen::Matrix3Xd p;
    Eigen::MatrixXd J;
    fk.positions_and_jacobian(q, joints, &ws, &p, &J);
    const Eigen::MatrixXd N = numeric_jacobian([&](const Eigen::VectorXd& x) { return stacked_positions(fk, x, joints); }, q);
    EXPECT_TRUE(jacobians_match(J, N, kJacobianTol, s.name + " all joints, trial " + std::to_string(trial)));
  }
}

TEST_P(KinematicsBothConventions, SubsetJacobianEqualsRowsOfFull) {
  const Skeleton s = make();
  const Kinematics fk(s);
  std::mt19937 rng(13);
  FkWorkspace ws;
  // Unordered, with a repeat and an end site; then another subset through the same workspace,
  // then the first again (the workspace caches the evaluated chain per subset).
  const std::vector<std::vector<int>> subsets = {
      {s.num_joints() - 1, 3, 0, 3}, {2, 1}, {s.num_joints() - 1, 3, 0, 3}};
  Eigen::MatrixXd full;
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = random_dofs(s, rng);
    fk.positions_and_jacobian(q, fk.all_joints(), &ws, nullptr, &full);
    for (const auto& subset : subsets) {
      Eigen::Matrix3Xd p;
      Eigen::MatrixXd J;
      fk.positions_and_jacobian(q, subset, &ws, &p, &J);
      ASSERT_EQ(J.rows(), 3 * static_cast<Eigen::Index>(subset.size()));
      const Eigen::Matrix3Xd all = fk.positions(q);
      for (size_t i = 0; i < subset.size(); ++i) {
        EXPECT_LT((J.middleRows<3>(3 * static_cast<Eigen::Index>(i)) - full.middleRows<3>(3 * subset[i])).norm(), 1e-9)
            << s.name << " subset entry " << i;
        EXPECT_LT((p.col(static_cast<Eigen::Index>(i)) - all.col(subset[i])).norm(), 1e-9) << s.name << " entry " << i;
      }
    }
  }
}

// The generalised path with the generators an Euler channel induces (w = R_a e_b, header) must
// reproduce the DOF Jacobian exactly.
TEST_P(KinematicsBothConventions, GeneralizedPathReproducesDofPath) {
  const Skeleton s = make();
  const Kinematics fk(s);
  std::mt19937 rng(14);
  FkWorkspace ws_dof, ws_gen;
  const std::vector<int> joints = {s.num_joints() - 1, 4, 2, 0};
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = random_dofs(s, rng);
    std::vector<JointState> states;
    fk.states_from_dofs(q, &states);
    std::vector<JointGenerator> gens;
    for (int j = 0; j < s.num_joints(); ++j) {
      const Joint& jt = s.joint(j);
      Eigen::Matrix3d prefix = Eigen::Matrix3d::Identity();
      for (int c : jt.composition) {
        const int axis = channel_axis(jt.channels[static_cast<size_t>(c)]);
        gens.push_back({j, jt.first_dof + c, prefix.col(axis), Eigen::Vector3d::Zero()});
        prefix = prefix * axis_rotation(axis, q[jt.first_dof + c]);
      }
      for (int c = 0; c < jt.num_dofs(); ++c)
        if (!is_rotation(jt.channels[static_cast<size_t>(c)]))
          gens.push_back({j, jt.first_dof + c, Eigen::Vector3d::Zero(),
                          Eigen::Vector3d::Unit(channel_axis(jt.channels[static_cast<size_t>(c)]))});
    }
    Eigen::Matrix3Xd p_dof, p_gen;
    Eigen::MatrixXd J_dof, J_gen;
    fk.positions_and_jacobian(q, joints, &ws_dof, &p_dof, &J_dof);
    fk.positions_and_jacobian(states, gens, s.num_dofs(), joints, &ws_gen, &p_gen, &J_gen);
    EXPECT_LT((p_dof - p_gen).norm(), 1e-9) << s.name << " trial " << trial;
    EXPECT_TRUE(jacobians_match(J_gen, J_dof, 1e-12, s.name + " generalised vs DOF, trial " + std::to_string(trial)));
    for (int j : ws_gen.evaluated)
      EXPECT_LT((ws_gen.world_R_dof[static_cast<size_t>(j)] - ws_dof.world_R_dof[static_cast<size_t>(j)]).norm(), 1e-12);
  }
}

// Generators with arbitrary omegas and velocities, several per parameter and several per joint:
// perturbing R_j -> exp([sum_k theta_k w_k]x) R_j and t_j -> t_j + sum_k theta_k v_k must move
// the targets as the analytic Jacobian says.
TEST_P(KinematicsBothConventions, GeneralizedJacobianMatchesCentralDifferences) {
  const Skeleton s = make();
  const Kinematics fk(s);
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick_joint(0, s.num_joints() - 1);
  constexpr int kParams = 7;
  std::uniform_int_distribution<int> pick_param(0, kParams - 1);
  const std::vector<int> joints(fk.all_joints().begin(), fk.all_joints().end());
  FkWorkspace ws;
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<JointState> base;
    fk.states_from_dofs(random_dofs(s, rng), &base);
    std::vector<JointGenerator> gens;
    for (int g = 0; g < 20; ++g)
      gens.push_back({pick_joint(rng), pick_param(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)),
                      100.0 * Eigen::Vector3d(u(rng), u(rng), u(rng))});
    auto perturbed = [&](const Eigen::VectorXd& theta) {
      std::vector<Eigen::Vector3d> rotvec(base.size(), Eigen::Vector3d::Zero());
      std::vector<JointState> st = base;
      for (const auto& g : gens) {
        rotvec[static_cast<size_t>(g.joint)] += theta[g.param] * g.omega;
        st[static_cast<size_t>(g.joint)].translation += theta[g.param] * g.velocity;
      }
      for (size_t j = 0; j < st.size(); ++j) st[j].dof_rotation = so3_exp(rotvec[j]) * base[j].dof_rotation;
      return st;
    };
    auto f = [&](const Eigen::VectorXd& theta) {
      FkWorkspace w;
      Eigen::Matrix3Xd p;
      fk.positions_and_jacobian(perturbed(theta), {}, kParams, joints, &w, &p, nullptr);
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(p.data(), p.size()));
    };
    Eigen::MatrixXd J;
    fk.positions_and_jacobian(base, gens, kParams, joints, &ws, nullptr, &J);
    const Eigen::MatrixXd N = numeric_jacobian(f, Eigen::VectorXd::Zero(kParams));
    EXPECT_TRUE(jacobians_match(J, N, kJacobianTol, s.name + " generators, trial " + std::to_string(trial)));
  }
}

INSTANTIATE_TEST_SUITE_P(Conventions, KinematicsBothConventions, ::testing::Values("asf", "bvh"),
                         [](const auto& info) { return std::string(info.param); });

TEST(Kinematics, RejectsBadInput) {
  const Skeleton s = asf_like_skeleton();
  const Kinematics fk(s);
  FkWorkspace ws;
  Eigen::Matrix3Xd p;
  Eigen::MatrixXd J;
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(s.num_dofs());
  const std::vector<int> bad_joint = {s.num_joints()};
  EXPECT_THROW(fk.positions_and_jacobian(Eigen::VectorXd::Zero(s.num_dofs() - 1), fk.all_joints(), &ws, &p, &J),
               InvalidArgument);
  EXPECT_THROW(fk.positions_and_jacobian(q, bad_joint, &ws, &p, &J), InvalidArgument);
  std::vector<JointState> states(static_cast<size_t>(s.num_joints()));
  const std::vector<JointGenerator> bad_param = {{1, 3, Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()}};
  EXPECT_THROW(fk.positions_and_jacobian(states, bad_param, 3, fk.all_joints(), &ws, &p, &J), InvalidArgument);
  states.pop_back();
  EXPECT_THROW(fk.forward(states, fk.all_joints(), &ws), InvalidArgument);
  try {
    fk.positions(Eigen::VectorXd::Zero(3), fk.all_joints(), &ws, &p);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("expected " + std::to_string(s.num_dofs())), std::string::npos) << e.what();
  }
}

TEST(Kinematics, OnlyAncestorsAreEvaluated) {
  const Skeleton s = asf_like_skeleton();
  const Kinematics fk(s);
  FkWorkspace ws;
  const std::vector<int> target = {s.require("ltibia")};
  Eigen::Matrix3Xd p;
  fk.positions(Eigen::VectorXd::Zero(s.num_dofs()), target, &ws, &p);
  const std::vector<int> expected = {s.require("root"), s.require("lhipjoint"), s.require("lfemur"), s.require("ltibia")};
  EXPECT_EQ(ws.evaluated, expected);
  // Rest pose: offsets accumulate in the world frame (ASF rest frames are world-aligned).
  EXPECT_LT((p.col(0) - s.rest_positions().col(target[0])).norm(), 1e-12);
}

}  // namespace
}  // namespace priortrack
