#include "priortrack/core/allocator.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace priortrack {

void configure_allocator_for_solvers() {
#if defined(__GLIBC__)
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
#endif
}

}  // namespace priortrack
