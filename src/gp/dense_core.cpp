// Run-time choice among the builds of dense_core_impl.inc (dense_core.h).
#include "gp/dense_core.h"

#include <cstdlib>
#include <cstring>

namespace priortrack::gp::detail::dense {

#define PRIORTRACK_DECLARE_DENSE(ns)                                                        \
  namespace ns {                                                                            \
  std::size_t full_term_workspace_impl(long n, long d, long c);                             \
  std::size_t sparse_term_workspace_impl(long n, long d, long m, long c);                   \
  bool full_term(const FullTermArgs& a, double* ws, FullTermResult& r);                     \
  bool sparse_term(const SparseTermArgs& a, double* ws, SparseTermResult& r);               \
  bool sparse_predictive(const SparseTermArgs& args, double* A, double* Q);                 \
  void matvec(const double* A, long rows, long cols, const double* x, double* y);           \
  void lower_solve(const double* L, long n, double* b, bool transpose);                     \
  }
PRIORTRACK_DECLARE_DENSE(baseline)
#if defined(PRIORTRACK_GP_DISPATCH_X86)
PRIORTRACK_DECLARE_DENSE(avx2)
PRIORTRACK_DECLARE_DENSE(avx512)
#endif
#undef PRIORTRACK_DECLARE_DENSE

namespace {

const Implementation kBaseline{"baseline", &baseline::full_term, &baseline::sparse_term, &baseline::matvec, &baseline::lower_solve};
#if defined(PRIORTRACK_GP_DISPATCH_X86)
const Implementation kAvx2{"avx2", &avx2::full_term, &avx2::sparse_term, &avx2::matvec, &avx2::lower_solve};
const Implementation kAvx512{"avx512", &avx512::full_term, &avx512::sparse_term, &avx512::matvec, &avx512::lower_solve};

bool cpu_has_avx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
bool cpu_has_avx512() {
  return cpu_has_avx2() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
}
#endif

const Implementation& choose() {
  const char* forced = std::getenv("PRIORTRACK_GP_ISA");
  if (forced && *forced) {
    if (const Implementation* impl = implementation(forced)) return *impl;
  }
#if defined(PRIORTRACK_GP_DISPATCH_X86)
  if (cpu_has_avx512()) return kAvx512;
  if (cpu_has_avx2()) return kAvx2;
#endif
  return kBaseline;
}

}  // namespace

std::size_t full_term_workspace(long n, long d, long c) { return baseline::full_term_workspace_impl(n, d, c); }
std::size_t sparse_term_workspace(long n, long d, long m, long c) {
  return baseline::sparse_term_workspace_impl(n, d, m, c);
}
bool sparse_predictive(const SparseTermArgs& args, double* A, double* Q) {
  return baseline::sparse_predictive(args, A, Q);
}

const Implementation* implementation(const char* isa) {
  if (std::strcmp(isa, "baseline") == 0) return &kBaseline;
#if defined(PRIORTRACK_GP_DISPATCH_X86)
  if (std::strcmp(isa, "avx2") == 0 && cpu_has_avx2()) return &kAvx2;
  if (std::strcmp(isa, "avx512") == 0 && cpu_has_avx512()) return &kAvx512;
#endif
  return nullptr;
}

const Implementation& best_implementation() {
  static const Implementation& chosen = choose();
  return chosen;
}

}  // namespace priortrack::gp::detail::dense
