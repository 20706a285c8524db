// The pose as one parameter block per joint (track/pose_pieces.h): the pieces cover the layout
// joint by joint, a keypoint's chain holds exactly the pieces of its ancestors and itself, the
// observation cost on pieces equals the whole-block cost (values and Jacobian columns) and
// passes the shared Jacobian check, and the per-piece prior blocks plus the shared latent term
// sum to PosePriorCost. The tracker-level equivalence is in test_tracker_run.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include <random>
#include <set>

#include "priortrack/body/rotation.h"
#include "priortrack/track/joint_observation_cost.h"
#include "priortrack/track/latent_term_cost.h"
#include "priortrack/track/pose_pieces.h"
#include "priortrack/track/pose_prior_cost.h"
#include "support/cost_jacobians.h"
#include "support/test_support.h"
#include "track_fixture.h"

namespace priortrack {
namespace {

using testing::random_vector;

TEST(PosePieces, OneBlockPerJointAndItsChains) {
  const testing::TrackFixture f = testing::make_track_fixture();
  const auto pieces = costs::PosePieces::from_layout(*f.layout);
  ASSERT_TRUE(pieces.has_value()) << "exp-map layout of " << f.skeleton.name;
  int next = 0;
  std::set<int> joints;
  for (int p = 0; p < pieces->num_pieces(); ++p) {
    EXPECT_EQ(pieces->offset[static_cast<size_t>(p)], next) << "piece " << p << " is not where the previous one ends";
    next += pieces->size[static_cast<size_t>(p)];
    EXPECT_TRUE(joints.insert(pieces->joint[static_cast<size_t>(p)]).second) << "joint of piece " << p << " has two pieces";
    for (int i = pieces->offset[static_cast<size_t>(p)]; i < next; ++i)
      EXPECT_EQ(f.layout->entry(i).joint, pieces->joint[static_cast<size_t>(p)]) << "entry " << i;
  }
  EXPECT_EQ(next, f.layout->size());
  for (int j = 0; j < f.skeleton.num_joints(); ++j) {
    std::set<int> ancestors;
    for (int a = j; a >= 0; a = f.skeleton.joint(a).parent) ancestors.insert(a);
    std::set<int> expected;
    for (int p = 0; p < pieces->num_pieces(); ++p)
      if (ancestors.count(pieces->joint[static_cast<size_t>(p)])) expected.insert(p);
    const std::vector<int>& chain = pieces->chain[static_cast<size_t>(j)];
    EXPECT_EQ(std::set<int>(chain.begin(), chain.end()), expected) << "chain of joint " << f.skeleton.joint(j).name;
  }
  {
    // A keypoint of a joint the skeleton does not have is refused, naming it.
    costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
    const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
    costs::FrameKinematics kin(body, {1}, &Q);
    ceres::Problem problem;
    double z[3] = {0, 0, 0}, phi[3] = {0, 0, 0};
    Eigen::VectorXd y = f.pose->pose_mean();
    EXPECT_THROW(costs::add_on_pieces(&problem, *pieces, std::make_unique<costs::JointObservationCost>(&kin, 0, Eigen::Vector2d(1, 1), 1.0),
                                      nullptr, z, phi, y, f.skeleton.num_joints()),
                 InvalidArgument);
    EXPECT_EQ(problem.NumResidualBlocks(), 0);
  }
  // A positions layout has no per-joint pieces.
  PoseLayoutOptions po;
  po.parameterization = Parameterization::Positions;
  EXPECT_FALSE(costs::PosePieces::from_layout(PoseLayout(f.skeleton, po)).has_value());
}

TEST(PosePieces, ObservationOnPiecesEqualsTheWholeBlock) {
  const testing::TrackFixture f = testing::make_track_fixture();
  const auto pieces = costs::PosePieces::from_layout(*f.layout);
  ASSERT_TRUE(pieces.has_value());
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  std::mt19937 rng(21);
  std::vector<int> all;
  for (int j = 0; j < f.skeleton.num_joints(); ++j) all.push_back(j);
  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    const Eigen::VectorXd z = random_vector(3, rng, 300), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
    costs::FrameKinematics whole_kin(body, all, &Q);
    for (int j = 1; j < f.skeleton.num_joints(); j += 4) {
      const std::string name = "trial " + std::to_string(trial) + " joint " + f.skeleton.joint(j).name;
      const Eigen::Vector2d m(300 + j, 200 - j);
      costs::JointObservationCost whole(&whole_kin, j, m, 0.7);
      costs::FrameKinematics chain_kin(body, {j}, &Q);
      const std::vector<int> used = pieces->chain[static_cast<size_t>(j)];
      // The base is another pose: the entries off the chain must not matter.
      const Eigen::VectorXd base = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
      costs::PosePiecesCost split(std::make_unique<costs::JointObservationCost>(&chain_kin, 0, m, 0.7), 2, *pieces, used, base);
      std::vector<Eigen::VectorXd> blocks = {z, phi};
      for (int p : used) blocks.push_back(y.segment(pieces->offset[static_cast<size_t>(p)], pieces->size[static_cast<size_t>(p)]));
      ASSERT_EQ(split.parameter_block_sizes().size(), blocks.size()) << name;
      EXPECT_COST_JACOBIANS(split, blocks, 1e-6) << name;
      // Same residuals and the same Jacobian columns as the whole-block cost.
      const int D = f.layout->size();
      Eigen::Vector2d rw, rs;
      std::vector<double> Jw(2 * static_cast<size_t>(D)), Jz(6), Jp(6);
      double* jw[] = {Jz.data(), Jp.data(), Jw.data()};
      const double* pw[] = {z.data(), phi.data(), y.data()};
      ASSERT_TRUE(whole.Evaluate(pw, rw.data(), jw)) << name;
      std::vector<const double*> ps;
      std::vector<std::vector<double>> Js;
      std::vector<double*> js;
      for (const auto& b : blocks) {
        ps.push_back(b.data());
        Js.emplace_back(2 * static_cast<size_t>(b.size()));
      }
      for (auto& J : Js) js.push_back(J.data());
      ASSERT_TRUE(split.Evaluate(ps.data(), rs.data(), js.data())) << name;
      EXPECT_LT((rw - rs).cwiseAbs().maxCoeff(), 1e-9) << name;
      for (size_t k = 0; k < used.size(); ++k) {
        const int off = pieces->offset[static_cast<size_t>(used[k])], n = pieces->size[static_cast<size_t>(used[k])];
        for (int r = 0; r < 2; ++r)
          for (int c = 0; c < n; ++c)
            EXPECT_NEAR(Js[2 + k][static_cast<size_t>(r * n + c)], Jw[static_cast<size_t>(r * D + off + c)], 1e-9) << name;
      }
      // Off the chain, the whole-block Jacobian is zero: nothing is left out.
      std::vector<char> on_chain(static_cast<size_t>(D), 0);
      for (int p : used)
        for (int c = 0; c < pieces->size[static_cast<size_t>(p)]; ++c) on_chain[static_cast<size_t>(pieces->offset[static_cast<size_t>(p)] + c)] = 1;
      for (int r = 0; r < 2; ++r)
        for (int i = 0; i < D; ++i)
          if (!on_chain[static_cast<size_t>(i)]) EXPECT_EQ(Jw[static_cast<size_t>(r * D + i)], 0.0) << name << " entry " << i;
    }
  }
}

TEST(PosePieces, PriorPiecesSumToThePosePrior) {
  const testing::TrackFixture f = testing::make_track_fixture();
  const auto pieces = costs::PosePieces::from_layout(*f.layout);
  ASSERT_TRUE(pieces.has_value());
  std::mt19937 rng(22);
  const Eigen::VectorXd x = f.pose->latent_positions().row(5).transpose() + random_vector(3, rng, 0.4);
  const Eigen::VectorXd y = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
  costs::PosePrediction prediction(*f.pose);
  double sum = 0;
  for (int p = 0; p < pieces->num_pieces(); ++p) {
    const int off = pieces->offset[static_cast<size_t>(p)], n = pieces->size[static_cast<size_t>(p)];
    costs::PosePieceCost cost(&prediction, off, n);
    const Eigen::VectorXd yp = y.segment(off, n);
    EXPECT_COST_JACOBIANS(cost, {x, yp}, 1e-6) << "piece " << p;
    Eigen::VectorXd r(n);
    const double* pp[] = {x.data(), yp.data()};
    ASSERT_TRUE(cost.Evaluate(pp, r.data(), nullptr)) << "piece " << p;
    sum += r.squaredNorm();
  }
  costs::LatentTermCost latent(&prediction);
  EXPECT_COST_JACOBIANS(latent, {x}, 1e-6) << "latent term on the shared prediction";
  Eigen::VectorXd rl(4);
  const double* pl[] = {x.data()};
  ASSERT_TRUE(latent.Evaluate(pl, rl.data(), nullptr));
  sum += rl.squaredNorm();
  costs::PosePriorCost both(*f.pose);
  const int D = f.pose->pose_dim();
  Eigen::VectorXd rb(D + 4);
  const double* pb[] = {x.data(), y.data()};
  ASSERT_TRUE(both.Evaluate(pb, rb.data(), nullptr));
  EXPECT_NEAR(sum, rb.squaredNorm(), 1e-9 * rb.squaredNorm()) << "pieces + latent term vs PosePriorCost";
  EXPECT_THROW(costs::PosePieceCost(&prediction, D - 1, 2), InvalidArgument);

  // The robust prior (TrackerOptions::robust_prior_scale): each piece under a Cauchy loss,
  // rho(s) = c^2 log(1 + s / c^2), the latent term unchanged. Ceres' cost is half the sum.
  for (const double c : {0.0, 1.0, 3.0}) {
    ceres::Problem problem;
    Eigen::VectorXd xv = x, yv = y;
    costs::PosePrediction shared(*f.pose);
    costs::add_pose_prior_on_pieces(&problem, *pieces, &shared, xv.data(), yv.data(), c);
    double expected = rl.squaredNorm();
    for (int p = 0; p < pieces->num_pieces(); ++p) {
      const int off = pieces->offset[static_cast<size_t>(p)], n = pieces->size[static_cast<size_t>(p)];
      costs::PosePieceCost cost(&prediction, off, n);
      const Eigen::VectorXd yp = y.segment(off, n);
      Eigen::VectorXd r(n);
      const double* pp[] = {x.data(), yp.data()};
      ASSERT_TRUE(cost.Evaluate(pp, r.data(), nullptr));
      expected += c > 0 ? c * c * std::log1p(r.squaredNorm() / (c * c)) : r.squaredNorm();
    }
    double cost = 0;
    ASSERT_TRUE(problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr));
    EXPECT_NEAR(2 * cost, expected, 1e-9 * expected) << "robust prior scale " << c;
  }
}

}  // namespace
}  // namespace priortrack
