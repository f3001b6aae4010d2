// Torch process settings, behind a torch-free header: thread count, and which BLAS the process
// really uses (Debian's libtorch goes through libblas.so.3, which may be the ~40x slower
// reference BLAS on a fresh machine).
#pragma once

#include <string>

namespace caerl::algos {

void set_torch_threads(int threads);
int torch_threads();
// the shared object providing BLAS in this process, from /proc/self/maps ("" if none is mapped)
std::string blas_library();
// true when blas_library() is the reference BLAS (netlib), not OpenBLAS/MKL/BLIS
bool blas_is_reference();

}  // namespace caerl::algos
