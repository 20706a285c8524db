// src/gp/dense_core.h — the hot part of GP learning behind a raw-pointer interface, compiled
// once per instruction set and chosen at run time (function multiversioning by hand).
//
// One full GP marginal-likelihood term (gp_terms.h: the reconstruction term with targets
// T = Y W, the dynamics term with T = X_out) costs one Cholesky factorisation, K^-1 and two
// O(n^2) passes. The portable build compiles Eigen for SSE2 only; the same code compiled for
// AVX2+FMA or AVX-512 runs about twice as fast. dense_core_impl.inc holds the code once; it is
// compiled in three translation units (dense_core_sse2.cpp: the build's own flags,
// dense_core_avx2.cpp, dense_core_avx512.cpp), the last two with their instruction sets enabled and Eigen renamed
// (`#define Eigen ...` before any include), so that no inline Eigen function built for AVX
// can be picked by the linker for the baseline code (one-definition rule). Nothing Eigen
// crosses this interface: matrices are column-major raw arrays, workspaces are caller memory.
//
// Determinism: every parallel loop splits work into pieces whose size does not depend on the
// thread count (one kernel column, one fixed-size block of columns), each piece computed by
// one thread, and partial results are combined serially in a fixed order: the results are
// bit-identical for every thread count.
#pragma once

#include <cstddef>

namespace priortrack::gp::detail::dense {

enum class KernelKind : int { kRbf = 0, kLinearRbf = 1 };

/// k(x, x') = amp exp(-gamma/2 |x - x'|^2) [+ lin x.x'] + noise_var delta (gp/kernel.h).
struct KernelParams {
  KernelKind kind = KernelKind::kRbf;
  double amp = 1, gamma = 1, lin = 0, noise_var = 1;
};

/// weight (c/2 ln|K| + 1/2 tr(K^-1 T T^T)) for K = k(X, X) (n x n, noise on the diagonal).
struct FullTermArgs {
  const double* X = nullptr;  ///< n x d, column-major
  long n = 0, d = 0;
  const double* T = nullptr;  ///< n x c targets, column-major
  long c = 0;
  KernelParams kernel;
  double weight = 1.0;
  bool gradient = false;
  int threads = 1;            ///< for the O(n^2) loops
};

struct FullTermResult {
  double value = 0;       ///< weighted term
  double jitter = 0;      ///< diagonal jitter the factorisation needed
  /// d value / d (ln amp, ln gamma, ln lin, ln(1/noise_var)); [2] is 0 for kRbf.
  double J_log_params[4] = {0, 0, 0, 0};
  double* J_X = nullptr;     ///< n x d, written when gradient (kernel dependence only)
  double* B = nullptr;       ///< n x c, K^-1 T, written when gradient (may be null)
  double* col_sq = nullptr;  ///< c, |L^-1 T_j|^2, written always (may be null)
};

/// Doubles of workspace full_term() needs.
std::size_t full_term_workspace(long n, long d, long c);

/// Sparse (variational, Titsias 2009) GP term for inputs X (n x d), inducing inputs U (m x d),
/// targets T (n x c):
///   weight [ c/2 ln|Q + sI| + 1/2 tr((Q + sI)^-1 T T^T) + c/(2s) tr(K_ff - Q) ],
///   Q = K_fu K_uu^-1 K_uf, s = noise_var (see sparse_gpdm.h).
struct SparseTermArgs {
  const double* X = nullptr;  ///< n x d
  long n = 0, d = 0;
  const double* U = nullptr;  ///< m x d
  long m = 0;
  const double* T = nullptr;  ///< n x c
  long c = 0;
  KernelParams kernel;
  double weight = 1.0;
  double uu_jitter = 1e-6;    ///< relative jitter on K_uu's diagonal (times amp)
  bool gradient = false;
  int threads = 1;
};

struct SparseTermResult {
  double value = 0;
  double J_log_params[4] = {0, 0, 0, 0};
  double* J_X = nullptr;      ///< n x d, written when gradient
  double* J_U = nullptr;      ///< m x d, written when gradient
  double* J_T = nullptr;      ///< n x c, d value / d T, written when gradient (may be null)
  double* col_sq = nullptr;   ///< c: d value / d ln(scale of T_j) / 1 (see sparse_gpdm.cpp), may be null
};

std::size_t sparse_term_workspace(long n, long d, long m, long c);

/// The DTC predictive quantities of the sparse term at its inducing inputs (tracking):
/// A = (s K_uu + K_uf K_fu)^-1 K_uf T (m x c, the mean weights: mu(x) = k_u(x)^T A) and
/// Q = K_uu^-1 - s (s K_uu + K_uf K_fu)^-1 (m x m: sigma^2(x) = k(x,x) - k_u^T Q k_u).
/// Returns false when a factorisation fails.
bool sparse_predictive(const SparseTermArgs& args, double* A, double* Q);

using FullTermFn = bool (*)(const FullTermArgs&, double* workspace, FullTermResult&);
using SparseTermFn = bool (*)(const SparseTermArgs&, double* workspace, SparseTermResult&);
/// y = A x, A rows x cols column-major (the predictions' K^-1 k in tracking).
using MatvecFn = void (*)(const double* A, long rows, long cols, const double* x, double* y);
/// b <- L^-1 b, or L^-T b with `transpose`; L n x n column-major, lower triangle read.
using LowerSolveFn = void (*)(const double* L, long n, double* b, bool transpose);

struct Implementation {
  const char* isa;  ///< "avx512", "avx2", "baseline" (the build's own flags: SSE2 when portable)
  FullTermFn full_term;
  SparseTermFn sparse_term;
  MatvecFn matvec;
  LowerSolveFn lower_solve;
};

/// The fastest implementation this CPU runs (PRIORTRACK_GP_ISA=baseline|avx2|avx512 forces one
/// it supports; for benchmarks and tests).
const Implementation& best_implementation();
/// A specific one, or nullptr when this CPU or build lacks it.
const Implementation* implementation(const char* isa);

}  // namespace priortrack::gp::detail::dense
