// dense_core_impl.inc for AVX2 + FMA (compiled with -mavx2 -mfma where CMake can; empty
// otherwise). Eigen is renamed so that none of its inline functions built here can stand in
// for the baseline's (see dense_core.h).
#if defined(__AVX2__) && defined(__FMA__)
#define Eigen priortrack_eigen_avx2
#define PRIORTRACK_DENSE_NS avx2
#include "gp/dense_core_impl.inc"
#endif
