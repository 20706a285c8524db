// The baseline build of dense_core_impl.inc (the project's own compiler flags: SSE2 on a
// portable x86-64 build, whatever PRIORTRACK_NATIVE selects otherwise).
#define PRIORTRACK_DENSE_NS baseline
#include "gp/dense_core_impl.inc"
