// dense_core_impl.inc for AVX-512 (F, DQ, VL, BW) + FMA (compiled with those flags where CMake
// can; empty otherwise). Eigen is renamed as in dense_core_avx2.cpp.
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__FMA__)
#define Eigen priortrack_eigen_avx512
#define PRIORTRACK_DENSE_NS avx512
#include "gp/dense_core_impl.inc"
#endif
