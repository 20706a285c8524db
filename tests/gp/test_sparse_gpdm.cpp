// Sparse (inducing-point) GPDM / B-GPDM: the variational objective of gp/sparse_gpdm.h, its
// gradient, its full-GP limit, learning and the model it keeps.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/sparse_gpdm.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

using priortrack::testing::jacobians_match;
using priortrack::testing::numeric_gradient;

struct SparseProblem {
  Eigen::MatrixXd X, Y;
  std::vector<int> lengths{14, 16};
  RbfKernel beta{1.1, 0.8, 40.0};
  LinearRbfKernel alpha{0.9, 1.2, 0.3, 20.0};
  Eigen::VectorXd w;
};

SparseProblem problem() {
  SparseProblem p;
  p.Y = testdata::periodic_motion(30, 5, 51, 12.0, 0.05);
  p.Y.rowwise() -= p.Y.colwise().mean();
  p.X = testdata::uniform(30, 3, 52, -1, 1);
  p.w = (Eigen::VectorXd(5) << 1.0, 0.7, 1.4, 2.0, 0.9).finished();
  return p;
}

std::vector<int> all_rows(int n) {
  std::vector<int> r(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) r[static_cast<std::size_t>(i)] = i;
  return r;
}

TEST(SparseGpdm, InducingTransitionsAreSpreadAndDistinct) {
  const std::vector<int> t = select_inducing_transitions({50, 51}, 20);
  ASSERT_EQ(t.size(), 20u);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GE(t[k] - t[k - 1], 2) << "choice " << k;
  EXPECT_EQ(t.front(), 0);
  EXPECT_GE(t.back(), 90);  // spread to the end of the 99 transitions
  EXPECT_THROW(select_inducing_transitions({10}, 5), InvalidArgument);  // 9 transitions: at most 4
  EXPECT_THROW(select_inducing_transitions({10}, 0), InvalidArgument);
}

TEST(SparseGpdm, EveryPointInducingGivesTheFullObjective) {
  // U = X and V = X_in make Q = K_ff: the bound is tight (up to K_uu's jitter).
  const SparseProblem p = problem();
  for (double lambda : {1.0, 5.0 / 3.0}) {
    GpdmObjective full(p.Y, p.lengths, 3, lambda, 0.0);
    const Transitions t = make_transitions(p.lengths);
    SparseGpdmObjective sparse(p.Y, p.lengths, 3, lambda, 0.0, all_rows(30), all_rows(static_cast<int>(t.in.size())),
                               1e-12);
    const Eigen::VectorXd params = full.pack(p.X, p.beta, p.alpha, p.w);
    double vf = 0, vs = 0;
    Eigen::VectorXd gf(full.num_parameters()), gs(sparse.num_parameters());
    ASSERT_TRUE(full.evaluate(params.data(), &vf, gf.data()));
    ASSERT_TRUE(sparse.evaluate(params.data(), &vs, gs.data()));
    EXPECT_NEAR(vs, vf, 1e-6 * std::abs(vf)) << "lambda " << lambda;
    EXPECT_TRUE(jacobians_match(gs, gf, 1e-5, "sparse vs full gradient, every point inducing"));
  }
}

TEST(SparseGpdm, BoundIsAboveTheFullObjective) {
  // Titsias's bound on -ln p is an upper bound for any inducing subset.
  const SparseProblem p = problem();
  GpdmObjective full(p.Y, p.lengths, 3, 1.0, 0.0);
  SparseGpdmObjective sparse(p.Y, p.lengths, 3, 1.0, 0.0, {0, 3, 7, 11, 15, 19, 24, 28}, {0, 4, 9, 14, 20, 25});
  const Eigen::VectorXd params = full.pack(p.X, p.beta, p.alpha, p.w);
  double vf = 0, vs = 0;
  ASSERT_TRUE(full.evaluate(params.data(), &vf, nullptr));
  ASSERT_TRUE(sparse.evaluate(params.data(), &vs, nullptr));
  EXPECT_GT(vs, vf);
}

TEST(SparseGpdm, GradientMatchesCentralDifferences) {
  const SparseProblem p = problem();
  struct Case {
    double lambda, kappa2;
    std::vector<int> pose_rows, transitions;
    const char* name;
  };
  for (const Case& c : {Case{1.0, 0.0, {0, 3, 7, 11, 15, 19, 24, 28}, {0, 4, 9, 14, 20, 25}, "gpdm"},
                        Case{5.0 / 3.0, 0.0, {1, 2, 9, 16, 22, 29}, {2, 6, 17, 26}, "balanced"},
                        Case{1.0, 50.0, {0, 10, 20}, {5, 15, 25}, "W prior, few inducing points"}}) {
    SparseGpdmObjective f(p.Y, p.lengths, 3, c.lambda, c.kappa2, c.pose_rows, c.transitions);
    const Eigen::VectorXd params = f.pack(p.X, p.beta, p.alpha, p.w);
    Eigen::VectorXd g(f.num_parameters());
    double value = 0;
    ASSERT_TRUE(f.evaluate(params.data(), &value, g.data())) << c.name;
    auto F = [&](const Eigen::VectorXd& q) {
      double v = 0;
      EXPECT_TRUE(f.evaluate(q.data(), &v, nullptr));
      return v;
    };
    EXPECT_TRUE(jacobians_match(g, numeric_gradient(F, params), 1e-5, c.name));
  }
}

TEST(SparseGpdm, ThreadCountChangesNoBit) {
  // n = 600 spans three point blocks of dense_core.
  Eigen::MatrixXd Y = testdata::periodic_motion(600, 8, 61, 50.0, 0.02);
  Y.rowwise() -= Y.colwise().mean();
  const std::vector<int> lengths{300, 300};
  const std::vector<int> tr = select_inducing_transitions(lengths, 30);
  const Transitions t = make_transitions(lengths);
  std::vector<int> rows;
  for (int k : tr) {
    rows.push_back(t.in[static_cast<std::size_t>(k)]);
    rows.push_back(t.out[static_cast<std::size_t>(k)]);
  }
  const Eigen::MatrixXd X = initial_latent_positions(Y, 3, LatentInit::kPca, lengths);
  Eigen::VectorXd g1;
  double v1 = 0;
  for (int threads : {1, 2, 3}) {
    SparseGpdmObjective f(Y, lengths, 3, 8.0 / 3.0, 0.0, rows, tr);
    f.set_threads(threads);
    const Eigen::VectorXd params =
        f.pack(X, RbfKernel{1.0, 1.0, 100.0}, LinearRbfKernel{0.1, 1.0, 0.9, 100.0}, Eigen::VectorXd::Ones(8));
    Eigen::VectorXd g(f.num_parameters());
    double v = 0;
    ASSERT_TRUE(f.evaluate(params.data(), &v, g.data())) << threads << " threads";
    if (threads == 1) {
      v1 = v;
      g1 = g;
      continue;
    }
    EXPECT_EQ(std::memcmp(&v, &v1, sizeof v), 0) << threads << " threads";
    EXPECT_EQ(std::memcmp(g.data(), g1.data(), sizeof(double) * g.size()), 0)
        << threads << " threads: max difference " << (g - g1).cwiseAbs().maxCoeff();
  }
}

TEST(SparseGpdm, LearnedModelKeepsTheInducingPointsAndReconstructs) {
  const Eigen::MatrixXd Y = testdata::periodic_motion(400, 12, 71, 40.0, 0.01);
  GpdmOptions options;
  options.balanced = true;
  options.inducing = 40;
  options.optimizer.max_iterations = 150;
  LearnSummary summary;
  const Gpdm model = Gpdm::learn(Y, {200, 200}, options, &summary);
  EXPECT_TRUE(summary.usable) << summary.brief();
  EXPECT_EQ(model.size(), 40);  // tracking cost independent of N = 400
  EXPECT_EQ(model.pose_prior().size(), 40);
  EXPECT_EQ(model.dynamics().size(), 20);
  EXPECT_EQ(model.model_type(), "bgpdm");
  // The DTC mean at the inducing points reproduces their poses (noise 0.01 on a unit-scale motion).
  const Eigen::MatrixXd mean = model.mean_poses(model.latent_positions());
  const Eigen::MatrixXd truth = model.training_poses().rowwise() + model.pose_mean().transpose();
  const double rms = std::sqrt((mean - truth).squaredNorm() / truth.size());
  const double spread = std::sqrt((Y.rowwise() - Y.colwise().mean()).squaredNorm() / Y.size());
  EXPECT_LT(rms, 0.1 * spread) << "rms " << rms << " spread " << spread;
  // The model file round-trips exactly (same format as a full B-GPDM).
  const auto path = std::filesystem::temp_directory_path() / ("priortrack_test_sparse_bgpdm_" + std::to_string(::getpid()) + ".model");
  model.save(path);
  const Gpdm loaded = Gpdm::load(path);
  std::filesystem::remove(path);
  EXPECT_TRUE(loaded.mean_poses(model.latent_positions()) == mean);
  EXPECT_EQ(model.sparse_training_size(), 400);
  EXPECT_EQ(loaded.sparse_training_size(), 400);
  // The full objective is not defined for the kept points alone; its priors are.
  const GpdmObjective::Terms terms = loaded.learning_terms();
  EXPECT_TRUE(std::isnan(terms.total));
  EXPECT_TRUE(std::isfinite(terms.hyper_prior));
  // Invalid combinations are refused.
  options.scale_update_interval = 10;
  EXPECT_THROW(Gpdm::learn(Y, {200, 200}, options), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::gp
