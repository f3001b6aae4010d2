// Which single-precision GEMM the process's matrix products run on.
//
// Debian's LibTorch does every float matrix product (at::mm, addmm, linear, bmm) through the
// Fortran BLAS symbol `sgemm_` of libblas.so.3 (OpenBLAS once scripts/setup.sh has run). The
// caerl executables define `sgemm_` themselves and export it (src/CMakeLists.txt), so LibTorch's
// calls land here first and go to one of:
//   - oneDNN's dnnl_sgemm (libdnnl.so.2, which LibTorch itself loads; its own JIT kernels for
//     the processor's widest ISA, AVX-512 where present): the default. Measured here ~1.8x
//     OpenBLAS as this machine is set (OPENBLAS_CORETYPE=Haswell pins OpenBLAS to AVX2 kernels;
//     docs/performance.md);
//   - the BLAS `sgemm_` the dynamic linker would have used (dlsym RTLD_NEXT): CAERL_GEMM=blas,
//     or when libdnnl is not loaded.
// No torch here: the switch is plain C ABI plumbing, usable by any translation unit.
#pragma once

#include <cstdint>
#include <string>

namespace caerl::gemm {

enum class Backend { kOneDnn, kBlas };

// the backend products run on now (chosen on first use: CAERL_GEMM=onednn|blas, default onednn
// when dnnl_sgemm can be found). Never throws (it runs inside LibTorch's calls): a CAERL_GEMM that
// cannot be honoured falls back to the default; check_environment() reports it
Backend backend();
// throws caerl::Error when CAERL_GEMM names an unknown or unavailable backend (executables call
// it at start-up)
void check_environment();
// switch at run time (benchmarks measure both in one process); throws if oneDNN is asked for and
// not available
void set_backend(Backend b);
bool onednn_available();
// "oneDNN dnnl_sgemm (/usr/lib/.../libdnnl.so.2)" or "BLAS sgemm_ (/usr/lib/.../libblas.so.3)";
// says so when the interposition is not active (the executable does not export sgemm_)
std::string describe();
const char* name(Backend b);
// true when LibTorch's sgemm_ calls reach this module (the executable exports the symbol)
bool interposed();
// number of sgemm_ calls that went through this module (both backends), for tests
std::uint64_t calls();

namespace detail {
// the product LibTorch's sgemm_ calls are handed to (Fortran BLAS arguments, column-major; any
// trailing hidden string-length arguments of the Fortran ABI are ignored), by the backend above
void sgemm(const char* transa, const char* transb, const int* m, const int* n, const int* k, const float* alpha,
           const float* a, const int* lda, const float* b, const int* ldb, const float* beta, float* c, const int* ldc);
// core/gemm_interpose.cpp registers the sgemm_ it exports (interposed() compares it with the
// symbol the dynamic linker resolves)
void register_interposer(const void* symbol);
}  // namespace detail

}  // namespace caerl::gemm
