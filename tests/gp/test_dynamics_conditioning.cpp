// Window conditionals of the GPDM dynamics with the tiny noise variances that Balanced GPDMs
// learn (alpha4 ~ 3e6 .. 1e8 on the CMU walks): C = K_** - K_*^T K_X^-1 K_* must stay positive
// definite (its spectrum is >= 1/alpha4 exactly, gp/dynamics_prior.h), the energies must match
// an extended-precision evaluation, and the gradients must match central differences.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "priortrack/core/error.h"
#include "priortrack/gp/dynamics_prior.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

using priortrack::testing::jacobians_match;
using priortrack::testing::numeric_gradient;
using priortrack::testing::numeric_jacobian;

using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

// The shape of a learned Balanced GPDM of four walks at 30 Hz (cf. docs/results/gp.md): four
// sequences of 78 latent points, each about two gait cycles along one closed 3-D loop, the
// sequences' loops a few hundredths apart, so that the ~300 training inputs nearly repeat and
// K_X is as ill-conditioned as the learned models' (their explicit-inverse conditional loses
// positive definiteness on most windows). The dynamics are a smooth map (a rotation along the
// loop) plus a deterministic wobble of 1e-4, the order of the learned noise.
struct Trajectory {
  Eigen::MatrixXd X_in, X_out;
};
Eigen::RowVector3d loop_point(double phase, double radius, int row) {
  const Eigen::RowVector3d wobble(1e-4 * std::sin(1.7 * row), 1e-4 * std::cos(2.3 * row), 1e-4 * std::sin(0.9 * row));
  return Eigen::RowVector3d(radius * std::cos(phase), radius * std::sin(phase), 0.3 * std::sin(2.0 * phase)) + wobble;
}
Trajectory four_walks() {
  const int sequences = 4, length = 78;
  const double step = 2.0 * std::numbers::pi / 37.0;
  Trajectory tr;
  tr.X_in.resize(sequences * (length - 1), 3);
  tr.X_out.resize(sequences * (length - 1), 3);
  int row = 0;
  for (int s = 0; s < sequences; ++s) {
    const double radius = 1.0 + 0.02 * s, phase0 = 0.3 * s;
    for (int t = 0; t + 1 < length; ++t, ++row) {
      tr.X_in.row(row) = loop_point(phase0 + step * t, radius, row);
      tr.X_out.row(row) = loop_point(phase0 + step * (t + 1), radius, row + 1);
    }
  }
  return tr;
}

// The learned models' dynamics kernels (alpha1..3 as in docs/results/gp.md) with a given noise.
LinearRbfKernel learned_like_kernel(double alpha4) { return LinearRbfKernel{0.6, 1.5, 0.8, alpha4}; }

// lambda (d/2 ln|C| + 1/2 tr(C^-1 E E^T)) in long double, straight from the definitions, with
// the factorisation of K_X done once per model.
class Reference {
 public:
  explicit Reference(const DynamicsPrior& dyn)
      : dyn_(dyn), llt_(kernel_matrix(dyn.inputs(), dyn.inputs(), true)), Kinv_X_out_(llt_.solve(dyn.outputs().cast<long double>())) {}

  double energy(const Eigen::VectorXd& previous, const Eigen::MatrixXd& window, double lambda) const {
    const Eigen::Index T = window.rows(), d = window.cols();
    Eigen::MatrixXd X_in_new(T, d);
    X_in_new.row(0) = previous.transpose();
    if (T > 1) X_in_new.bottomRows(T - 1) = window.topRows(T - 1);
    const MatrixL Ks = kernel_matrix(dyn_.inputs(), X_in_new, false);
    const MatrixL C = kernel_matrix(X_in_new, X_in_new, true) - Ks.transpose() * llt_.solve(Ks);
    const MatrixL E = window.cast<long double>() - Ks.transpose() * Kinv_X_out_;
    const Eigen::LLT<MatrixL> llt_c(C);
    EXPECT_EQ(llt_c.info(), Eigen::Success) << "the long double C is not positive definite";
    long double log_det = 0;
    for (Eigen::Index i = 0; i < T; ++i) log_det += 2.0L * std::log(llt_c.matrixL()(i, i));
    const long double trace = (E.transpose() * llt_c.solve(E)).trace();
    return static_cast<double>(lambda * (0.5L * d * log_det + 0.5L * trace));
  }

 private:
  long double kernel_value(const Eigen::VectorXd& a, const Eigen::VectorXd& b, bool same) const {
    const LinearRbfKernel& k = dyn_.kernel();
    const Eigen::Matrix<long double, Eigen::Dynamic, 1> al = a.cast<long double>(), bl = b.cast<long double>();
    long double v = static_cast<long double>(k.alpha1) * std::exp(-0.5L * k.alpha2 * (al - bl).squaredNorm()) +
                    static_cast<long double>(k.alpha3) * al.dot(bl);
    if (same) v += 1.0L / static_cast<long double>(k.alpha4);
    return v;
  }
  MatrixL kernel_matrix(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, bool same_set) const {
    MatrixL K(A.rows(), B.rows());
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      for (Eigen::Index j = 0; j < B.rows(); ++j)
        K(i, j) = kernel_value(A.row(i).transpose(), B.row(j).transpose(), same_set && i == j);
    return K;
  }

  const DynamicsPrior& dyn_;
  Eigen::LLT<MatrixL> llt_;
  MatrixL Kinv_X_out_;
};

// The textbook formula with the explicit inverse, which the fix replaced: is it positive
// definite here? (Shows that the windows below are the hard ones.)
bool explicit_inverse_formula_is_positive_definite(const DynamicsPrior& dyn, const Eigen::VectorXd& previous,
                                                   const Eigen::MatrixXd& window) {
  const Eigen::Index T = window.rows();
  Eigen::MatrixXd X_in_new(T, window.cols());
  X_in_new.row(0) = previous.transpose();
  if (T > 1) X_in_new.bottomRows(T - 1) = window.topRows(T - 1);
  Eigen::MatrixXd Ks, Kss;
  dyn.kernel().cross_covariance(dyn.inputs(), X_in_new, Ks);
  dyn.kernel().matrix(X_in_new, Kss);
  const Eigen::MatrixXd C = Kss - Ks.transpose() * dyn.inverse_kernel_matrix() * Ks;
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (C + C.transpose()));
  return llt.info() == Eigen::Success && llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0;
}

Eigen::VectorXd flatten(const Eigen::MatrixXd& m) {
  const Eigen::MatrixXd t = m.transpose();
  return Eigen::Map<const Eigen::VectorXd>(t.data(), t.size());
}
Eigen::MatrixXd unflatten(const Eigen::VectorXd& v, Eigen::Index T, Eigen::Index d) {
  return Eigen::Map<const Eigen::MatrixXd>(v.data(), d, T).transpose();
}

// Central differences with one Richardson step, (4 D(h/2) - D(h)) / 3, which cancels the h^2
// term. Why not simply a small step: near the data C is the noise floor plus a remainder, and
// the energies curve on latent scales ~ sqrt(1/alpha4) ~ 1e-4, so steps much below that see
// rounding, and steps near it need the truncation error removed.
Eigen::MatrixXd richardson_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
                                    double h) {
  return (4.0 * numeric_jacobian(f, x, 0.5 * h) - numeric_jacobian(f, x, h)) / 3.0;
}
Eigen::VectorXd richardson_gradient(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x, double h) {
  return (4.0 * numeric_gradient(f, x, 0.5 * h) - numeric_gradient(f, x, h)) / 3.0;
}

struct Case {
  std::string name;
  Eigen::VectorXd previous;
  Eigen::MatrixXd window;
};

std::vector<Case> hard_cases(const Trajectory& tr) {
  std::vector<Case> cases;
  // On the training trajectory: C is the noise floor plus a remainder of the same size.
  cases.push_back({"on-data T=3", tr.X_in.row(10).transpose(), tr.X_out.middleRows(10, 3)});
  cases.push_back({"on-data T=2", tr.X_in.row(200).transpose(), tr.X_out.middleRows(200, 2)});
  // Slightly off the data (what a tracker's iterations visit).
  Eigen::MatrixXd off = tr.X_out.middleRows(120, 3);
  off.col(2).array() += 0.05;
  cases.push_back({"near-data T=3", tr.X_in.row(120).transpose() + Eigen::Vector3d(0.03, -0.02, 0.05), off});
  // Far from the data: the linear term alpha3 |x|^2 dominates K_** and the subtraction.
  Eigen::MatrixXd far(3, 3);
  far << 6.0, 5.5, 4.0, 6.5, 5.0, 4.2, 7.0, 4.4, 4.5;
  cases.push_back({"far T=3", Eigen::Vector3d(5.5, 6.0, 3.8), far});
  Eigen::MatrixXd very_far(2, 3);
  very_far << 40.0, -35.0, 20.0, 41.0, -34.0, 21.0;
  cases.push_back({"very far T=2", Eigen::Vector3d(39.0, -36.0, 19.5), very_far});
  return cases;
}

TEST(DynamicsPriorConditioning, WindowsAlongTheTrainingDataArePositiveDefiniteAndAccurate) {
  // What the tracker evaluates: windows of 2-3 points on and near the training trajectory.
  const Trajectory tr = four_walks();
  int explicit_failures = 0, windows = 0;
  for (const double alpha4 : {3e6, 2.4e7, 1e8}) {
    const DynamicsPrior dyn(tr.X_in, tr.X_out, learned_like_kernel(alpha4));
    const Reference reference(dyn);
    const double lower = std::log(dyn.kernel().noise_variance());
    for (int i = 0; i + 3 < dyn.size(); i += 6) {
      for (const int T : {2, 3}) {
        for (const double offset : {0.0, 0.01, 0.1}) {
          const Eigen::VectorXd previous = dyn.inputs().row(i).transpose();
          const Eigen::MatrixXd window = dyn.outputs().middleRows(i, T).array() + offset;
          const std::string name = "alpha4=" + std::to_string(alpha4) + " row " + std::to_string(i) + " T=" +
                                   std::to_string(T) + " offset " + std::to_string(offset);
          ++windows;
          if (!explicit_inverse_formula_is_positive_definite(dyn, previous, window)) ++explicit_failures;
          double energy = 0, log_det = 0;
          ASSERT_NO_THROW({
            energy = dyn.window_energy(previous, window, 0.5);
            log_det = dyn.window_log_det(previous, window, 0.5);
          }) << name;
          // ln|C| >= T ln(1/alpha4): the bound the tracker's cost subtracts.
          EXPECT_GE(log_det, 0.5 * 0.5 * 3 * T * lower - 1e-9) << name;
          // Against long double: relative errors far below anything tracking could notice.
          const double expected = reference.energy(previous, window, 0.5);
          EXPECT_NEAR(energy, expected, 1e-6 * (1.0 + std::abs(expected))) << name;
        }
      }
    }
  }
  // The cases are the hard ones: the explicit-inverse formula breaks down on many of them.
  EXPECT_GT(explicit_failures, windows / 10) << "the explicit-inverse conditional failed on only " << explicit_failures << " of "
                                             << windows << " windows: the test would not catch a regression";
}

TEST(DynamicsPriorConditioning, TinyNoiseGradientsMatchCentralDifferences) {
  const Trajectory tr = four_walks();
  for (const double alpha4 : {3e6, 2.4e7, 1e8}) {
    const DynamicsPrior dyn(tr.X_in, tr.X_out, learned_like_kernel(alpha4));
    const Reference reference(dyn);
    for (const Case& c : hard_cases(tr)) {
      const Eigen::Index T = c.window.rows(), d = c.window.cols();
      for (const double lambda : {1.0, 0.5}) {  // 0.5: the tracking exponent (gpdm.h)
        const std::string name = c.name + " alpha4=" + std::to_string(alpha4) + " lambda=" + std::to_string(lambda);
        Eigen::MatrixXd J_energy, J_logdet, J_r;
        double energy = 0, logdet = 0;
        Eigen::VectorXd r;
        ASSERT_NO_THROW({
          energy = dyn.window_energy(c.previous, c.window, lambda, &J_energy);
          logdet = dyn.window_log_det(c.previous, c.window, lambda, &J_logdet);
          dyn.window_residuals(c.previous, c.window, lambda, r, &J_r);
        }) << name;
        ASSERT_TRUE(std::isfinite(energy) && r.allFinite() && J_r.allFinite() && J_energy.allFinite()) << name;
        EXPECT_NEAR(0.5 * r.squaredNorm() + logdet, energy, 1e-9 * (1.0 + std::abs(energy))) << name;
        EXPECT_NEAR(energy, reference.energy(c.previous, c.window, lambda), 1e-6 * (1.0 + std::abs(energy))) << name;

        const Eigen::VectorXd flat = flatten(c.window);
        // Differences with the analytic values shrink with h down to ~3e-5 (curvature across
        // the noise scale above, rounding below), where they are ~5e-5 of the largest entry.
        const double h = 3e-5, tol = 2e-4;
        const Eigen::VectorXd g_energy = richardson_gradient(
            [&](const Eigen::VectorXd& v) { return dyn.window_energy(c.previous, unflatten(v, T, d), lambda); }, flat, h);
        EXPECT_TRUE(jacobians_match(flatten(J_energy), g_energy, tol, "dE/dwindow " + name));
        const Eigen::VectorXd g_logdet = richardson_gradient(
            [&](const Eigen::VectorXd& v) { return dyn.window_log_det(c.previous, unflatten(v, T, d), lambda); }, flat, h);
        EXPECT_TRUE(jacobians_match(flatten(J_logdet), g_logdet, tol, "dlogdet/dwindow " + name));
        const Eigen::MatrixXd num_J_r = richardson_jacobian(
            [&](const Eigen::VectorXd& v) {
              Eigen::VectorXd out;
              dyn.window_residuals(c.previous, unflatten(v, T, d), lambda, out);
              return out;
            },
            flat, h);
        EXPECT_TRUE(jacobians_match(J_r, num_J_r, tol, "dr/dwindow " + name));
        EXPECT_LT((J_r.transpose() * r + flatten(J_logdet) - flatten(J_energy)).norm(), 1e-7 * (1 + J_energy.norm()))
            << "Gauss-Newton consistency " << name;
      }
    }
  }
}

TEST(DynamicsPriorConditioning, StoredModelsGiveTheSameWindows) {
  // from_precomputed refactorises K_X for the window conditionals: same values as the
  // constructor's factor, so the windows are bit-identical.
  const Trajectory tr = four_walks();
  const DynamicsPrior dyn(tr.X_in, tr.X_out, learned_like_kernel(2.4e7));
  const DynamicsPrior back = DynamicsPrior::from_precomputed(dyn.inputs(), dyn.outputs(), dyn.kernel(),
                                                             dyn.inverse_kernel_matrix(),
                                                             dyn.inverse_kernel_times_outputs(), dyn.jitter());
  for (const Case& c : hard_cases(tr)) {
    Eigen::MatrixXd J1, J2;
    EXPECT_EQ(dyn.window_energy(c.previous, c.window, 0.5, &J1), back.window_energy(c.previous, c.window, 0.5, &J2))
        << c.name;
    EXPECT_EQ(J1, J2) << c.name;
  }
}

TEST(DynamicsPriorConditioning, OnlyNonFiniteInputThrows) {
  const Trajectory tr = four_walks();
  const DynamicsPrior dyn(tr.X_in, tr.X_out, learned_like_kernel(1e8));
  // A window that repeats its previous point exactly (a stalled tracker) is fine.
  Eigen::MatrixXd repeated(2, 3);
  repeated << tr.X_in.row(5), tr.X_in.row(5);
  Eigen::MatrixXd J;
  EXPECT_NO_THROW(dyn.window_energy(tr.X_in.row(5).transpose(), repeated, 0.5, &J));
  EXPECT_TRUE(J.allFinite());
  Eigen::MatrixXd window = tr.X_out.topRows(2);
  window(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(dyn.window_energy(tr.X_in.row(0).transpose(), window, 0.5), InvalidArgument);
  window(1, 2) = std::numeric_limits<double>::infinity();
  Eigen::VectorXd r;
  EXPECT_THROW(dyn.window_residuals(tr.X_in.row(0).transpose(), window, 0.5, r), InvalidArgument);
  EXPECT_THROW(dyn.window_log_det(Eigen::Vector3d(0, std::nan(""), 0), tr.X_out.topRows(2), 0.5), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::gp
