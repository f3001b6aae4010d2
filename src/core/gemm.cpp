#include "core/gemm.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <dlfcn.h>
#include <mutex>

#include "core/error.h"

namespace {

using BlasSgemm = void (*)(const char*, const char*, const int*, const int*, const int*, const float*, const float*,
                           const int*, const float*, const int*, const float*, float*, const int*);
// oneDNN's C API (dnnl.h): row-major, int64 dimensions, returns dnnl_status_t (0 = success)
using DnnlSgemm = int (*)(char, char, std::int64_t, std::int64_t, std::int64_t, float, const float*, std::int64_t,
                          const float*, std::int64_t, float, float*, std::int64_t);

struct State {
  BlasSgemm blas = nullptr;
  DnnlSgemm dnnl = nullptr;
  std::atomic<int> backend{-1};  // -1: not chosen yet
  std::atomic<std::uint64_t> calls{0};
};

State& state() {
  static State s;
  return s;
}

std::once_flag g_resolved;

void resolve() {
  std::call_once(g_resolved, [] {
    State& s = state();
    s.blas = reinterpret_cast<BlasSgemm>(dlsym(RTLD_NEXT, "sgemm_"));
    s.dnnl = reinterpret_cast<DnnlSgemm>(dlsym(RTLD_DEFAULT, "dnnl_sgemm"));
    if (s.dnnl == nullptr) {
      // LibTorch normally has it loaded already; a process without LibTorch may still use it
      if (void* h = dlopen("libdnnl.so.2", RTLD_NOW | RTLD_GLOBAL)) {
        s.dnnl = reinterpret_cast<DnnlSgemm>(dlsym(h, "dnnl_sgemm"));
      }
    }
  });
}

// the backend CAERL_GEMM asks for, or the default; never throws (it runs inside LibTorch's
// calls): what is wrong with the request goes to `problem` (check_environment() reports it)
caerl::gemm::Backend choose(std::string* problem) {
  resolve();
  State& s = state();
  const char* env = std::getenv("CAERL_GEMM");
  const std::string want = env != nullptr ? env : "";
  const auto fallback = s.dnnl != nullptr ? caerl::gemm::Backend::kOneDnn : caerl::gemm::Backend::kBlas;
  std::string why;
  if (want == "blas" && s.blas != nullptr) return caerl::gemm::Backend::kBlas;
  if (want == "blas") {
    why = "CAERL_GEMM=blas: no BLAS sgemm_ behind this executable";
  } else if (want.empty() || want == "onednn") {
    if (s.dnnl != nullptr) return caerl::gemm::Backend::kOneDnn;
    if (want == "onednn") why = "CAERL_GEMM=onednn: dnnl_sgemm (libdnnl.so.2) not found";
  } else {
    why = "CAERL_GEMM='" + want + "': unknown GEMM backend; known: onednn, blas";
  }
  if (problem != nullptr) *problem = why;
  return fallback;
}

std::string library_of(const void* fn) {
  Dl_info info;
  if (fn != nullptr && dladdr(fn, &info) != 0 && info.dli_fname != nullptr) return info.dli_fname;
  return "?";
}

char upper(char t) { return t == 'n' ? 'N' : t == 't' ? 'T' : t == 'c' || t == 'C' ? 'T' : t; }

}  // namespace

namespace {
const void* g_interposer = nullptr;  // the exported sgemm_ of core/gemm_interpose.cpp, when linked
}  // namespace

// The product behind the Fortran BLAS entry point (column-major). Column-major C = op(A) op(B) is
// row-major C^T = op(B)^T op(A)^T: dnnl_sgemm gets the operands swapped.
void caerl::gemm::detail::sgemm(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                                const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                                const float* beta, float* c, const int* ldc) {
  State& s = state();
  s.calls.fetch_add(1, std::memory_order_relaxed);
  if (caerl::gemm::backend() == caerl::gemm::Backend::kOneDnn && *m > 0 && *n > 0 && *k > 0) {
    const int status = s.dnnl(upper(*transb), upper(*transa), *n, *m, *k, *alpha, b, *ldb, a, *lda, *beta, c, *ldc);
    if (status == 0) return;
    // invalid arguments for oneDNN (it is stricter on leading dimensions): the BLAS decides
  }
  if (s.blas == nullptr) {
    // no BLAS behind us (backend() never picks it then): degenerate sizes are what oneDNN
    // leaves to the BLAS; do what BLAS does for them. Anything else cannot be computed here,
    // and a wrong product must not pass silently
    if (*m <= 0 || *n <= 0) return;
    if (*k > 0 && *alpha != 0.0f) {
      std::fprintf(stderr, "caerl: sgemm_ (%c%c, %d x %d x %d) refused by oneDNN and no BLAS to fall back on\n",
                   *transa, *transb, *m, *n, *k);
      std::abort();
    }
    for (int j = 0; j < *n; ++j) {
      for (int i = 0; i < *m; ++i) {
        float& x = c[static_cast<std::int64_t>(j) * *ldc + i];
        x = *beta == 0.0f ? 0.0f : *beta * x;
      }
    }
    return;
  }
  s.blas(transa, transb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

namespace caerl::gemm {

Backend backend() {
  State& s = state();
  int b = s.backend.load(std::memory_order_acquire);
  if (b < 0) {
    b = static_cast<int>(choose(nullptr));
    int expected = -1;
    s.backend.compare_exchange_strong(expected, b);
    b = s.backend.load(std::memory_order_acquire);
  }
  return static_cast<Backend>(b);
}

void check_environment() {
  std::string problem;
  choose(&problem);
  CAERL_CHECK(problem.empty(), problem);
}

void set_backend(Backend b) {
  resolve();
  CAERL_CHECK(b != Backend::kOneDnn || state().dnnl != nullptr,
              "GEMM backend onednn: dnnl_sgemm (libdnnl.so.2) not found");
  CAERL_CHECK(b != Backend::kBlas || state().blas != nullptr,
              "GEMM backend blas: no BLAS sgemm_ behind this executable");
  state().backend.store(static_cast<int>(b), std::memory_order_release);
}

bool onednn_available() {
  resolve();
  return state().dnnl != nullptr;
}

const char* name(Backend b) { return b == Backend::kOneDnn ? "onednn" : "blas"; }

bool interposed() { return g_interposer != nullptr && dlsym(RTLD_DEFAULT, "sgemm_") == g_interposer; }

void detail::register_interposer(const void* symbol) { g_interposer = symbol; }

std::string describe() {
  resolve();
  const State& s = state();
  std::string d = backend() == Backend::kOneDnn
                      ? "oneDNN dnnl_sgemm (" + library_of(reinterpret_cast<const void*>(s.dnnl)) + ")"
                      : "BLAS sgemm_ (" + library_of(reinterpret_cast<const void*>(s.blas)) + ")";
  if (!interposed()) d += " [not active: the executable does not export sgemm_, LibTorch calls its BLAS directly]";
  return d;
}

std::uint64_t calls() { return state().calls.load(std::memory_order_relaxed); }

}  // namespace caerl::gemm
