// The learning kernels of src/gp/dense_core.h: every instruction-set build agrees with the
// baseline build, and the thread count never changes a bit of the objective, its gradient or a
// learned model.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cstring>

#include "gp/dense_core.h"
#include "gp/gp_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"

namespace priortrack::gp {
namespace {

namespace dense = detail::dense;

struct TermCase {
  Eigen::MatrixXd X, T;
  dense::KernelParams kernel;
  const char* name;
};

std::vector<TermCase> term_cases() {
  std::vector<TermCase> cases;
  // n = 300 > the column block, latent dimension 3; the RBF pose kernel and the dynamics kernel.
  cases.push_back({testdata::uniform(300, 3, 5), testdata::periodic_motion(300, 20, 6),
                   {dense::KernelKind::kRbf, 1.3, 0.7, 0.0, 0.05}, "rbf n=300"});
  cases.push_back({testdata::uniform(140, 3, 7), testdata::uniform(140, 3, 8),
                   {dense::KernelKind::kLinearRbf, 0.8, 1.4, 0.3, 0.02}, "linear+rbf n=140"});
  return cases;
}

struct TermOutput {
  double value = 0;
  Eigen::MatrixXd J_X, B;
  Eigen::Vector4d J_params;
};

TermOutput run_full(const dense::Implementation& impl, const TermCase& c, int threads) {
  const long n = c.X.rows(), d = c.X.cols(), k = c.T.cols();
  Eigen::VectorXd ws(static_cast<Eigen::Index>(dense::full_term_workspace(n, d, k)));
  TermOutput out;
  out.J_X.resize(n, d);
  out.B.resize(n, k);
  dense::FullTermArgs a;
  a.X = c.X.data();
  a.n = n;
  a.d = d;
  a.T = c.T.data();
  a.c = k;
  a.kernel = c.kernel;
  a.weight = 1.7;
  a.gradient = true;
  a.threads = threads;
  dense::FullTermResult r;
  r.J_X = out.J_X.data();
  r.B = out.B.data();
  EXPECT_TRUE(impl.full_term(a, ws.data(), r)) << impl.isa << " " << c.name;
  out.value = r.value;
  out.J_params = Eigen::Map<const Eigen::Vector4d>(r.J_log_params);
  return out;
}

TEST(DenseCore, EveryInstructionSetAgreesWithTheBaseline) {
  const dense::Implementation* baseline = dense::implementation("baseline");
  ASSERT_NE(baseline, nullptr);
  int compared = 0;
  for (const char* isa : {"avx2", "avx512"}) {
    const dense::Implementation* impl = dense::implementation(isa);
    if (!impl) continue;  // this CPU or build lacks it
    for (const TermCase& c : term_cases()) {
      const TermOutput a = run_full(*baseline, c, 1), b = run_full(*impl, c, 1);
      EXPECT_NEAR(b.value, a.value, 1e-10 * std::abs(a.value)) << isa << " " << c.name;
      EXPECT_LE((b.J_X - a.J_X).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, a.J_X.cwiseAbs().maxCoeff()))
          << isa << " " << c.name;
      EXPECT_LE((b.J_params - a.J_params).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, a.J_params.cwiseAbs().maxCoeff()))
          << isa << " " << c.name;
      ++compared;
    }
  }
  // On x86-64 builds with the dispatch (GCC/clang) the machine running the suite has AVX2.
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && dense::implementation("avx2"))
    EXPECT_GT(compared, 0);
  EXPECT_NE(dense::best_implementation().isa, nullptr);
}

TEST(DenseCore, TrackingProductsAgreeWithEigenInEveryInstructionSet) {
  // matvec and lower_solve (the tracker's K^-1 k and L^-1 k, L^-T v) against Eigen's own, on a
  // symmetric positive definite n = 315 matrix (the size of bench_tracking's prior).
  const Eigen::Index n = 315;
  const Eigen::MatrixXd A = testdata::uniform(n, n, 11);
  Eigen::MatrixXd K = A * A.transpose() / static_cast<double>(n);
  K.diagonal().array() += 0.1;
  const Eigen::MatrixXd L = K.llt().matrixL();
  const Eigen::VectorXd x = testdata::uniform(n, 1, 12).col(0);
  const Eigen::VectorXd Kx = K * x, Lx = L.triangularView<Eigen::Lower>().solve(x),
                        Ltx = L.triangularView<Eigen::Lower>().transpose().solve(x);
  for (const char* isa : {"baseline", "avx2", "avx512"}) {
    const dense::Implementation* impl = dense::implementation(isa);
    if (!impl) continue;
    Eigen::VectorXd y(n);
    impl->matvec(K.data(), n, n, x.data(), y.data());
    EXPECT_LE((y - Kx).cwiseAbs().maxCoeff(), 1e-12 * Kx.cwiseAbs().maxCoeff()) << isa << " matvec";
    Eigen::VectorXd b = x;
    impl->lower_solve(L.data(), n, b.data(), false);
    EXPECT_LE((b - Lx).cwiseAbs().maxCoeff(), 1e-10 * Lx.cwiseAbs().maxCoeff()) << isa << " L^-1 x";
    b = x;
    impl->lower_solve(L.data(), n, b.data(), true);
    EXPECT_LE((b - Ltx).cwiseAbs().maxCoeff(), 1e-10 * Ltx.cwiseAbs().maxCoeff()) << isa << " L^-T x";
  }
}

TEST(DenseCore, FullTermMatchesTheDirectFormula) {
  // c/2 ln|K| + 1/2 tr(K^-1 T T^T) times the weight, with K from the public kernel API.
  for (const TermCase& c : term_cases()) {
    Eigen::MatrixXd K;
    if (c.kernel.kind == dense::KernelKind::kRbf)
      RbfKernel{c.kernel.amp, c.kernel.gamma, 1.0 / c.kernel.noise_var}.matrix(c.X, K);
    else
      LinearRbfKernel{c.kernel.amp, c.kernel.gamma, c.kernel.lin, 1.0 / c.kernel.noise_var}.matrix(c.X, K);
    const Eigen::LLT<Eigen::MatrixXd> llt(K);
    const double log_det = 2.0 * Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum();
    const double direct = 1.7 * (0.5 * c.T.cols() * log_det + 0.5 * (c.T.transpose() * llt.solve(c.T)).trace());
    const TermOutput out = run_full(dense::best_implementation(), c, 1);
    EXPECT_NEAR(out.value, direct, 1e-9 * std::abs(direct)) << c.name;
    EXPECT_LE((out.B - llt.solve(c.T)).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, out.B.cwiseAbs().maxCoeff())) << c.name;
  }
}

TEST(DenseCore, ThreadCountChangesNoBitOfTheObjective) {
  const Eigen::MatrixXd Y = [] {
    Eigen::MatrixXd y = testdata::periodic_motion(150, 12, 31, 40.0, 0.02);
    y.rowwise() -= y.colwise().mean();
    return y;
  }();
  const std::vector<int> lengths{70, 80};
  const Eigen::MatrixXd X = initial_latent_positions(Y, 3, LatentInit::kPca);
  Eigen::VectorXd reference_g;
  double reference_value = 0;
  for (int threads : {1, 2, 3}) {
    GpdmObjective f(Y, lengths, 3, 4.0, 0.0);
    f.set_threads(threads);
    const Eigen::VectorXd p = f.pack(X, RbfKernel{1.0, 1.0, 100.0}, LinearRbfKernel{0.1, 1.0, 0.9, 100.0},
                                     Eigen::VectorXd::Ones(Y.cols()));
    Eigen::VectorXd g(f.num_parameters());
    double value = 0;
    // Twice per object: the helper thread's second run reuses its buffers.
    for (int repeat = 0; repeat < 2; ++repeat) {
      ASSERT_TRUE(f.evaluate(p.data(), &value, g.data())) << threads << " threads";
      if (threads == 1 && repeat == 0) {
        reference_value = value;
        reference_g = g;
        continue;
      }
      EXPECT_EQ(std::memcmp(&value, &reference_value, sizeof(double)), 0) << threads << " threads, run " << repeat;
      EXPECT_EQ(std::memcmp(g.data(), reference_g.data(), sizeof(double) * g.size()), 0)
          << threads << " threads, run " << repeat << ": max difference "
          << (g - reference_g).cwiseAbs().maxCoeff();
    }
  }
}

TEST(DenseCore, LearnedModelIsIdenticalForOneAndTwoThreads) {
  Eigen::MatrixXd Y = testdata::periodic_motion(90, 10, 41, 30.0, 0.02);
  GpdmOptions options;
  options.balanced = true;
  options.optimizer.max_iterations = 40;
  options.threads = 1;
  const Gpdm one = Gpdm::learn(Y, {}, options);
  options.threads = 2;
  const Gpdm two = Gpdm::learn(Y, {}, options);
  EXPECT_TRUE(one.latent_positions() == two.latent_positions())
      << "max difference " << (one.latent_positions() - two.latent_positions()).cwiseAbs().maxCoeff();
  EXPECT_EQ(one.pose_kernel().beta2, two.pose_kernel().beta2);
  EXPECT_EQ(one.dynamics_kernel().alpha4, two.dynamics_kernel().alpha4);
  options.threads = 0;
  EXPECT_THROW(Gpdm::learn(Y, {}, options), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::gp
