// bench/bench_gp.cpp — cost of GPDM learning (ch. 6.1).
//
// * BM_GpdmObjective/N: one objective + gradient evaluation of eq. 6.12 for N poses, D = 50,
//   d = 3 (synthetic smooth motion, PCA latent start). Counters: flop estimate and GFLOP/s.
// * BM_DenseBaseline/N: the same binary's dense rate — one Eigen LLT of an N x N SPD matrix
//   plus the N x N x D GEMM K^-1 Y — for comparing the objective's cost with plain blocked
//   linear algebra of the same size.
// * BM_LearnWalk*: learns a GPDM (d = 3, linear + RBF dynamics, unbalanced, PCA start) on
//   shared/data/bench/walk0701_Y.txt (130 x 50, J. Wang's example matrix; see the README there),
//   once with the 4 constant columns removed (the thesis's ch. 5.1.2; objective not comparable
//   with the reference) and once keeping all 50 columns with the reference code's Gaussian
//   prior on W (kappa^2 = 1e6) and its initial hyperparameters, reporting the objective with
//   that code's normalisation constants so it can be compared with its -3616.5.
//
// * BM_GpdmObjective/N/threads: as above with the objective's thread count (identical results
//   for every count; wall-clock time).
// * BM_GpdmObjectiveLegacy/N: the fixed baseline of the speed work — the objective as it was
//   computed before src/gp/dense_core.h (RbfKernel/LinearRbfKernel::matrix +
//   accumulate_gradient + linalg.h, the baseline build's SSE2 Eigen), rebuilt here from those
//   public pieces so that every run measures old and new side by side.
// * BM_LearnWalkThreads/threads: 1000 SCG iterations on walk0701_Y.txt (constant columns
//   removed) with 1 or 2 threads; counters ms_per_iteration (wall clock) and
//   x_wang_octave = 42.0 ms / ms_per_iteration (J. Wang's GPDM code under Octave 7.3 on this
//   machine, issue 14), and legacy_ratio = the same run's BM_GpdmObjectiveLegacy/130 time per
//   two evaluations (SCG's cost per iteration) over ms_per_iteration.
// PRIORTRACK_GP_ISA=baseline|avx2|avx512 forces one build of the kernels (dense_core.h).
//
// Run: build-*/bench/bench_gp [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "gp/dense_core.h"
#include "gp/gp_test_data.h"
#include "gp/linalg.h"
#include "priortrack/core/data_path.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"

namespace {

using namespace priortrack;
using namespace priortrack::gp;

constexpr int kD = 50, kLatent = 3;

// Dominant flops of one evaluation, per kernel matrix of size n with c target columns:
// Cholesky n^3/3, triangular inverse n^3/3, K^-1 = L^-T L^-1 as a triangular product n^3/3,
// two triangular solves with c columns 2 n^2 c and the rank-c update of dL/dK n^2 c; once for
// K_Y (c = D) and once for K_X (c = d). The O(n^2) kernel and gradient loops are not counted.
double objective_flops(double n) {
  return (n * n * n + 3 * n * n * kD) + (n * n * n + 3 * n * n * kLatent);
}

struct Setup {
  Eigen::MatrixXd Y;
  std::vector<int> lengths;
  Eigen::VectorXd params;
};

Setup make_setup(int n) {
  Setup s;
  s.Y = testdata::periodic_motion(n, kD, 5, 65.0, 0.05);
  s.Y.rowwise() -= s.Y.colwise().mean();
  s.lengths = {n};
  GpdmObjective f(s.Y, s.lengths, kLatent, 1.0, 0.0);
  const Eigen::MatrixXd X = initial_latent_positions(s.Y, kLatent, LatentInit::kPca);
  s.params = f.pack(X, RbfKernel{1.0, 1.0, 100.0}, LinearRbfKernel{0.1, 1.0, 0.9, 100.0}, Eigen::VectorXd::Ones(kD));
  return s;
}

void BM_GpdmObjective(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Setup s = make_setup(n);
  GpdmObjective f(s.Y, s.lengths, kLatent, 1.0, 0.0);
  f.set_threads(state.range(1));
  state.SetLabel(detail::dense::best_implementation().isa);
  Eigen::VectorXd g(f.num_parameters());
  double value = 0;
  for (auto _ : state) {
    if (!f.evaluate(s.params.data(), &value, g.data())) state.SkipWithError("objective undefined");
    benchmark::DoNotOptimize(value);
    benchmark::DoNotOptimize(g.data());
  }
  state.counters["GFLOPs"] = benchmark::Counter(objective_flops(n) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GpdmObjective)
    ->ArgsProduct({{50, 100, 130, 200, 300, 500}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// The objective and gradient as computed before dense_core.h: K, E and distances from the
// public kernel API, the jittered Cholesky and K^-1 of linalg.h, dL/dK by a rank update, then
// accumulate_gradient (gp_terms.cpp at commit e912ca3).
struct LegacyTerm {
  Eigen::MatrixXd K, L, Z, B, Kinv, G, work;
  KernelTerms terms;
  template <class Kernel>
  bool evaluate(const Kernel& kernel, const Eigen::MatrixXd& X, const Eigen::MatrixXd& targets, double weight,
                double* value, Eigen::Ref<Eigen::VectorXd> J_params, Eigen::MatrixXd* J_X) {
    const Eigen::Index n = X.rows();
    const double c = static_cast<double>(targets.cols());
    kernel.matrix(X, K, &terms);
    if (!detail::cholesky_with_jitter(K, L).ok) return false;
    Z = targets;
    L.triangularView<Eigen::Lower>().solveInPlace(Z);
    *value += weight * (0.5 * c * detail::log_det_from_factor(L) + 0.5 * Z.squaredNorm());
    B = Z;
    L.triangularView<Eigen::Lower>().transpose().solveInPlace(B);
    detail::inverse_from_factor(L, Kinv, work);
    G.resize(n, n);
    G.triangularView<Eigen::Lower>() = (0.5 * weight * c) * Kinv;
    G.selfadjointView<Eigen::Lower>().rankUpdate(B, -0.5 * weight);
    G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
    kernel.accumulate_gradient(X, G, terms, J_params, J_X);
    return true;
  }
};

double legacy_objective(const Setup& s, LegacyTerm& rec, LegacyTerm& dyn, Eigen::MatrixXd& J_X, Eigen::MatrixXd& J_in) {
  const Eigen::Index n = s.Y.rows();
  const Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(s.params.data(), n, kLatent);
  const RbfKernel beta = RbfKernel::from_log_parameters(s.params.segment<3>(n * kLatent));
  const LinearRbfKernel alpha = LinearRbfKernel::from_log_parameters(s.params.segment<4>(n * kLatent + 3));
  double f = 0;
  Eigen::Vector3d jb = Eigen::Vector3d::Zero();
  Eigen::Vector4d ja = Eigen::Vector4d::Zero();
  J_X.setZero(n, kLatent);
  J_in.setZero(n - 1, kLatent);
  rec.evaluate(beta, X, s.Y, 1.0, &f, jb, &J_X);
  dyn.evaluate(alpha, X.topRows(n - 1), X.bottomRows(n - 1), 1.0, &f, ja, &J_in);
  J_X.topRows(n - 1) += J_in;
  J_X.bottomRows(n - 1) += dyn.B;
  return f + jb.sum() + ja.sum();
}

void BM_GpdmObjectiveLegacy(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Setup s = make_setup(n);
  LegacyTerm rec, dyn;
  Eigen::MatrixXd J_X, J_in;
  for (auto _ : state) {
    benchmark::DoNotOptimize(legacy_objective(s, rec, dyn, J_X, J_in));
    benchmark::DoNotOptimize(J_X.data());
  }
  state.counters["GFLOPs"] = benchmark::Counter(objective_flops(n) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GpdmObjectiveLegacy)->Arg(130)->Arg(300)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_DenseBaseline(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Eigen::MatrixXd A = testdata::uniform(n, n, 3);
  Eigen::MatrixXd K = A * A.transpose();
  K.diagonal().array() += n;
  const Eigen::MatrixXd Y = testdata::uniform(n, kD, 4);
  Eigen::MatrixXd L(n, n), KinvY(n, kD), G(n, kD);
  for (auto _ : state) {
    L = K;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(L);
    KinvY = Y;
    llt.solveInPlace(KinvY);
    G.noalias() = K * KinvY;  // an N x N x D GEMM
    benchmark::DoNotOptimize(G.data());
  }
  const double flops = n * (double)n * n / 3.0 + 2.0 * n * (double)n * kD + 2.0 * n * (double)n * kD;
  state.counters["GFLOPs"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_DenseBaseline)->Arg(50)->Arg(100)->Arg(130)->Arg(200)->Arg(300)->Arg(500)->Unit(benchmark::kMicrosecond);

// The same operations as the objective's K^-1 step, for the breakdown.
void BM_CholeskyInverse(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Eigen::MatrixXd A = testdata::uniform(n, n, 3);
  Eigen::MatrixXd K = A * A.transpose();
  K.diagonal().array() += n;
  Eigen::MatrixXd L, Kinv, work;
  for (auto _ : state) {
    detail::cholesky_with_jitter(K, L);
    detail::inverse_from_factor(L, Kinv, work);
    benchmark::DoNotOptimize(Kinv.data());
  }
  state.counters["GFLOPs"] =
      benchmark::Counter(n * (double)n * n * (1.0 / 3 + 1.0 / 3 + 1.0) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_CholeskyInverse)->Arg(130)->Arg(300)->Arg(500)->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------------
// Learning on the walk matrix

struct WalkRun {
  LearnSummary summary;
  GpdmObjective::Terms terms;
  int jumps = 0;
};

WalkRun learn_walk(bool keep_constant_columns, OptimizerMethod method, int max_iterations, int scale_update_interval = 0,
                   int threads = 1) {
  const auto path = find_data("bench/walk0701_Y.txt");
  if (!path) throw Error("bench/walk0701_Y.txt not found: set PRIORTRACK_DATA");
  Eigen::MatrixXd Y = testdata::read_matrix_text(*path);
  GpdmOptions o;
  o.latent_dim = kLatent;
  o.init = LatentInit::kPca;
  // The reference code's initial hyperparameters: theta = [1 1 e] (inverse width, RBF variance,
  // noise precision) and thetad = [0.9 1 0.1 e] (linear variance, inverse width, RBF variance,
  // noise precision), in the thesis's order here.
  o.initial_pose_kernel = RbfKernel{1.0, 1.0, std::exp(1.0)};
  o.initial_dynamics_kernel = LinearRbfKernel{0.1, 1.0, 0.9, std::exp(1.0)};
  if (keep_constant_columns)
    o.w_prior_variance = 1e6;
  else
    Y = remove_columns(Y, constant_columns(Y));
  o.optimizer.method = method;
  o.optimizer.max_iterations = max_iterations;
  o.scale_update_interval = scale_update_interval;
  o.optimizer.function_tolerance = 1e-10;
  o.optimizer.gradient_tolerance = 1e-6;
  o.threads = threads;
  WalkRun run;
  const Gpdm model = Gpdm::learn(Y, {}, o, &run.summary);
  run.terms = model.learning_terms();
  run.jumps = count_jumps(model.latent_positions(), model.sequence_lengths());
  return run;
}

// Normalisation constants the reference objective includes and ours drops (eq. 6.12 is "up to
// an additive constant"): Gaussian 2 pi terms of both GPs and the x_1 prior, and the
// half-normal normalisation of the W prior (D ln 2 - D/2 ln(2 pi kappa^2)).
double reference_constant(int N, int D, int d, int sequences, double kappa2) {
  const double log2pi = std::log(2.0 * std::numbers::pi);
  const double np = N - sequences;
  double c = 0.5 * D * N * log2pi + 0.5 * d * np * log2pi + 0.5 * sequences * d * log2pi;
  if (kappa2 > 0) c += -D * std::log(2.0) + 0.5 * D * std::log(2.0 * std::numbers::pi * kappa2);
  return c;
}

void report(benchmark::State& state, const WalkRun& r, bool comparable) {
  state.counters["iterations"] = r.summary.iterations;
  state.counters["evaluations"] = r.summary.evaluations;
  state.counters["ms_per_iteration"] = 1e3 * r.summary.seconds / std::max(1, r.summary.iterations);
  state.counters["ms_per_evaluation"] = 1e3 * r.summary.seconds / std::max(1, r.summary.evaluations);
  state.counters["total_s"] = r.summary.seconds;
  state.counters["objective"] = r.summary.final_objective;
  state.counters["jumps"] = r.jumps;
  if (comparable) state.counters["reference_objective"] = r.summary.final_objective + reference_constant(130, 50, 3, 1, 1e6);
  std::fprintf(stderr, "  %s\n  terms: reconstruction %.3f dynamics %.3f x1-prior %.3f hyperprior %.3f\n",
               r.summary.brief().c_str(), r.terms.reconstruction, r.terms.dynamics, r.terms.start_prior,
               r.terms.hyper_prior);
  if (comparable)
    std::fprintf(stderr, "  with the reference code's constants: %.2f (reference after 1000 SCG iterations: -3616.5)\n",
                 r.summary.final_objective + reference_constant(130, 50, 3, 1, 1e6));
}

void BM_LearnWalkRemovedColumns(benchmark::State& state) {
  const auto method = static_cast<OptimizerMethod>(state.range(0));
  for (auto _ : state) {
    const WalkRun r = learn_walk(false, method, 1000);
    report(state, r, false);
  }
}
BENCHMARK(BM_LearnWalkRemovedColumns)
    ->Arg(static_cast<int>(OptimizerMethod::kLbfgs))
    ->Arg(static_cast<int>(OptimizerMethod::kScaledConjugateGradient))
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Time per two legacy evaluations (SCG's cost per iteration), measured now: the fixed baseline
// of BM_LearnWalkThreads.
double legacy_ms_per_iteration() {
  const Setup s = make_setup(130);
  LegacyTerm rec, dyn;
  Eigen::MatrixXd J_X, J_in;
  for (int i = 0; i < 20; ++i) benchmark::DoNotOptimize(legacy_objective(s, rec, dyn, J_X, J_in));
  const int reps = 400;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) benchmark::DoNotOptimize(legacy_objective(s, rec, dyn, J_X, J_in));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return 2.0 * ms / reps;
}

// J. Wang's GPDM code under Octave 7.3, 1000 SCG iterations on walk0701_Y.txt: 42.0 s on this
// 2-core machine (issue 14).
constexpr double kWangOctaveMsPerIteration = 42.0;

void BM_LearnWalkThreads(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  state.SetLabel(detail::dense::best_implementation().isa);
  for (auto _ : state) {
    const double legacy = legacy_ms_per_iteration();
    const WalkRun r = learn_walk(false, OptimizerMethod::kScaledConjugateGradient, 1000, 0, threads);
    report(state, r, false);
    const double ms = 1e3 * r.summary.seconds / std::max(1, r.summary.iterations);
    state.counters["x_wang_octave"] = kWangOctaveMsPerIteration / ms;
    state.counters["legacy_ms_per_iteration"] = legacy;
    state.counters["legacy_ratio"] = legacy / ms;
  }
}
BENCHMARK(BM_LearnWalkThreads)->Arg(1)->Arg(2)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// Arguments: method, W schedule (0: joint; 10: closed form every 10 iterations, the
// reference code's schedule).
void BM_LearnWalkReferenceObjective(benchmark::State& state) {
  const auto method = static_cast<OptimizerMethod>(state.range(0));
  for (auto _ : state) {
    const WalkRun r = learn_walk(true, method, 1000, static_cast<int>(state.range(1)));
    report(state, r, true);
  }
}
BENCHMARK(BM_LearnWalkReferenceObjective)
    ->Args({static_cast<int>(OptimizerMethod::kScaledConjugateGradient), 10})
    ->Args({static_cast<int>(OptimizerMethod::kScaledConjugateGradient), 0})
    ->Args({static_cast<int>(OptimizerMethod::kLbfgs), 10})
    ->Args({static_cast<int>(OptimizerMethod::kLbfgs), 0})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
