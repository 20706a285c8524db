#include <gtest/gtest.h>

#include <cmath>

#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/pose_prior.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

using priortrack::testing::jacobians_match;
using priortrack::testing::numeric_gradient;
using priortrack::testing::numeric_jacobian;

// A prior over a 2-D latent grid mapping smoothly to 5-D poses.
PosePrior make_prior(double beta3 = 200.0) {
  const Eigen::MatrixXd X = testdata::uniform(15, 2, 5, -1.5, 1.5);
  Eigen::MatrixXd Y(15, 5);
  for (int i = 0; i < 15; ++i) {
    const double a = X(i, 0), b = X(i, 1);
    Y.row(i) << std::sin(a), std::cos(b), a * b, 0.5 * a - b, std::sin(a + b);
  }
  const Eigen::VectorXd mean = Y.colwise().mean().transpose();
  Y.rowwise() -= mean.transpose();
  Eigen::VectorXd W(5);
  W << 1.0, 2.0, 0.5, 1.5, 0.8;
  return PosePrior(X, Y, mean, W, RbfKernel{1.1, 1.4, beta3});
}

TEST(PosePrior, InterpolatesTrainingPosesAndBoundsTheVariance) {
  const PosePrior prior = make_prior(1e5);
  PosePrior::Workspace ws(prior);
  Eigen::VectorXd y(5);
  for (int i = 0; i < prior.size(); ++i) {
    prior.mean(prior.latent_positions().row(i).transpose(), ws, y);
    const Eigen::VectorXd truth = prior.training_poses().row(i).transpose() + prior.pose_mean();
    EXPECT_LT((y - truth).norm(), 1e-3) << "training point " << i;
    const double var = prior.variance(prior.latent_positions().row(i).transpose(), ws);
    EXPECT_GE(var, prior.kernel().noise_variance()) << i;
    EXPECT_LT(var, 0.01 * prior.kernel().self_covariance()) << "variance should be small at training point " << i;
  }
  // Far from the data the mean reverts to mu and the variance to k(x, x).
  const Eigen::Vector2d far(40.0, -40.0);
  prior.mean(far, ws, y);
  EXPECT_LT((y - prior.pose_mean()).norm(), 1e-12);
  EXPECT_NEAR(prior.variance(far, ws), prior.kernel().self_covariance(), 1e-12);
}

TEST(PosePrior, PredictAgreesWithMeanVarianceAndBatch) {
  const PosePrior prior = make_prior();
  PosePrior::Workspace ws(prior);
  const Eigen::MatrixXd Q = testdata::uniform(7, 2, 9, -2, 2);
  Eigen::MatrixXd means;
  Eigen::VectorXd vars;
  prior.predict_batch(Q, &means, &vars);
  Eigen::VectorXd y(5), y2(5);
  for (int i = 0; i < 7; ++i) {
    const Eigen::VectorXd x = Q.row(i).transpose();
    const double v = prior.predict(x, ws, y);
    prior.mean(x, ws, y2);
    EXPECT_LT((y - y2).norm(), 1e-14) << i;
    EXPECT_NEAR(v, prior.variance(x, ws), 1e-14) << i;
    EXPECT_LT((means.row(i).transpose() - y).norm(), 1e-12) << "batch mean " << i;
    EXPECT_NEAR(vars[i], v, 1e-12) << "batch variance " << i;
  }
}

TEST(PosePrior, MeanAndVarianceDerivativesMatchCentralDifferences) {
  const PosePrior prior = make_prior();
  PosePrior::Workspace ws(prior);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::VectorXd x = testdata::uniform(2, 1, 40 + trial, -1.5, 1.5).col(0);
    Eigen::VectorXd y(5), J_var;
    Eigen::MatrixXd J_mean;
    prior.predict(x, ws, y, &J_mean, &J_var);
    auto mean_of = [&](const Eigen::VectorXd& z) {
      PosePrior::Workspace w2(prior);
      Eigen::VectorXd out(5);
      prior.mean(z, w2, out);
      return out;
    };
    auto var_of = [&](const Eigen::VectorXd& z) {
      PosePrior::Workspace w2(prior);
      return prior.variance(z, w2);
    };
    EXPECT_TRUE(jacobians_match(J_mean, numeric_jacobian(mean_of, x), 1e-7, "d mu_Y/dx trial " + std::to_string(trial)));
    EXPECT_TRUE(jacobians_match(J_var, numeric_gradient(var_of, x), 1e-7, "d sigma^2/dx trial " + std::to_string(trial),
                                1e-3));
    Eigen::MatrixXd J_mean2;
    prior.mean(x, ws, y, &J_mean2);
    EXPECT_LT((J_mean2 - J_mean).norm(), 1e-14);
    Eigen::VectorXd J_var2;
    prior.variance(x, ws, &J_var2);
    EXPECT_LT((J_var2 - J_var).norm(), 1e-14);
  }
}

TEST(PosePrior, LikelihoodGradientsMatchCentralDifferences) {
  const PosePrior prior = make_prior();
  PosePrior::Workspace ws(prior);
  const Eigen::VectorXd x = Eigen::Vector2d(0.3, -0.7);
  const Eigen::VectorXd y = prior.pose_mean() + testdata::uniform(5, 1, 77, -0.5, 0.5).col(0);
  Eigen::VectorXd J_x, J_y;
  const double L = prior.neg_log_likelihood(x, y, ws, &J_x, &J_y);
  auto L_of_x = [&](const Eigen::VectorXd& z) {
    PosePrior::Workspace w2(prior);
    return prior.neg_log_likelihood(z, y, w2);
  };
  auto L_of_y = [&](const Eigen::VectorXd& z) {
    PosePrior::Workspace w2(prior);
    return prior.neg_log_likelihood(x, z, w2);
  };
  EXPECT_TRUE(jacobians_match(J_x, numeric_gradient(L_of_x, x), 1e-7, "dL/dx"));
  EXPECT_TRUE(jacobians_match(J_y, numeric_gradient(L_of_y, y), 1e-7, "dL/dy"));
  // Direct evaluation of eq. 5.11.
  Eigen::VectorXd mu(5);
  const double s = prior.predict(x, ws, mu);
  const double direct = (prior.scales().cwiseProduct(y - mu)).squaredNorm() / (2 * s) + 2.5 * std::log(s) +
                        0.5 * x.squaredNorm();
  EXPECT_NEAR(L, direct, 1e-12);
}

TEST(PosePrior, ResidualFormSumsToTheLikelihood) {
  const PosePrior prior = make_prior();
  PosePrior::Workspace ws(prior);
  const Eigen::VectorXd x = Eigen::Vector2d(-0.4, 0.9);
  const Eigen::VectorXd y = prior.pose_mean() + testdata::uniform(5, 1, 78, -0.5, 0.5).col(0);
  Eigen::VectorXd r(5), J_r_y, J_V;
  Eigen::MatrixXd J_r_x;
  prior.whitened_residual(x, y, ws, r, &J_r_x, &J_r_y);
  const double V = prior.latent_term(x, ws, &J_V);
  EXPECT_NEAR(0.5 * r.squaredNorm() + V, prior.neg_log_likelihood(x, y, ws), 1e-12);
  auto r_of_x = [&](const Eigen::VectorXd& z) {
    PosePrior::Workspace w2(prior);
    Eigen::VectorXd out(5);
    prior.whitened_residual(z, y, w2, out);
    return out;
  };
  auto r_of_y = [&](const Eigen::VectorXd& z) {
    PosePrior::Workspace w2(prior);
    Eigen::VectorXd out(5);
    prior.whitened_residual(x, z, w2, out);
    return out;
  };
  auto V_of_x = [&](const Eigen::VectorXd& z) {
    PosePrior::Workspace w2(prior);
    return prior.latent_term(z, w2);
  };
  EXPECT_TRUE(jacobians_match(J_r_x, numeric_jacobian(r_of_x, x), 1e-7, "dr/dx"));
  EXPECT_TRUE(jacobians_match(Eigen::MatrixXd(J_r_y.asDiagonal()), numeric_jacobian(r_of_y, y), 1e-7, "dr/dy"));
  EXPECT_TRUE(jacobians_match(J_V, numeric_gradient(V_of_x, x), 1e-7, "dV/dx"));
}

TEST(PosePrior, FitLatentRecoversTrainingPoses) {
  const PosePrior prior = make_prior(1e4);
  PosePrior::Workspace ws(prior);
  for (int i : {0, 4, 9}) {
    const Eigen::VectorXd y = prior.training_poses().row(i).transpose() + prior.pose_mean();
    EXPECT_EQ(prior.nearest_training_pose(y), i);
    // Protocol of ch. 7.1.2: start at the latent position of the nearest training pose.
    const Eigen::VectorXd start = prior.latent_positions().row(i).transpose();
    const double L0 = prior.neg_log_likelihood(start, y, ws);
    const FitLatentResult fit = prior.fit_latent(y, start);
    EXPECT_LE(fit.objective, L0) << i;
    EXPECT_LT((fit.x - start).norm(), 0.1) << "the optimum lies next to the training latent position " << i;
    // From a perturbed start the objective still decreases.
    const Eigen::VectorXd moved = start + Eigen::Vector2d(0.05, -0.05);
    EXPECT_LT(prior.fit_latent(y, moved).objective, prior.neg_log_likelihood(moved, y, ws)) << i;
    Eigen::VectorXd g;
    prior.neg_log_likelihood(fit.x, y, ws, &g);
    EXPECT_LT(g.norm(), 1e-3) << "not a stationary point for pose " << i;  // curvature ~ beta3 = 1e4
    Eigen::VectorXd mu(5);
    prior.mean(fit.x, ws, mu);
    EXPECT_LT((mu - y).norm(), 0.05 * y.norm() + 1e-3) << "reconstruction of training pose " << i;
  }
}

TEST(PosePrior, RejectsInconsistentInputs) {
  const Eigen::MatrixXd X = testdata::uniform(4, 2, 1);
  const Eigen::MatrixXd Y = testdata::uniform(4, 3, 2);
  EXPECT_THROW(PosePrior(X, Y.topRows(3), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3), RbfKernel{}),
               InvalidArgument);
  EXPECT_THROW(PosePrior(X, Y, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(3), RbfKernel{}), InvalidArgument);
  EXPECT_THROW(PosePrior(X, Y, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3), RbfKernel{1, -1, 1}), InvalidArgument);
  const PosePrior ok(X, Y, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3), RbfKernel{});
  EXPECT_THROW(ok.fit_latent(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)), InvalidArgument);
  EXPECT_THROW(ok.predict_batch(Eigen::MatrixXd::Zero(3, 3), nullptr, nullptr), InvalidArgument);
}

TEST(PosePrior, PrecomputedPriorPredictsIdentically) {
  const PosePrior a = make_prior();
  const PosePrior b = PosePrior::from_precomputed(a.latent_positions(), a.training_poses(), a.pose_mean(), a.scales(),
                                                  a.kernel(), a.inverse_kernel_matrix(), a.inverse_kernel_times_poses(),
                                                  a.jitter());
  PosePrior::Workspace wa(a), wb(b);
  Eigen::VectorXd ya(5), yb(5);
  const Eigen::Vector2d x(0.2, 0.1);
  EXPECT_EQ(a.predict(x, wa, ya), b.predict(x, wb, yb));
  EXPECT_EQ(ya, yb);
}

}  // namespace
}  // namespace priortrack::gp
