// Every residual block of the tracking objective against central differences, column by
// column (EXPECT_COST_JACOBIANS, tests/support/cost_jacobians.h), on the 07 CMU skeleton when
// the data are there and on the
// tiny ASF fixture otherwise, with a GP prior learned-shape but random (fixed seed).
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "priortrack/track/body_model.h"
#include "priortrack/track/dynamics_window_cost.h"
#include "priortrack/track/joint_limit_cost.h"
#include "priortrack/track/joint_observation_cost.h"
#include "priortrack/track/latent_term_cost.h"
#include "priortrack/track/orientation_smoothness_cost.h"
#include "priortrack/track/pose_prior_cost.h"
#include "priortrack/track/pose_reconstruction_cost.h"
#include "priortrack/track/root_direction_cost.h"
#include "priortrack/track/second_difference_cost.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/io/asf_amc.h"
#include "support/cost_jacobians.h"
#include "support/test_support.h"
#include "track_fixture.h"

namespace priortrack {
namespace {

using testing::random_vector;
using testing::kPi;

struct CostFixture : testing::TrackFixture {
  std::vector<int> joints;
};

CostFixture make_cost_fixture() {
  CostFixture f;
  static_cast<testing::TrackFixture&>(f) = testing::make_track_fixture();
  for (int j = 0; j < f.skeleton.num_joints(); j += 3) f.joints.push_back(j);
  return f;
}

TEST(TrackerCosts, JointObservationFullMode) {
  CostFixture f = make_cost_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
    costs::FrameKinematics kin(body, f.joints, &Q);
    const Eigen::VectorXd z = random_vector(3, rng, 300), phi = random_vector(3, rng, 0.3);
    const Eigen::VectorXd y = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
    for (int k = 0; k < static_cast<int>(f.joints.size()); k += 2) {
      costs::JointObservationCost cost(&kin, k, Eigen::Vector2d(300, 200), 0.7);
      EXPECT_COST_JACOBIANS(cost, {z, phi, y}, 1e-6) << "observation trial " + std::to_string(trial) + " joint " + std::to_string(k);
    }
  }
}

TEST(TrackerCosts, JointObservationMeanPoseMode) {
  CostFixture f = make_cost_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, f.pose.get());
  std::mt19937 rng(12);
  const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1.0));
  costs::FrameKinematics kin(body, f.joints, &Q);
  const Eigen::VectorXd z = random_vector(3, rng, 300), phi = random_vector(3, rng, 0.3);
  const Eigen::VectorXd x = f.pose->latent_positions().row(4).transpose() + random_vector(3, rng, 0.3);
  costs::JointObservationCost cost(&kin, 1, Eigen::Vector2d(310, 250), 1.0);
  EXPECT_COST_JACOBIANS(cost, {z, phi, x}, 1e-6) << "observation mean-pose";
}

TEST(TrackerCosts, PointBehindTheCameraIsPenalisedSmoothly) {
  CostFixture f = make_cost_fixture();
  costs::BodyModel body(*f.layout, f.template_dofs, f.camera, nullptr);
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  costs::FrameKinematics kin(body, f.joints, &Q);
  Eigen::VectorXd z(3);
  z << 0, 0, -9000;  // the whole body behind the camera
  costs::JointObservationCost cost(&kin, 0, Eigen::Vector2d(320, 240), 1.0);
  EXPECT_COST_JACOBIANS(cost, {z, Eigen::VectorXd::Zero(3), f.pose->pose_mean()}, 1e-6) << "behind camera";
}

TEST(TrackerCosts, PoseReconstructionAndLatentTerm) {
  CostFixture f = make_cost_fixture();
  std::mt19937 rng(13);
  const Eigen::VectorXd x = f.pose->latent_positions().row(7).transpose() + random_vector(3, rng, 0.5);
  const Eigen::VectorXd y = f.pose->pose_mean() + random_vector(f.layout->size(), rng, 0.2);
  costs::PoseReconstructionCost rec(*f.pose);
  EXPECT_COST_JACOBIANS(rec, {x, y}, 1e-6) << "reconstruction";
  costs::LatentTermCost lat(*f.pose);
  EXPECT_COST_JACOBIANS(lat, {x}, 1e-6) << "latent term";
  costs::PosePriorCost both(*f.pose);
  EXPECT_COST_JACOBIANS(both, {x, y}, 1e-6) << "pose prior (reconstruction + latent term)";
  {
    // The combined block is the two separate ones stacked.
    const int D = f.pose->pose_dim();
    Eigen::VectorXd rb(D + 4), rr(D), rl(4);
    const double* pb[] = {x.data(), y.data()};
    const double* pl[] = {x.data()};
    ASSERT_TRUE(both.Evaluate(pb, rb.data(), nullptr));
    ASSERT_TRUE(rec.Evaluate(pb, rr.data(), nullptr));
    ASSERT_TRUE(lat.Evaluate(pl, rl.data(), nullptr));
    EXPECT_LT((rb.head(D) - rr).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((rb.tail(4) - rl).cwiseAbs().maxCoeff(), 1e-12);
  }
  // 1/2 |r|^2 of the latent term is D/2 ln sigma^2 + |x|^2/2 up to a constant.
  gp::PosePrior::Workspace ws(*f.pose);
  Eigen::VectorXd r(4);
  const double* p[] = {x.data()};
  ASSERT_TRUE(lat.Evaluate(p, r.data(), nullptr));
  const double v = f.pose->latent_term(x, ws);
  const double constant = f.pose->pose_dim() / 2.0 * std::log(f.pose->kernel().noise_variance());
  EXPECT_NEAR(0.5 * r.squaredNorm(), v - constant + costs::LatentTermCost::kEpsilon / 2, 1e-9);
}

TEST(TrackerCosts, DynamicsWindow) {
  CostFixture f = make_cost_fixture();
  std::mt19937 rng(14);
  const Eigen::VectorXd x0 = f.pose->latent_positions().row(3).transpose();
  std::vector<Eigen::VectorXd> window;
  for (int t = 0; t < 3; ++t) window.push_back(f.pose->latent_positions().row(4 + t).transpose() + random_vector(3, rng, 0.2));
  costs::DynamicsWindowCost fixed_prev(*f.dynamics, 3, 0.5, x0.data());
  EXPECT_COST_JACOBIANS(fixed_prev, window, 1e-6) << "dynamics, previous fixed";
  std::vector<Eigen::VectorXd> with_prev = {x0};
  with_prev.insert(with_prev.end(), window.begin(), window.end());
  costs::DynamicsWindowCost free_prev(*f.dynamics, 3, 0.5, nullptr);
  EXPECT_COST_JACOBIANS(free_prev, with_prev, 1e-5) << "dynamics, previous free";
  // 1/2 |r|^2 is the annealed window energy up to a constant.
  Eigen::VectorXd r(10);
  std::vector<const double*> p;
  for (auto& w : window) p.push_back(w.data());
  ASSERT_TRUE(fixed_prev.Evaluate(p.data(), r.data(), nullptr));
  Eigen::MatrixXd Xw(3, 3);
  for (int t = 0; t < 3; ++t) Xw.row(t) = window[static_cast<size_t>(t)].transpose();
  const double e = f.dynamics->window_energy(x0, Xw, 0.5);
  const double constant = 0.5 * 3 / 2.0 * 3 * std::log(f.dynamics->kernel().noise_variance());
  EXPECT_NEAR(0.5 * r.squaredNorm(), e - constant + costs::DynamicsWindowCost::kEpsilon / 2, 1e-8);
}

TEST(TrackerCosts, Smoothness) {
  std::mt19937 rng(15);
  costs::SecondDifferenceCost sd(4, 2.5);
  EXPECT_COST_JACOBIANS(sd, {random_vector(4, rng, 1), random_vector(4, rng, 1), random_vector(4, rng, 1)}, 1e-8) << "second difference";
  const Eigen::Matrix3d Qa = so3_exp(random_vector(3, rng, 1)), Qb = so3_exp(random_vector(3, rng, 1)),
                        Qc = so3_exp(random_vector(3, rng, 1));
  std::unique_ptr<ceres::CostFunction> os(costs::make_orientation_smoothness(&Qa, &Qb, &Qc, 0.1));
  EXPECT_COST_JACOBIANS(*os, {random_vector(3, rng, 0.2), random_vector(3, rng, 0.2), random_vector(3, rng, 0.2)}, 1e-6) << "orientation";
  // Constant angular velocity costs nothing.
  const Eigen::Matrix3d step = so3_exp(Eigen::Vector3d(0.1, -0.05, 0.2));
  const Eigen::Matrix3d A = Qa, B = step * A, C = step * B;
  std::unique_ptr<ceres::CostFunction> zero(costs::make_orientation_smoothness(&A, &B, &C, 0.1));
  const Eigen::Vector3d z0 = Eigen::Vector3d::Zero();
  const double* p[] = {z0.data(), z0.data(), z0.data()};
  double r[3];
  ASSERT_TRUE(zero->Evaluate(p, r, nullptr));
  EXPECT_LT(Eigen::Map<Eigen::Vector3d>(r).norm(), 1e-9);
}

TEST(TrackerCosts, JointLimitWalls) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  // Four entries: a range, a lower bound only, no bound, an upper bound only.
  const costs::JointLimitCost wall({-0.5, 0.2, -inf, -inf}, {1.0, inf, inf, 0.3}, 0.02);
  auto residuals = [&](const Eigen::Vector4d& x) {
    const double* p[] = {x.data()};
    Eigen::Vector4d r;
    EXPECT_TRUE(wall.Evaluate(p, r.data(), nullptr));
    return r;
  };
  // Inside every range: nothing.
  EXPECT_LT(residuals(Eigen::Vector4d(0.1, 0.5, 40.0, -3.0)).norm(), 1e-15);
  // Past a limit by d: d / sigma, signed (the one-sided quadratic's residual).
  const Eigen::Vector4d r = residuals(Eigen::Vector4d(1.1, 0.1, -40.0, 0.34));
  EXPECT_NEAR(r[0], 0.1 / 0.02, 1e-12) << "above the upper limit";
  EXPECT_NEAR(r[1], -0.1 / 0.02, 1e-12) << "below the lower limit";
  EXPECT_EQ(r[2], 0.0) << "an entry without limits";
  EXPECT_NEAR(r[3], 0.04 / 0.02, 1e-12) << "above an upper-only limit";
  // Jacobians against central differences, inside and outside (away from the kinks).
  EXPECT_COST_JACOBIANS(wall, {Eigen::Vector4d(0.1, 0.5, 3.0, -1.0)}, 1e-8) << "inside";
  EXPECT_COST_JACOBIANS(wall, {Eigen::Vector4d(1.3, -0.2, -3.0, 0.9)}, 1e-8) << "outside";
  EXPECT_COST_JACOBIANS(wall, {Eigen::Vector4d(-0.9, 0.6, 0.0, 0.5)}, 1e-8) << "below one, above another";
  // Bad construction.
  EXPECT_THROW(costs::JointLimitCost({0.0}, {1.0, 2.0}, 0.1), InvalidArgument) << "sizes differ";
  EXPECT_THROW(costs::JointLimitCost({1.0}, {0.0}, 0.1), InvalidArgument) << "empty range";
  EXPECT_THROW(costs::JointLimitCost({0.0}, {1.0}, 0.0), InvalidArgument) << "sigma 0";
}

TEST(TrackerCosts, RootVelocity) {
  // A walk forward along the root's +Z at 40 mm per frame, sd 5 forward, 3 across.
  RootFrameStatistics stats;
  stats.mean = Eigen::Vector3d(0, 0, 40);
  stats.covariance = Eigen::Vector3d(9, 9, 25).asDiagonal();
  stats.samples = 100;
  const costs::RootDirectionModel model = costs::RootDirectionModel::from(stats, 1e-3);
  std::mt19937 rng(21);
  const Eigen::Matrix3d Q = so3_exp(random_vector(3, rng, 1));
  const Eigen::Vector3d forward = Q * Eigen::Vector3d(0, 0, 80);  // 2 model frames per step
  auto residual = [&](const Eigen::Vector3d& displacement, const Eigen::Vector3d& phi) {
    std::unique_ptr<ceres::CostFunction> c(costs::make_root_direction_cost(model, &Q, displacement, 2.0, 4.0));
    const double* p[] = {phi.data()};
    Eigen::Vector3d r;
    EXPECT_TRUE(c->Evaluate(p, r.data(), nullptr));
    return r;
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  EXPECT_LT(residual(forward, zero).norm(), 1e-9) << "moving forward, at any speed, costs nothing";
  EXPECT_LT(residual(0.3 * forward, zero).norm(), 1e-9) << "slower";
  EXPECT_LT(residual(zero, zero).norm(), 1e-12) << "standing still";
  // 30 mm per model frame across: 10 sd, times sqrt(weight) = 2.
  const Eigen::Vector3d across = Q * Eigen::Vector3d(60, 0, 0);
  EXPECT_NEAR(residual(across, zero).norm(), 20.0, 1e-4) << "sideways (the floor of 1e-3 mm adds 1e-6 to the variance)";
  // Backwards: the hinge, 20 mm per model frame = 4 sd, times 2.
  EXPECT_NEAR(residual(-0.5 * forward, zero).norm(), 8.0, 1e-4) << "backwards";
  // The body turned 90 degrees about its own vertical while the root goes straight: across.
  const Eigen::Vector3d turned = so3_log(Eigen::Matrix3d(Q * so3_exp(Eigen::Vector3d(0, kPi / 2, 0)) * Q.transpose()));
  EXPECT_GT(residual(forward, turned).norm(), 20.0) << "spun body";
  // Jacobians against central differences, forward and backward of the hinge.
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(forward + across), Eigen::Vector3d(-0.5 * forward + across)}) {
    std::unique_ptr<ceres::CostFunction> c(costs::make_root_direction_cost(model, &Q, d, 2.0, 4.0));
    EXPECT_COST_JACOBIANS(*c, {random_vector(3, rng, 0.2)}, 1e-6) << "root velocity";
  }
  // Up: the world's up seen from the root; a body leaning 30 degrees costs 0.5 / 0.05 = 10 sd
  // across (times 2), a body upside down pays the hinge too.
  RootFrameStatistics up_stats;
  up_stats.mean = Eigen::Vector3d(0, 1, 0);
  up_stats.covariance = Eigen::Vector3d(0.0025, 1e-6, 0.0025).asDiagonal();
  up_stats.samples = 50;
  const costs::RootDirectionModel up_model = costs::RootDirectionModel::from(up_stats, 1e-4);
  const Eigen::Vector3d world_up = Q * Eigen::Vector3d::UnitY();  // the root's own vertical, upright
  auto up_residual = [&](const Eigen::Vector3d& phi) {
    std::unique_ptr<ceres::CostFunction> c(costs::make_root_direction_cost(up_model, &Q, world_up, 1.0, 4.0));
    const double* p[] = {phi.data()};
    Eigen::Vector3d r;
    EXPECT_TRUE(c->Evaluate(p, r.data(), nullptr));
    return r;
  };
  EXPECT_LT(up_residual(zero).norm(), 1e-9) << "upright";
  const Eigen::Vector3d lean = Q * Eigen::Vector3d(30 * kPi / 180, 0, 0);  // about the root's own x
  EXPECT_NEAR(up_residual(lean).norm(), 2 * 0.5 / 0.05, 1e-2) << "leaning 30 degrees";
  EXPECT_GT(up_residual(Q * Eigen::Vector3d(kPi * 0.9, 0, 0))[2], -1e9) << "finite upside down";
  EXPECT_LT(up_residual(Q * Eigen::Vector3d(kPi * 0.9, 0, 0))[2], -1.0) << "upside down pays the hinge";
  {
    std::unique_ptr<ceres::CostFunction> c(costs::make_root_direction_cost(up_model, &Q, world_up, 1.0, 4.0));
    EXPECT_COST_JACOBIANS(*c, {random_vector(3, rng, 0.3)}, 1e-6) << "root up";
  }
  // Turn: the relative rotation o_{t-1}^T o_t against the training rate (0.02 rad per model
  // frame about the root's y, sd 0.01): turning at that rate costs nothing, twice it 2 sd
  // (times sqrt(4)), and the Jacobians wrt both frames match central differences.
  RootFrameStatistics turn;
  turn.mean = Eigen::Vector3d(0, 0.02, 0);
  turn.covariance = 1e-4 * Eigen::Matrix3d::Identity();
  turn.samples = 30;
  const costs::RootTurnModel turn_model = costs::RootTurnModel::from(turn, 1e-6);
  const Eigen::Matrix3d Qp = so3_exp(random_vector(3, rng, 1));
  const Eigen::Matrix3d Qt = Qp * so3_exp(Eigen::Vector3d(0, 0.04, 0));  // 0.04 rad over 2 model frames
  auto turn_residual = [&](const Eigen::Matrix3d& Qnow) {
    std::unique_ptr<ceres::CostFunction> c(costs::make_root_turn_cost(turn_model, &Qp, &Qnow, 2.0, 4.0));
    const double* p[] = {zero.data(), zero.data()};
    Eigen::Vector3d r;
    EXPECT_TRUE(c->Evaluate(p, r.data(), nullptr));
    return r;
  };
  EXPECT_LT(turn_residual(Qt).norm(), 1e-6) << "turning at the training rate";
  EXPECT_NEAR(turn_residual(Eigen::Matrix3d(Qp * so3_exp(Eigen::Vector3d(0, 0.08, 0)))).norm(), 4.0, 1e-3) << "twice the rate";
  {
    std::unique_ptr<ceres::CostFunction> c(costs::make_root_turn_cost(turn_model, &Qp, &Qt, 2.0, 4.0));
    EXPECT_COST_JACOBIANS(*c, {random_vector(3, rng, 0.2), random_vector(3, rng, 0.2)}, 1e-6) << "root turn";
  }
  EXPECT_THROW(costs::RootTurnModel::from(turn, 0.0), InvalidArgument) << "zero floor";
  EXPECT_THROW(costs::make_root_turn_cost(turn_model, &Qp, &Qt, 0.0, 1.0), InvalidArgument) << "zero unit";
  RootFrameStatistics still = stats;
  still.mean.setZero();
  EXPECT_THROW(costs::RootDirectionModel::from(still, 1.0), InvalidArgument) << "no direction of travel";
  EXPECT_THROW(costs::RootDirectionModel::from(stats, 0.0), InvalidArgument) << "zero floor";
}

}  // namespace
}  // namespace priortrack
