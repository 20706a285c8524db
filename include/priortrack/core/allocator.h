// priortrack/core/allocator.h — process-wide allocator settings for solver-heavy programs.
#pragma once

namespace priortrack {

/// The least-squares solvers allocate and free large dense blocks in every iteration. With
/// glibc's defaults the top of the heap is returned to the kernel after each such free and
/// page-faulted back in on the next allocation, which costs more time than the arithmetic
/// (measured: tracking ran 3.3x faster with this). Keeps freed memory in the process instead.
/// Call once at the start of a program (the CLI and the benchmarks do); harmless elsewhere.
void configure_allocator_for_solvers();

}  // namespace priortrack
