#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <set>

#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/sgplvm.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

using priortrack::testing::jacobians_match;
using priortrack::testing::numeric_gradient;

// Eq. 5.7 written out with explicit inverse and determinant.
double direct_learn_objective(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const RbfKernel& k,
                              const Eigen::VectorXd& w, double kappa2) {
  Eigen::MatrixXd K;
  k.matrix(X, K);
  const double D = static_cast<double>(Y.cols()), N = static_cast<double>(Y.rows());
  const Eigen::MatrixXd W2 = w.array().square().matrix().asDiagonal();
  double L = 0.5 * D * std::log(K.determinant()) + 0.5 * (K.inverse() * Y * W2 * Y.transpose()).trace() +
             0.5 * X.squaredNorm() + std::log(k.beta1) + std::log(k.beta2) + std::log(k.beta3) -
             N * w.array().log().sum();
  if (kappa2 > 0) L += 0.5 * w.squaredNorm() / kappa2;
  return L;
}

struct SgplvmProblem {
  Eigen::MatrixXd X, Y;
  RbfKernel k{1.2, 0.9, 30.0};
  Eigen::VectorXd w;
};

SgplvmProblem small_problem() {
  SgplvmProblem p;
  p.Y = testdata::periodic_motion(12, 4, 3);
  p.Y.rowwise() -= p.Y.colwise().mean();
  p.X = testdata::uniform(12, 2, 4, -1, 1);
  p.w = Eigen::Vector4d(0.8, 1.3, 1.0, 2.0);
  return p;
}

TEST(SgplvmObjective, ValueIsEquation57) {
  const SgplvmProblem p = small_problem();
  for (double kappa2 : {0.0, 10.0}) {
    SgplvmObjective f(p.Y, 2, kappa2);
    const Eigen::VectorXd params = f.pack(p.X, p.k, p.w);
    double value = 0;
    ASSERT_TRUE(f.evaluate(params.data(), &value, nullptr));
    EXPECT_NEAR(value, direct_learn_objective(p.X, p.Y, p.k, p.w, kappa2), 1e-9) << "kappa2 " << kappa2;
    Eigen::MatrixXd X;
    RbfKernel k;
    Eigen::VectorXd w;
    f.unpack(params, &X, &k, &w);
    EXPECT_LT((X - p.X).norm(), 1e-15);
    EXPECT_NEAR(k.beta3, p.k.beta3, 1e-12);
    EXPECT_LT((w - p.w).norm(), 1e-14);
  }
}

TEST(SgplvmObjective, GradientMatchesCentralDifferences) {
  const SgplvmProblem p = small_problem();
  for (double kappa2 : {0.0, 5.0}) {
    SgplvmObjective f(p.Y, 2, kappa2);
    const Eigen::VectorXd params = f.pack(p.X, p.k, p.w);
    double value = 0;
    Eigen::VectorXd g(f.num_parameters());
    ASSERT_TRUE(f.evaluate(params.data(), &value, g.data()));
    auto F = [&](const Eigen::VectorXd& q) {
      double v = 0;
      EXPECT_TRUE(f.evaluate(q.data(), &v, nullptr));
      return v;
    };
    EXPECT_TRUE(jacobians_match(g, numeric_gradient(F, params), 1e-6, "dL_learn/dp kappa2=" + std::to_string(kappa2)));
  }
  // Fixed latent positions: only ln beta and ln w are parameters.
  SgplvmObjective fixed(p.Y, 2, 0.0, &p.X);
  EXPECT_EQ(fixed.num_parameters(), 3 + 4);
  const Eigen::VectorXd params = fixed.pack(p.X, p.k, p.w);
  Eigen::VectorXd g(fixed.num_parameters());
  double value = 0;
  ASSERT_TRUE(fixed.evaluate(params.data(), &value, g.data()));
  EXPECT_NEAR(value, direct_learn_objective(p.X, p.Y, p.k, p.w, 0.0), 1e-9);
  auto F = [&](const Eigen::VectorXd& q) {
    double v = 0;
    EXPECT_TRUE(fixed.evaluate(q.data(), &v, nullptr));
    return v;
  };
  EXPECT_TRUE(jacobians_match(g, numeric_gradient(F, params), 1e-6, "fixed-X gradient"));
}

TEST(SgplvmObjective, UndefinedParametersAreRejectedNotNaN) {
  const SgplvmProblem p = small_problem();
  SgplvmObjective f(p.Y, 2, 0.0);
  Eigen::VectorXd params = f.pack(p.X, p.k, p.w);
  params[params.size() - 1] = std::nan("");
  double v = 0;
  EXPECT_FALSE(f.evaluate(params.data(), &v, nullptr));
  params = f.pack(p.X, p.k, p.w);
  params[p.X.size() + 2] = 800.0;  // beta3 = e^800 overflows
  EXPECT_FALSE(f.evaluate(params.data(), &v, nullptr));
}

TEST(ActiveSet, GreedyMaximumVarianceSelection) {
  const Eigen::MatrixXd X = testdata::uniform(30, 2, 8, -2, 2);
  const RbfKernel k{1.0, 2.0, 100.0};
  const std::vector<int> active = select_active_set(X, k, 10);
  ASSERT_EQ(active.size(), 10u);
  EXPECT_EQ(active[0], 0) << "all prior variances are equal: the first index wins";
  EXPECT_EQ(std::set<int>(active.begin(), active.end()).size(), 10u) << "indices must be distinct";
  // Brute force: at each step the chosen point has the largest sigma^2 (eq. 5.13) given the
  // previous ones.
  for (std::size_t step = 1; step < active.size(); ++step) {
    const std::vector<int> prev(active.begin(), active.begin() + static_cast<long>(step));
    Eigen::MatrixXd Xa(static_cast<Eigen::Index>(step), 2);
    for (std::size_t i = 0; i < step; ++i) Xa.row(static_cast<Eigen::Index>(i)) = X.row(prev[i]);
    Eigen::MatrixXd K;
    k.matrix(Xa, K);
    const Eigen::MatrixXd Kinv = K.inverse();
    auto variance = [&](int i) {
      Eigen::VectorXd kv(static_cast<Eigen::Index>(step));
      k.cross_covariance(Xa, X.row(i).transpose(), kv);
      return k.self_covariance() - kv.dot(Kinv * kv);
    };
    double best = -1;
    for (int i = 0; i < 30; ++i)
      if (std::find(prev.begin(), prev.end(), i) == prev.end()) best = std::max(best, variance(i));
    // Near-ties (far-apart points all have sigma^2 ~ k(x, x)) may pick either point.
    EXPECT_NEAR(variance(active[step]), best, 1e-9) << "step " << step << " chose " << active[step];
  }
  EXPECT_THROW(select_active_set(X, k, 0), InvalidArgument);
  EXPECT_THROW(select_active_set(X, k, 31), InvalidArgument);
}

TEST(Sgplvm, LearningFromAPeriodicMotion) {
  const Eigen::MatrixXd Y = testdata::periodic_motion(40, 6, 5);
  SgplvmOptions options;
  options.optimizer.max_iterations = 300;
  LearnSummary summary;
  const Sgplvm model = Sgplvm::learn(Y, {}, options, &summary);
  EXPECT_TRUE(summary.usable) << summary.brief();
  EXPECT_LT(summary.final_objective, summary.initial_objective) << summary.brief();
  EXPECT_NEAR(model.learning_objective(), summary.final_objective, 1e-6 * std::abs(summary.final_objective) + 1e-9);
  EXPECT_EQ(model.size(), 40);
  EXPECT_EQ(model.latent_dim(), 2);
  EXPECT_EQ(model.active_set().size(), 40u);
  EXPECT_TRUE(model.latent_positions().allFinite());
  EXPECT_TRUE(model.kernel().is_valid());
  EXPECT_TRUE((model.scales().array() > 0).all());
  // The learned mapping reproduces the training poses from their latent positions.
  PosePrior::Workspace ws(model.pose_prior());
  Eigen::VectorXd y(6);
  double worst = 0;
  for (int i = 0; i < 40; ++i) {
    model.pose_prior().mean(model.latent_positions().row(i).transpose(), ws, y);
    worst = std::max(worst, (y - Y.row(i).transpose()).norm() / Y.row(i).norm());
  }
  EXPECT_LT(worst, 0.05) << "relative reconstruction error of training poses";
  // Generalisation protocol of ch. 7.1.2 on a training pose.
  const FitLatentResult fit = model.fit_latent(Y.row(7).transpose());
  model.pose_prior().mean(fit.x, ws, y);
  EXPECT_LT((y - Y.row(7).transpose()).norm(), 0.05 * Y.row(7).norm());
}

TEST(Sgplvm, ActiveSetLearning) {
  const Eigen::MatrixXd Y = testdata::periodic_motion(36, 5, 6);
  SgplvmOptions options;
  options.active_set_size = 12;
  options.active_set_rounds = 3;
  options.optimizer.max_iterations = 60;
  int reports = 0, last_iteration = -1;
  bool increasing = true, consecutive = true;
  options.optimizer.progress = [&](const IterationReport& r) {
    increasing = increasing && r.iteration > last_iteration;
    consecutive = consecutive && r.iteration == last_iteration + 1;
    last_iteration = r.iteration;
    ++reports;
  };
  LearnSummary summary;
  const Sgplvm model = Sgplvm::learn(Y, {}, options, &summary);
  EXPECT_EQ(model.active_set().size(), 12u);
  EXPECT_EQ(model.pose_prior().size(), 12);
  EXPECT_TRUE(model.latent_positions().allFinite());
  EXPECT_NE(summary.message.find("active-set round"), std::string::npos) << summary.message;
  // One report per iteration of every round (each round reports its own iteration 0 too),
  // numbered 0, 1, 2, ... across rounds without gaps.
  EXPECT_GE(reports, options.active_set_rounds);
  EXPECT_EQ(reports, last_iteration + 1);
  EXPECT_TRUE(consecutive) << "iteration numbers continue across rounds without gaps";
  EXPECT_TRUE(increasing) << "iteration numbers continue across rounds";
  // Step 3 ran last: every inactive latent position is a stationary point of L(x, y_i) under
  // the final active-set GP, no worse than the start at the nearest active pose's latent
  // position, and the typical inactive pose is reconstructed well. (SoD learning may leave an
  // odd point in the far-field valley of L, fig. 5.6, so quality is judged by the median.)
  const PosePrior& prior = model.pose_prior();
  PosePrior::Workspace ws(prior);
  Eigen::VectorXd y(5);
  std::vector<bool> is_active(36, false);
  for (int i : model.active_set()) is_active[static_cast<std::size_t>(i)] = true;
  std::vector<double> errors;
  for (int i = 0; i < 36; ++i) {
    if (is_active[static_cast<std::size_t>(i)]) continue;
    const Eigen::VectorXd yi = Y.row(i).transpose();
    const Eigen::VectorXd xi = model.latent_positions().row(i).transpose();
    const double L = prior.neg_log_likelihood(xi, yi, ws);
    const Eigen::VectorXd x_nearest = prior.latent_positions().row(prior.nearest_training_pose(yi)).transpose();
    EXPECT_LE(L, prior.neg_log_likelihood(x_nearest, yi, ws) + 1e-9) << "inactive pose " << i;
    // (SCG may stop a little early in a slow valley: allow a tiny further decrease.)
    EXPECT_GT(prior.fit_latent(yi, xi).objective, L - 1e-5 * (1.0 + std::abs(L)))
        << "inactive pose " << i << " is not at a local minimum of L";
    prior.mean(xi, ws, y);
    errors.push_back((y - yi).norm() / yi.norm());
  }
  ASSERT_EQ(errors.size(), 24u);
  std::nth_element(errors.begin(), errors.begin() + 12, errors.end());
  EXPECT_LT(errors[12], 0.1) << "median relative reconstruction error of inactive poses";
}

TEST(Sgplvm, ConstantColumnsNeedRemovalOrAPriorOnW) {
  Eigen::MatrixXd Y = testdata::periodic_motion(20, 4, 7);
  Y.col(2).setConstant(3.5);
  SgplvmOptions options;
  options.optimizer.max_iterations = 50;
  try {
    Sgplvm::learn(Y, {}, options);
    FAIL() << "a constant column must be refused";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("constant column(s) (2)"), std::string::npos) << e.what();
  }
  options.w_prior_variance = 1e6;
  LearnSummary summary;
  const Sgplvm model = Sgplvm::learn(Y, {}, options, &summary);
  EXPECT_TRUE(summary.usable);
  EXPECT_TRUE(model.scales().allFinite());
  EXPECT_TRUE((model.training_poses().col(2).array() == 0.0).all()) << "rounding residue removed exactly";
  EXPECT_NEAR(model.pose_mean()[2], 3.5, 1e-12);
  // The prior caps the constant column's scale near sqrt(N kappa^2).
  EXPECT_LT(model.scales()[2], 2.0 * std::sqrt(20.0 * 1e6));
  EXPECT_GT(model.scales()[2], 10.0 * model.scales()[0]);
}

TEST(Sgplvm, FixedLatentPositionsAndSubsampling) {
  const Eigen::MatrixXd Y = testdata::periodic_motion(30, 4, 9);
  SgplvmOptions options;
  options.optimize_latent = false;
  options.optimizer.max_iterations = 100;
  const Sgplvm model = Sgplvm::learn(Y, {}, options);
  const Eigen::MatrixXd init = initial_latent_positions(model.training_poses(), 2, LatentInit::kPca);
  EXPECT_LT((model.latent_positions() - init).norm(), 1e-12) << "X must stay at its initialisation (fig. 5.8)";
  options.data.subsample = 2;
  const Sgplvm half = Sgplvm::learn(Y, {15, 15}, options);
  EXPECT_EQ(half.size(), 16);
  EXPECT_EQ(half.sequence_lengths(), (std::vector<int>{8, 8}));
}

TEST(Sgplvm, InvalidOptionsAndDataAreRefused) {
  const Eigen::MatrixXd Y = testdata::periodic_motion(10, 3, 2);
  SgplvmOptions options;
  options.latent_dim = 0;
  EXPECT_THROW(Sgplvm::learn(Y, {}, options), InvalidArgument);
  options = SgplvmOptions{};
  EXPECT_THROW(Sgplvm::learn(Y, {4, 4}, options), InvalidArgument) << "lengths must sum to N";
  Eigen::MatrixXd bad = Y;
  bad(3, 1) = std::nan("");
  EXPECT_THROW(Sgplvm::learn(bad, {}, options), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::gp
