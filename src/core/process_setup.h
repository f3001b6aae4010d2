// Process-wide settings made once at start-up by executables (the caerl binary, the test main),
// never by library code.
#pragma once

namespace caerl {

// glibc's default trim and mmap thresholds cause page-fault storms with LibTorch's allocation
// pattern (an update allocates and frees tens to hundreds of MB of activations; above the trim
// threshold glibc hands freed heap back to the kernel and the next update faults every page in
// again: run-to-run swings of 2x on small VMs, ~70 ms of a ~230 ms RMF update): keep freed memory in
// the process. It changes where memory comes from, never what is computed. True when glibc took
// every setting; false (and nothing done) without glibc.
bool keep_freed_memory();

}  // namespace caerl
