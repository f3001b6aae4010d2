// The opt-in half of core/gemm.h: the BLAS symbol sgemm_ itself. An executable that links this
// object (the caerl_gemm_interpose CMake target: `caerl` and the tests) exports sgemm_, so
// LibTorch's calls for every float matrix product resolve here instead of libblas.so.3 and go to
// the backend gemm::backend() picks. An executable without it leaves LibTorch on its BLAS, and
// gemm::interposed() says so.
#include "core/gemm.h"

extern "C" __attribute__((visibility("default"))) void sgemm_(const char* transa, const char* transb, const int* m,
                                                              const int* n, const int* k, const float* alpha,
                                                              const float* a, const int* lda, const float* b,
                                                              const int* ldb, const float* beta, float* c,
                                                              const int* ldc) {
  caerl::gemm::detail::sgemm(transa, transb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

namespace {
const bool g_registered = [] {
  caerl::gemm::detail::register_interposer(reinterpret_cast<const void*>(&sgemm_));
  return true;
}();
}  // namespace
