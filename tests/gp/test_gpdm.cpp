#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/training_data.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

using priortrack::testing::jacobians_match;
using priortrack::testing::numeric_gradient;
using priortrack::testing::numeric_jacobian;

// -ln N(targets; 0, K) for every column of `targets` (up to constants): c/2 ln|K| + 1/2 tr(K^-1 T T^T).
double gp_energy(const Eigen::MatrixXd& K, const Eigen::MatrixXd& targets) {
  return 0.5 * static_cast<double>(targets.cols()) * std::log(K.determinant()) +
         0.5 * (K.inverse() * targets * targets.transpose()).trace();
}

// Eq. 6.12 / 6.13 with the x_1 priors, written out directly.
double direct_gpdm_objective(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const std::vector<int>& lengths,
                             const RbfKernel& beta, const LinearRbfKernel& alpha, const Eigen::VectorXd& w,
                             double lambda) {
  const Transitions t = make_transitions(lengths);
  Eigen::MatrixXd Xin(t.in.size(), X.cols()), Xout(t.in.size(), X.cols());
  for (std::size_t i = 0; i < t.in.size(); ++i) {
    Xin.row(static_cast<Eigen::Index>(i)) = X.row(t.in[i]);
    Xout.row(static_cast<Eigen::Index>(i)) = X.row(t.out[i]);
  }
  Eigen::MatrixXd KY, KX;
  beta.matrix(X, KY);
  alpha.matrix(Xin, KX);
  double L = lambda * gp_energy(KX, Xout) + gp_energy(KY, Y * w.asDiagonal()) -
             static_cast<double>(Y.rows()) * w.array().log().sum();
  for (int s : t.starts) L += 0.5 * X.row(s).squaredNorm();
  L += std::log(beta.beta1 * beta.beta2 * beta.beta3) +
       std::log(alpha.alpha1 * alpha.alpha2 * alpha.alpha3 * alpha.alpha4);
  return L;
}

struct Problem {
  Eigen::MatrixXd X, Y;
  std::vector<int> lengths{6, 7};
  RbfKernel beta{1.1, 0.8, 40.0};
  LinearRbfKernel alpha{0.9, 1.2, 0.3, 20.0};
  Eigen::VectorXd w;
};

Problem two_sequences() {
  Problem p;
  p.Y = testdata::periodic_motion(13, 4, 21);
  p.Y.rowwise() -= p.Y.colwise().mean();
  p.X = testdata::uniform(13, 3, 22, -1, 1);
  p.w = Eigen::Vector4d(1.0, 0.7, 1.4, 2.0);
  return p;
}

TEST(Sequences, TransitionsSkipSequenceBoundaries) {
  const Transitions t = make_transitions({3, 4});
  EXPECT_EQ(t.in, (std::vector<int>{0, 1, 3, 4, 5}));
  EXPECT_EQ(t.out, (std::vector<int>{1, 2, 4, 5, 6}));
  EXPECT_EQ(t.starts, (std::vector<int>{0, 3}));
  EXPECT_EQ(resolve_sequence_lengths({}, 5, "test"), std::vector<int>{5});
  EXPECT_THROW(resolve_sequence_lengths({2, 2}, 5, "test"), InvalidArgument);
  EXPECT_THROW(resolve_sequence_lengths({1, 4}, 5, "test", 2), InvalidArgument);
}

TEST(Sequences, ClosedSequencesLoopBackToTheirStart) {
  const Transitions t = make_transitions({3, 4}, {false, true});
  EXPECT_EQ(t.in, (std::vector<int>{0, 1, 3, 4, 5, 6})) << "the closed sequence's last row leads back";
  EXPECT_EQ(t.out, (std::vector<int>{1, 2, 4, 5, 6, 3})) << "to its own first row, not the other sequence's";
  EXPECT_EQ(t.starts, (std::vector<int>{0, 3}));
  EXPECT_EQ(make_transitions({3, 4}, {}).in.size(), 5u) << "no flags: every sequence open";
  EXPECT_THROW(make_transitions({3, 4}, {true}), InvalidArgument) << "one flag per sequence";
}

TEST(TrainingData, CompleteCyclesAreClosedAutomatically) {
  // A full period (it returns to within one step of its start) stacked on half a period (it
  // ends on the far side of the cycle).
  Eigen::MatrixXd poses(30, 6);
  poses.topRows(20) = testdata::periodic_motion(20, 6, 7, 20.0);
  poses.bottomRows(10) = testdata::periodic_motion(10, 6, 7, 20.0);
  const std::vector<double> ratio = closure_ratios(poses, {20, 10});
  ASSERT_EQ(ratio.size(), 2u);
  EXPECT_LT(ratio[0], 1.5) << "a full cycle ends one step before its start";
  EXPECT_GT(ratio[1], TrainingDataOptions::kClosureRatio) << "half a cycle ends across the loop";
  TrainingDataOptions o;
  EXPECT_EQ(make_training_set(poses, {20, 10}, o).closed, (std::vector<bool>{true, false})) << "automatic";
  o.subsample = 2;
  EXPECT_EQ(make_training_set(poses, {20, 10}, o).closed, (std::vector<bool>{true, false})) << "automatic, subsampled";
  o.subsample = 1;
  o.close_cycles = CloseCycles::Always;
  EXPECT_EQ(make_training_set(poses, {20, 10}, o).closed, (std::vector<bool>{true, true})) << "always";
  o.close_cycles = CloseCycles::Never;
  EXPECT_EQ(make_training_set(poses, {20, 10}, o).closed, (std::vector<bool>{false, false})) << "never";
  o.close_cycles = CloseCycles::Always;
  o.replicate_first_pose = true;
  EXPECT_EQ(make_training_set(poses, {20, 10}, o).closed, (std::vector<bool>{false, false}))
      << "replicated first poses link the end already";
  EXPECT_EQ(parse_close_cycles("never"), CloseCycles::Never);
  EXPECT_THROW(parse_close_cycles("sometimes"), InvalidArgument);
}

TEST(Gpdm, ClosedCycleDynamicsKeepGoingPastTheEnd) {
  // One gait-like cycle. Open, the end of the training sequence is a dead end of the dynamics:
  // the mean prediction there has no example of what follows. Closed, the loop transition is
  // learned and a mean rollout goes round again and again.
  const Eigen::MatrixXd poses = testdata::periodic_motion(20, 8, 41, 20.0);
  auto rollout_wraps = [&](CloseCycles close, int* transitions) {
    GpdmOptions options;
    options.optimizer.max_iterations = 200;
    options.data.close_cycles = close;
    const Gpdm model = Gpdm::learn(poses, {20}, options);
    *transitions = model.dynamics().size();
    const Eigen::MatrixXd& X = model.latent_positions();
    DynamicsPrior::Workspace ws(model.dynamics());
    Eigen::VectorXd x = X.row(0).transpose(), next(X.cols());
    int wraps = 0;
    bool reached_end = false;
    for (int t = 0; t < 80; ++t) {
      model.dynamics().mean(x, ws, next);
      x = next;
      Eigen::Index nearest = 0;
      (X.rowwise() - x.transpose()).rowwise().squaredNorm().minCoeff(&nearest);
      if (nearest >= 15) reached_end = true;
      if (reached_end && nearest <= 4) {
        ++wraps;
        reached_end = false;
      }
    }
    return wraps;
  };
  int closed_transitions = 0, open_transitions = 0;
  const int closed_wraps = rollout_wraps(CloseCycles::Automatic, &closed_transitions);
  // (The open model's rollout is not asserted: on one cycle its embedding happens to place the
  // end beside the start; with several training cycles it often does not, docs/results/generalise.md.)
  (void)rollout_wraps(CloseCycles::Never, &open_transitions);
  EXPECT_EQ(closed_transitions, 20) << "19 steps and the loop";
  EXPECT_EQ(open_transitions, 19);
  EXPECT_GE(closed_wraps, 3) << "80 mean steps of a closed 20-pose cycle go round several times";
}

TEST(Gpdm, ClosedFlagsSurviveTheModelFile) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(30, 6, 9, 20.0);  // 1.5 cycles
  Eigen::MatrixXd stacked(50, 6);
  stacked.topRows(20) = testdata::periodic_motion(20, 6, 9, 20.0);
  stacked.bottomRows(30) = poses;
  GpdmOptions options;
  options.optimizer.max_iterations = 20;
  const Gpdm model = Gpdm::learn(stacked, {20, 30}, options);
  ASSERT_EQ(model.closed_sequences(), (std::vector<bool>{true, false}));
  const auto file = priortrack::testing::temp_dir("gpdm_closed") / "m.model";
  model.save(file);
  const Gpdm back = Gpdm::load(file);
  EXPECT_EQ(back.closed_sequences(), model.closed_sequences());
  EXPECT_EQ(back.dynamics().size(), 20 + 29);
  Eigen::VectorXd a(3), b(3);
  DynamicsPrior::Workspace wa(model.dynamics()), wb(back.dynamics());
  model.dynamics().mean(model.latent_positions().row(19).transpose(), wa, a);
  back.dynamics().mean(back.latent_positions().row(19).transpose(), wb, b);
  EXPECT_LT((a - b).norm(), 1e-9) << "the loaded model predicts the same loop step";
}

TEST(GpdmObjective, ValueIsEquation612And613) {
  const Problem p = two_sequences();
  for (double lambda : {1.0, 4.0 / 3.0}) {
    GpdmObjective f(p.Y, p.lengths, 3, lambda, 0.0);
    const Eigen::VectorXd params = f.pack(p.X, p.beta, p.alpha, p.w);
    double value = 0;
    ASSERT_TRUE(f.evaluate(params.data(), &value, nullptr));
    EXPECT_NEAR(value, direct_gpdm_objective(p.X, p.Y, p.lengths, p.beta, p.alpha, p.w, lambda), 1e-9)
        << "lambda " << lambda;
    const GpdmObjective::Terms t = f.terms(params);
    EXPECT_NEAR(t.total, value, 1e-10);
  }
  // Balancing multiplies exactly the dynamics terms.
  GpdmObjective plain(p.Y, p.lengths, 3, 1.0, 0.0), balanced(p.Y, p.lengths, 3, 4.0 / 3.0, 0.0);
  const Eigen::VectorXd params = plain.pack(p.X, p.beta, p.alpha, p.w);
  const auto a = plain.terms(params), b = balanced.terms(params);
  EXPECT_NEAR(b.dynamics, 4.0 / 3.0 * a.dynamics, 1e-10);
  EXPECT_NEAR(b.reconstruction, a.reconstruction, 1e-12);
  EXPECT_NEAR(b.start_prior, a.start_prior, 1e-15);
  EXPECT_NEAR(b.hyper_prior, a.hyper_prior, 1e-15);
}

TEST(GpdmObjective, GradientMatchesCentralDifferences) {
  const Problem p = two_sequences();
  struct Case {
    std::vector<int> lengths;
    double lambda, kappa2;
    const char* name;
    std::vector<bool> closed = {};
  };
  for (const Case& c : {Case{{13}, 1.0, 0.0, "one sequence"}, Case{{6, 7}, 1.0, 0.0, "two sequences"},
                        Case{{4, 4, 5}, 4.0 / 3.0, 0.0, "balanced, three sequences"},
                        Case{{6, 7}, 1.0, 50.0, "W prior"},
                        Case{{6, 7}, 1.0, 0.0, "one closed sequence", {false, true}},
                        Case{{13}, 1.0, 0.0, "closed", {true}}}) {
    GpdmObjective f(p.Y, c.lengths, 3, c.lambda, c.kappa2);
    f.close_sequences(c.closed);
    const Eigen::VectorXd params = f.pack(p.X, p.beta, p.alpha, p.w);
    Eigen::VectorXd g(f.num_parameters());
    double value = 0;
    ASSERT_TRUE(f.evaluate(params.data(), &value, g.data())) << c.name;
    auto F = [&](const Eigen::VectorXd& q) {
      double v = 0;
      EXPECT_TRUE(f.evaluate(q.data(), &v, nullptr));
      return v;
    };
    EXPECT_TRUE(jacobians_match(g, numeric_gradient(F, params), 1e-6, c.name));
  }
  GpdmObjective fixed(p.Y, p.lengths, 3, 1.0, 0.0, &p.X);
  EXPECT_EQ(fixed.num_parameters(), 3 + 4 + 4);
  const Eigen::VectorXd params = fixed.pack(p.X, p.beta, p.alpha, p.w);
  Eigen::VectorXd g(fixed.num_parameters());
  double value = 0;
  ASSERT_TRUE(fixed.evaluate(params.data(), &value, g.data()));
  auto F = [&](const Eigen::VectorXd& q) {
    double v = 0;
    EXPECT_TRUE(fixed.evaluate(q.data(), &v, nullptr));
    return v;
  };
  EXPECT_TRUE(jacobians_match(g, numeric_gradient(F, params), 1e-6, "fixed latent positions"));
}

TEST(GpdmObjective, FixedDynamicsHyperparameters) {
  const Problem p = two_sequences();
  GpdmObjective f(p.Y, p.lengths, 3, 1.0, 0.0, nullptr, &p.alpha);
  EXPECT_EQ(f.num_parameters(), 13 * 3 + 3 + 4);
  const Eigen::VectorXd params = f.pack(p.X, p.beta, LinearRbfKernel{9, 9, 9, 9}, p.w);
  double value = 0;
  Eigen::VectorXd g(f.num_parameters());
  ASSERT_TRUE(f.evaluate(params.data(), &value, g.data()));
  EXPECT_NEAR(value, direct_gpdm_objective(p.X, p.Y, p.lengths, p.beta, p.alpha, p.w, 1.0), 1e-9);
  LinearRbfKernel alpha;
  f.unpack(params, nullptr, nullptr, &alpha, nullptr);
  EXPECT_EQ(alpha.alpha2, p.alpha.alpha2);
  auto F = [&](const Eigen::VectorXd& q) {
    double v = 0;
    EXPECT_TRUE(f.evaluate(q.data(), &v, nullptr));
    return v;
  };
  EXPECT_TRUE(jacobians_match(g, numeric_gradient(F, params), 1e-6, "gradient with fixed alpha"));
}

TEST(GpdmObjective, LatentScalingDirectionIsUnboundedBelow) {
  // X -> sX with beta2/s^2, alpha1 s^2, alpha2/s^2, alpha4/s^2 changes L by exactly
  // (lambda d N' - 4) ln s + (s^2 - 1) sum |x_1|^2 / 2 (documented in gpdm.h).
  const Problem p = two_sequences();
  for (double lambda : {1.0, 2.0}) {
    GpdmObjective f(p.Y, p.lengths, 3, lambda, 0.0);
    const auto base = f.terms(f.pack(p.X, p.beta, p.alpha, p.w));
    const double x1 = 0.5 * (p.X.row(0).squaredNorm() + p.X.row(6).squaredNorm());
    for (double s : {0.5, 0.1}) {
      const RbfKernel beta{p.beta.beta1, p.beta.beta2 / (s * s), p.beta.beta3};
      const LinearRbfKernel alpha{p.alpha.alpha1 * s * s, p.alpha.alpha2 / (s * s), p.alpha.alpha3,
                                  p.alpha.alpha4 / (s * s)};
      const auto scaled = f.terms(f.pack(s * p.X, beta, alpha, p.w));
      const double expected = (lambda * 3 * 11 - 4) * std::log(s) + (s * s - 1) * x1;
      EXPECT_NEAR(scaled.total - base.total, expected, 1e-8) << "lambda " << lambda << " s " << s;
    }
  }
}

// A GPDM assembled from parts (no learning) for the prediction tests.
Gpdm assembled_model(double beta3 = 100.0) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(24, 5, 31, 12.0);
  TrainingSet data = make_training_set(poses, {12, 12});
  Eigen::MatrixXd X(24, 2);
  for (int t = 0; t < 24; ++t) {
    const double a = 2.0 * 3.14159265358979 * t / 12.0;
    X.row(t) << std::cos(a) * (t < 12 ? 1.0 : 1.3), std::sin(a) * (t < 12 ? 1.0 : 1.3);
  }
  return Gpdm(std::move(data), X, RbfKernel{1.0, 2.0, beta3}, LinearRbfKernel{0.8, 1.5, 0.2, 400.0},
              Eigen::VectorXd::Ones(5), 1.0);
}

TEST(DynamicsPrior, MeanFollowsTrainingTransitionsAndDerivativesMatch) {
  const Gpdm model = assembled_model();
  const DynamicsPrior& dyn = model.dynamics();
  EXPECT_EQ(dyn.size(), 24) << "two complete cycles of 12, each closed into a loop (training_data.h)";
  DynamicsPrior::Workspace ws(dyn);
  Eigen::VectorXd next(2);
  for (int i = 0; i < dyn.size(); ++i) {
    dyn.mean(dyn.inputs().row(i).transpose(), ws, next);
    EXPECT_LT((next - dyn.outputs().row(i).transpose()).norm(), 0.05) << "transition " << i;
  }
  const Eigen::VectorXd x = Eigen::Vector2d(0.7, -0.4);
  Eigen::MatrixXd J_mean;
  Eigen::VectorXd J_var;
  const double var = dyn.predict(x, ws, next, &J_mean, &J_var);
  EXPECT_NEAR(var, dyn.variance(x, ws), 1e-15);
  auto mean_of = [&](const Eigen::VectorXd& z) {
    DynamicsPrior::Workspace w2(dyn);
    Eigen::VectorXd out(2);
    dyn.mean(z, w2, out);
    return out;
  };
  auto var_of = [&](const Eigen::VectorXd& z) {
    DynamicsPrior::Workspace w2(dyn);
    return dyn.variance(z, w2);
  };
  EXPECT_TRUE(jacobians_match(J_mean, numeric_jacobian(mean_of, x), 1e-7, "d mu_X/dx"));
  // sigma_X^2 is a difference of O(1) terms with a small result: allow for the cancellation.
  EXPECT_TRUE(jacobians_match(J_var, numeric_gradient(var_of, x), 1e-6, "d sigma_X^2/dx", 1e-3));
  // Far from the training inputs the prediction is uncertain.
  const Eigen::Vector2d far(30, 30);
  EXPECT_GT(dyn.variance(far, ws), 100.0 * dyn.variance(dyn.inputs().row(3).transpose(), ws));
}

TEST(DynamicsPrior, WindowEnergyIsTheConditionalOfTheJointDensity) {
  const Gpdm model = assembled_model();
  const DynamicsPrior& dyn = model.dynamics();
  const Eigen::Vector2d x0(1.0, 0.05);
  Eigen::MatrixXd window(3, 2);
  window << 0.85, 0.5, 0.5, 0.85, 0.02, 1.0;
  // Joint over training + window transitions minus the training marginal (eq. 6.14).
  Eigen::MatrixXd Xin(dyn.size() + 3, 2), Xout(dyn.size() + 3, 2);
  Xin << dyn.inputs(), x0.transpose(), window.topRows(2);
  Xout << dyn.outputs(), window;
  Eigen::MatrixXd K_all, K_train;
  dyn.kernel().matrix(Xin, K_all);
  dyn.kernel().matrix(dyn.inputs(), K_train);
  const double expected = gp_energy(K_all, Xout) - gp_energy(K_train, dyn.outputs());
  EXPECT_NEAR(dyn.window_energy(x0, window, 1.0), expected, 1e-8);
  EXPECT_NEAR(dyn.window_energy(x0, window, kTrackingDynamicsLambda), 0.5 * expected, 1e-8) << "annealing exponent";
  // T = 1: the one-step Gaussian N(x1; mu_X(x0), sigma_X^2(x0) I).
  DynamicsPrior::Workspace ws(dyn);
  Eigen::VectorXd mu(2);
  const double var = dyn.predict(x0, ws, mu);
  const Eigen::Vector2d x1 = window.row(0).transpose();
  EXPECT_NEAR(dyn.window_energy(x0, window.topRows(1), 1.0), std::log(var) + 0.5 * (x1 - mu).squaredNorm() / var, 1e-9);
}

TEST(DynamicsPrior, WindowGradientsAndResidualsMatchCentralDifferences) {
  const Gpdm model = assembled_model();
  const DynamicsPrior& dyn = model.dynamics();
  const Eigen::Vector2d x0 = dyn.inputs().row(0).transpose() + Eigen::Vector2d(0.05, -0.1);
  for (int T : {1, 2, 3}) {
    // A window near the training trajectory (as when tracking), perturbed.
    const Eigen::MatrixXd window = dyn.outputs().topRows(T) + testdata::uniform(T, 2, 50 + T, -0.2, 0.2);
    const Eigen::VectorXd flat = Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(window.transpose()).data(), 2 * T);
    auto unflat = [T](const Eigen::VectorXd& v) {
      return Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(v.data(), 2, T).transpose());
    };
    auto flatten = [](const Eigen::MatrixXd& m) {
      const Eigen::MatrixXd t = m.transpose();
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(t.data(), t.size()));
    };
    for (double lambda : {1.0, 0.5}) {
      const std::string name = "T=" + std::to_string(T) + " lambda=" + std::to_string(lambda);
      Eigen::MatrixXd J_energy, J_logdet, J_r;
      const double energy = dyn.window_energy(x0, window, lambda, &J_energy);
      const double logdet = dyn.window_log_det(x0, window, lambda, &J_logdet);
      Eigen::VectorXd r;
      dyn.window_residuals(x0, window, lambda, r, &J_r);
      EXPECT_NEAR(0.5 * r.squaredNorm() + logdet, energy, 1e-10) << name;
      const Eigen::VectorXd g_energy = numeric_gradient(
          [&](const Eigen::VectorXd& v) { return dyn.window_energy(x0, unflat(v), lambda); }, flat);
      EXPECT_TRUE(jacobians_match(flatten(J_energy), g_energy, 1e-6, "dE_dyn/dwindow " + name));
      // C is a difference of O(1) terms that ends near the noise floor, so ln|C| carries
      // rounding noise of ~1e-12: a larger step keeps that out of the central difference.
      const Eigen::VectorXd g_logdet = numeric_gradient(
          [&](const Eigen::VectorXd& v) { return dyn.window_log_det(x0, unflat(v), lambda); }, flat, 1e-5);
      EXPECT_TRUE(jacobians_match(flatten(J_logdet), g_logdet, 1e-6, "d logdet/dwindow " + name));
      const Eigen::MatrixXd num_J_r = numeric_jacobian(
          [&](const Eigen::VectorXd& v) {
            Eigen::VectorXd out;
            dyn.window_residuals(x0, unflat(v), lambda, out);
            return out;
          },
          flat);
      EXPECT_TRUE(jacobians_match(J_r, num_J_r, 1e-6, "dr/dwindow " + name));
      // The combined call (one factorisation) gives exactly the separate results.
      Eigen::VectorXd r2;
      Eigen::MatrixXd J_r2, J_logdet2;
      const double logdet2 = dyn.window_residuals_and_log_det(x0, window, lambda, r2, &J_r2, &J_logdet2);
      EXPECT_DOUBLE_EQ(logdet2, logdet) << name;
      EXPECT_LT((r2 - r).norm(), 1e-14 * (1 + r.norm())) << name;
      EXPECT_LT((J_r2 - J_r).norm(), 1e-12 * (1 + J_r.norm())) << name;
      EXPECT_LT((J_logdet2 - J_logdet).norm(), 1e-12 * (1 + J_logdet.norm())) << name;
      // Through a cache, as a solver calls it: values only, then derivatives at the same window
      // (the cached conditionals), another window, and back: always the uncached results.
      DynamicsPrior::WindowCache cache;
      const Eigen::MatrixXd other = window + testdata::uniform(T, 2, 70 + T, -0.05, 0.05);
      Eigen::VectorXd rc;
      Eigen::MatrixXd J_rc, J_ldc;
      EXPECT_DOUBLE_EQ(dyn.window_residuals_and_log_det(x0, window, lambda, rc, nullptr, nullptr, &cache), logdet) << name;
      EXPECT_LT((rc - r).norm(), 1e-14 * (1 + r.norm())) << name << " cached, values";
      dyn.window_residuals_and_log_det(x0, window, lambda, rc, &J_rc, &J_ldc, &cache);
      EXPECT_LT((J_rc - J_r).norm(), 1e-12 * (1 + J_r.norm())) << name << " cached, then derivatives";
      EXPECT_LT((J_ldc - J_logdet).norm(), 1e-12 * (1 + J_logdet.norm())) << name << " cached, then derivatives";
      Eigen::VectorXd ro, rco;
      Eigen::MatrixXd J_ro, J_rco;
      dyn.window_residuals(x0, other, lambda, ro, &J_ro);
      dyn.window_residuals_and_log_det(x0, other, lambda, rco, &J_rco, nullptr, &cache);
      EXPECT_LT((rco - ro).norm(), 1e-14 * (1 + ro.norm())) << name << " cached, another window";
      EXPECT_LT((J_rco - J_ro).norm(), 1e-12 * (1 + J_ro.norm())) << name << " cached, another window";
      dyn.window_residuals_and_log_det(x0, window, lambda, rc, &J_rc, nullptr, &cache);
      EXPECT_LT((J_rc - J_r).norm(), 1e-12 * (1 + J_r.norm())) << name << " cached, back";
      // Gauss-Newton consistency: J^T r + d(logdet) = dE.
      EXPECT_LT((J_r.transpose() * r + flatten(J_logdet) - flatten(J_energy)).norm(), 1e-8 * (1 + J_energy.norm()))
          << name;
    }
  }
  EXPECT_THROW(dyn.window_energy(x0, Eigen::MatrixXd::Zero(2, 3), 1.0), InvalidArgument);
  EXPECT_THROW(dyn.window_energy(x0, Eigen::MatrixXd::Zero(2, 2), 0.0), InvalidArgument);
}

TEST(Gpdm, WindowEnergyCombinesDynamicsAndReconstruction) {
  const Gpdm model = assembled_model();
  const Eigen::Vector2d x0(1.0, 0.0);
  Eigen::MatrixXd Xw(2, 2), Yw(2, 5);
  Xw << 0.85, 0.5, 0.5, 0.85;
  Yw = model.mean_poses(Xw) + testdata::uniform(2, 5, 61, -0.1, 0.1);
  Eigen::MatrixXd J_X, J_Y;
  const double e = model.window_energy(x0, Xw, Yw, 0.5, &J_X, &J_Y);
  PosePrior::Workspace ws(model.pose_prior());
  const double expected = model.dynamics().window_energy(x0, Xw, 0.5) +
                          model.pose_prior().neg_log_likelihood(Xw.row(0).transpose(), Yw.row(0).transpose(), ws) +
                          model.pose_prior().neg_log_likelihood(Xw.row(1).transpose(), Yw.row(1).transpose(), ws);
  EXPECT_NEAR(e, expected, 1e-10);
  const Eigen::VectorXd gx = numeric_gradient(
      [&](const Eigen::VectorXd& v) {
        return model.window_energy(x0, Eigen::Map<const Eigen::MatrixXd>(v.data(), 2, 2), Yw, 0.5);
      },
      Eigen::Map<const Eigen::VectorXd>(Xw.data(), 4));
  EXPECT_TRUE(jacobians_match(Eigen::Map<const Eigen::VectorXd>(J_X.data(), 4), gx, 1e-6, "dE/dX'"));
  const Eigen::VectorXd gy = numeric_gradient(
      [&](const Eigen::VectorXd& v) {
        return model.window_energy(x0, Xw, Eigen::Map<const Eigen::MatrixXd>(v.data(), 2, 5), 0.5);
      },
      Eigen::Map<const Eigen::VectorXd>(Yw.data(), 10));
  EXPECT_TRUE(jacobians_match(Eigen::Map<const Eigen::VectorXd>(J_Y.data(), 10), gy, 1e-6, "dE/dY'"));
}

TEST(DynamicsPrior, SamplingModes) {
  const Gpdm model = assembled_model();
  const DynamicsPrior& dyn = model.dynamics();
  const Eigen::VectorXd x0 = dyn.inputs().row(0).transpose();
  const Eigen::MatrixXd mean_path = dyn.sample(x0, 10, 1, DynamicsSampling::kMean);
  DynamicsPrior::Workspace ws(dyn);
  Eigen::VectorXd next(2);
  dyn.mean(mean_path.row(4).transpose(), ws, next);
  EXPECT_LT((mean_path.row(5).transpose() - next).norm(), 1e-14);
  const Eigen::MatrixXd a = dyn.sample(x0, 10, 7, DynamicsSampling::kMarginal);
  EXPECT_EQ(a, dyn.sample(x0, 10, 7, DynamicsSampling::kMarginal)) << "same seed, same sample";
  EXPECT_NE(a, dyn.sample(x0, 10, 8, DynamicsSampling::kMarginal));
  // Each marginal step is the predictive mean at the previous sampled state plus sigma z,
  // z ~ N(0, I): the standardised steps of the 9 transitions (18 values) have a mean square
  // near 1 (chi-square/18: 99.9 % of draws fall in [0.25, 2.4]).
  double mean_square = 0.0;
  for (Eigen::Index t = 1; t < a.rows(); ++t) {
    Eigen::VectorXd predicted(2);
    dyn.mean(a.row(t - 1).transpose(), ws, predicted);
    const double sigma = std::sqrt(dyn.variance(a.row(t - 1).transpose(), ws));
    mean_square += ((a.row(t).transpose() - predicted) / sigma).squaredNorm();
  }
  mean_square /= static_cast<double>((a.rows() - 1) * a.cols());
  EXPECT_GT(mean_square, 0.25) << "the marginal sample follows the mean too closely";
  EXPECT_LT(mean_square, 2.4) << "the marginal sample strays further than its predictive spread";

  // Exact sequential sampling: the second step is drawn from the GP conditioned on the
  // training transitions plus the first sampled one. Reproduce it with the same draws.
  const Eigen::MatrixXd s = dyn.sample(x0, 2, 11, DynamicsSampling::kSequential);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double var0 = dyn.predict(x0, ws, next);
  Eigen::Vector2d x1 = next;
  for (int c = 0; c < 2; ++c) x1[c] += std::sqrt(var0) * normal(rng);
  EXPECT_LT((s.row(1).transpose() - x1).norm(), 1e-10) << "first step is the marginal draw";
  Eigen::MatrixXd Xin(dyn.size() + 1, 2), Xout(dyn.size() + 1, 2);
  Xin << dyn.inputs(), x0.transpose();
  Xout << dyn.outputs(), x1.transpose();
  const DynamicsPrior augmented(Xin, Xout, dyn.kernel());
  DynamicsPrior::Workspace wa(augmented);
  const double var1 = augmented.predict(x1, wa, next);
  Eigen::Vector2d x2 = next;
  for (int c = 0; c < 2; ++c) x2[c] += std::sqrt(var1) * normal(rng);
  EXPECT_LT((s.row(2).transpose() - x2).norm(), 1e-8) << "second step conditions on the first";
  EXPECT_THROW(dyn.sample(x0, -1, 1, DynamicsSampling::kMean), InvalidArgument);
}

TEST(Gpdm, LearnsASmoothEmbeddingOfTwoCycles) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(40, 8, 41, 20.0);
  GpdmOptions options;
  options.optimizer.max_iterations = 200;
  LearnSummary summary;
  const Gpdm model = Gpdm::learn(poses, {20, 20}, options, &summary);
  EXPECT_TRUE(summary.usable) << summary.brief();
  EXPECT_LT(summary.final_objective, summary.initial_objective);
  EXPECT_NEAR(model.learning_objective(), summary.final_objective, 1e-6 * std::abs(summary.final_objective) + 1e-9);
  EXPECT_EQ(model.model_type(), "gpdm");
  EXPECT_EQ(model.latent_dim(), 3);
  EXPECT_TRUE(model.latent_positions().allFinite());
  EXPECT_EQ(count_jumps(model.latent_positions(), model.sequence_lengths()), 0) << "smooth latent trajectories";
  // Mean predictions reproduce training poses; dynamics predict the next latent position.
  const Eigen::MatrixXd recon = model.mean_poses(model.latent_positions());
  EXPECT_LT((recon - poses).norm() / poses.norm(), 0.05);
  const Eigen::MatrixXd samples =
      model.dynamics().sample(model.latent_positions().row(0).transpose(), 30, 3, DynamicsSampling::kMarginal);
  const double extent = (model.latent_positions().colwise().maxCoeff() - model.latent_positions().colwise().minCoeff()).norm();
  for (int t = 0; t < samples.rows(); ++t)
    EXPECT_LT((model.latent_positions().rowwise() - samples.row(t)).rowwise().norm().minCoeff(), 0.5 * extent)
        << "fair samples stay near the training data (fig. 6.3f), step " << t;
}

TEST(GpdmObjective, ClosedFormScalesZeroTheScaleGradient) {
  const Problem p = two_sequences();
  for (double kappa2 : {0.0, 3.0}) {
    const Eigen::VectorXd w = closed_form_scales(p.X, p.Y, p.beta, kappa2);
    GpdmObjective f(p.Y, p.lengths, 3, 1.0, kappa2);
    const Eigen::VectorXd params = f.pack(p.X, p.beta, p.alpha, w);
    Eigen::VectorXd g(f.num_parameters());
    double value = 0;
    ASSERT_TRUE(f.evaluate(params.data(), &value, g.data()));
    EXPECT_LT(g.tail(4).norm(), 1e-9) << "dL/dln w at the closed-form W, kappa2 " << kappa2;
    // With W fixed it is not a parameter, and the rest of the gradient is unchanged.
    GpdmObjective fixed(p.Y, p.lengths, 3, 1.0, kappa2, nullptr, nullptr, &w);
    EXPECT_EQ(fixed.num_parameters(), f.num_parameters() - 4);
    const Eigen::VectorXd q = fixed.pack(p.X, p.beta, p.alpha, w);
    Eigen::VectorXd gq(fixed.num_parameters());
    double vq = 0;
    ASSERT_TRUE(fixed.evaluate(q.data(), &vq, gq.data()));
    EXPECT_NEAR(vq, value, 1e-12);
    EXPECT_LT((gq - g.head(fixed.num_parameters())).norm(), 1e-12);
  }
  Eigen::MatrixXd zero = p.Y;
  zero.col(1).setZero();
  EXPECT_THROW(closed_form_scales(p.X, zero, p.beta, 0.0), InvalidArgument);
  EXPECT_TRUE(closed_form_scales(p.X, zero, p.beta, 1e6).allFinite());
}

TEST(Gpdm, ReferenceScaleSchedule) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(24, 5, 45, 12.0);
  GpdmOptions options;
  options.scale_update_interval = 10;
  options.optimizer.method = OptimizerMethod::kScaledConjugateGradient;
  options.optimizer.max_iterations = 50;
  int reports = 0, last = 0;
  bool increasing = true;
  options.optimizer.progress = [&](const IterationReport& r) {
    increasing = increasing && r.iteration > last;
    last = r.iteration;
    ++reports;
  };
  LearnSummary summary;
  const Gpdm model = Gpdm::learn(poses, {}, options, &summary);
  EXPECT_EQ(summary.iterations, 50) << summary.brief();
  EXPECT_EQ(reports, 50);
  EXPECT_TRUE(increasing);
  EXPECT_NE(summary.message.find("closed form every 10"), std::string::npos) << summary.message;
  EXPECT_NEAR(summary.final_objective, model.learning_objective(), 1e-9 * std::abs(summary.final_objective));
  EXPECT_LT(summary.final_objective, summary.initial_objective);
}

TEST(Gpdm, FixedDynamicsHyperparametersStayFixed) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(30, 6, 44, 15.0);
  GpdmOptions options;
  options.optimize_dynamics_hyperparameters = false;
  options.initial_dynamics_kernel = LinearRbfKernel{0.1, 1.0, 0.9, 100.0};
  options.optimizer.max_iterations = 100;
  LearnSummary summary;
  const Gpdm model = Gpdm::learn(poses, {15, 15}, options, &summary);
  EXPECT_LT(summary.final_objective, summary.initial_objective) << summary.brief();
  EXPECT_EQ(model.dynamics_kernel().alpha1, 0.1);
  EXPECT_EQ(model.dynamics_kernel().alpha4, 100.0);
  EXPECT_NE(model.pose_kernel().beta1, 1.0) << "the pose kernel is still learned";
}

TEST(Gpdm, BalancedAndCyclicOptions) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(30, 9, 42, 15.0);
  GpdmOptions options;
  options.balanced = true;
  options.data.replicate_first_pose = true;
  options.optimizer.max_iterations = 60;
  const Gpdm model = Gpdm::learn(poses, {15, 15}, options);
  EXPECT_EQ(model.model_type(), "bgpdm");
  EXPECT_NEAR(model.dynamics_weight(), 9.0 / 3.0, 1e-15) << "lambda = D/d";
  EXPECT_EQ(model.sequence_lengths(), (std::vector<int>{16, 16})) << "first pose replicated at the end";
  EXPECT_EQ(model.size(), 32);
  EXPECT_TRUE(model.replica()[15]);
  EXPECT_TRUE(model.replica()[31]);
  EXPECT_FALSE(model.replica()[0]);
  EXPECT_EQ(model.training_poses().row(15), model.training_poses().row(0));
  EXPECT_EQ(model.dynamics().size(), 30);
  GpdmOptions explicit_weight;
  explicit_weight.dynamics_weight = 2.0;
  explicit_weight.optimizer.max_iterations = 5;
  EXPECT_NEAR(Gpdm::learn(poses, {15, 15}, explicit_weight).dynamics_weight(), 2.0, 0);
}

TEST(Gpdm, RefusesBadInput) {
  const Eigen::MatrixXd poses = testdata::periodic_motion(10, 3, 43);
  GpdmOptions options;
  EXPECT_THROW(Gpdm::learn(poses, {9, 1}, options), InvalidArgument) << "sequences need two poses";
  Eigen::MatrixXd constant = poses;
  constant.col(1).setZero();
  EXPECT_THROW(Gpdm::learn(constant, {}, options), InvalidArgument);
  options.latent_dim = 0;
  EXPECT_THROW(Gpdm::learn(poses, {}, options), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::gp
