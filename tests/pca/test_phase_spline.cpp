// Phase splines (pca/phase_spline.h): knot interpolation, periodicity, accuracy on smooth
// signals, and the exact derivative against central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "priortrack/core/error.h"
#include "priortrack/pca/phase_spline.h"
#include "support/test_support.h"

namespace priortrack::pca {
namespace {

using priortrack::testing::jacobians_match;
using priortrack::testing::numeric_jacobian;

// Two columns sampled at mu_n = n / (M - 1) over one period.
Eigen::MatrixXd periodic_samples(int m) {
  Eigen::MatrixXd v(m, 2);
  for (int n = 0; n < m; ++n) {
    const double mu = static_cast<double>(n) / (m - 1);
    v(n, 0) = std::sin(2 * std::numbers::pi * mu) + 0.3 * std::cos(4 * std::numbers::pi * mu);
    v(n, 1) = 2.0 - std::cos(2 * std::numbers::pi * mu);
  }
  return v;
}

TEST(PhaseSpline, PeriodicInterpolatesKnotsAndWraps) {
  const Eigen::MatrixXd v = periodic_samples(33);
  const PhaseSpline s(v, PhaseBoundary::Periodic);
  Eigen::VectorXd f, g;
  for (int n = 1; n < 32; ++n) {
    s.evaluate(n / 32.0, &f);
    EXPECT_LT((f - v.row(n).transpose()).norm(), 1e-12) << "knot " << n;
  }
  for (double mu : {0.0, 0.137, 0.5, 0.999}) {
    s.evaluate(mu, &f);
    for (double shift : {-2.0, 1.0, 3.0}) {
      s.evaluate(mu + shift, &g);
      EXPECT_LT((f - g).norm(), 1e-12) << "mu " << mu << " shifted by " << shift;
    }
  }
  EXPECT_NEAR(s.reduce_phase(2.25), 0.25, 1e-15);
  EXPECT_NEAR(s.reduce_phase(-0.25), 0.75, 1e-15);
}

TEST(PhaseSpline, PeriodicReproducesSmoothSignalAndDerivative) {
  const PhaseSpline s(periodic_samples(33), PhaseBoundary::Periodic);
  Eigen::VectorXd f, df;
  double worst = 0, worst_d = 0;
  for (int i = 0; i < 200; ++i) {
    const double mu = (i + 0.37) / 200.0;
    s.evaluate(mu, &f, &df);
    const double w = 2 * std::numbers::pi;
    worst = std::max(worst, std::abs(f[0] - (std::sin(w * mu) + 0.3 * std::cos(2 * w * mu))));
    worst_d = std::max(worst_d, std::abs(df[0] - (w * std::cos(w * mu) - 0.6 * w * std::sin(2 * w * mu))));
  }
  // Cubic spline error h^4-order: h = 1/32 gives ~1e-4 on values, ~1e-2 on derivatives here.
  EXPECT_LT(worst, 2e-4);
  EXPECT_LT(worst_d, 2e-2);
}

TEST(PhaseSpline, DerivativeMatchesCentralDifferences) {
  for (PhaseBoundary b : {PhaseBoundary::Periodic, PhaseBoundary::Natural}) {
    const PhaseSpline s(periodic_samples(17), b);
    for (double mu : {0.013, 0.25, 0.4999, 0.77, 0.96}) {
      Eigen::VectorXd f, df;
      s.evaluate(mu, &f, &df);
      const auto fn = [&](const Eigen::VectorXd& m) {
        Eigen::VectorXd out;
        s.evaluate(m[0], &out);
        return out;
      };
      const Eigen::MatrixXd numeric = numeric_jacobian(fn, Eigen::VectorXd::Constant(1, mu));
      EXPECT_TRUE(jacobians_match(df, numeric, 1e-6,
                                  std::string(b == PhaseBoundary::Periodic ? "periodic" : "natural") + " d/dmu at " +
                                      std::to_string(mu)));
    }
  }
}

TEST(PhaseSpline, PeriodicClosesTheCycleAtTheAverageOfFirstAndLast) {
  Eigen::MatrixXd v = periodic_samples(9);
  v(8, 0) += 0.2;  // the next cycle's first pose differs from this one's
  const PhaseSpline s(v, PhaseBoundary::Periodic);
  Eigen::VectorXd f;
  s.evaluate(0.0, &f);
  EXPECT_NEAR(f[0], 0.5 * (v(0, 0) + v(8, 0)), 1e-12);
  s.evaluate(1.0, &f);
  EXPECT_NEAR(f[0], 0.5 * (v(0, 0) + v(8, 0)), 1e-12);
}

TEST(PhaseSpline, NaturalInterpolatesEveryKnotAndClamps) {
  const Eigen::MatrixXd v = periodic_samples(11);
  const PhaseSpline s(v, PhaseBoundary::Natural);
  Eigen::VectorXd f, df;
  for (int n = 0; n < 11; ++n) {
    s.evaluate(n / 10.0, &f);
    EXPECT_LT((f - v.row(n).transpose()).norm(), 1e-12) << "knot " << n;
  }
  s.evaluate(1.7, &f, &df);
  EXPECT_LT((f - v.row(10).transpose()).norm(), 1e-12);
  EXPECT_EQ(df.norm(), 0.0) << "beyond the end the motion holds its last pose";
  s.evaluate(-0.5, &f, &df);
  EXPECT_LT((f - v.row(0).transpose()).norm(), 1e-12);
  EXPECT_EQ(df.norm(), 0.0);
}

TEST(PhaseSpline, ColumnBlocksAgreeWithFullEvaluation) {
  const PhaseSpline s(periodic_samples(33), PhaseBoundary::Periodic);
  Eigen::VectorXd f, df, g(1), dg;
  s.evaluate(0.31, &f, &df);
  s.evaluate_columns(0.31, 1, 1, g, &dg);
  EXPECT_EQ(g[0], f[1]);
  EXPECT_EQ(dg[0], df[1]);
}

TEST(PhaseSpline, RejectsBadInput) {
  EXPECT_THROW(PhaseSpline(Eigen::MatrixXd::Zero(2, 3), PhaseBoundary::Periodic), InvalidArgument);
  EXPECT_THROW(PhaseSpline(Eigen::MatrixXd::Zero(1, 3), PhaseBoundary::Natural), InvalidArgument);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(5, 2);
  bad(2, 1) = std::nan("");
  EXPECT_THROW(PhaseSpline(bad, PhaseBoundary::Natural), InvalidArgument);
  const PhaseSpline s(periodic_samples(5), PhaseBoundary::Periodic);
  Eigen::VectorXd f;
  EXPECT_THROW(s.evaluate(std::nan(""), &f), InvalidArgument);
  Eigen::VectorXd g(2);
  EXPECT_THROW(s.evaluate_columns(0.5, 1, 2, g), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::pca
