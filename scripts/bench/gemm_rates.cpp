// Raw single-thread rates of oneDNN's dnnl_sgemm and the BLAS's cblas_sgemm on the same buffers
// (docs/performance.md, "GEMM: oneDNN under LibTorch"), two passes each, and their largest
// difference. Standalone (no caerl code); build and run:
//   g++ -O2 scripts/bench/gemm_rates.cpp -o build/gemm_rates -l:libdnnl.so.2 -lblas -lgomp
//   build/gemm_rates M N K REPS      # e.g. 256 256 256 2000; 5120 96 32 200; 1024 1024 1024 20
// Row-major C[M x N] = A[M x K] B[K x N]. OPENBLAS_CORETYPE and friends apply to the BLAS side only.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

extern "C" int dnnl_sgemm(char, char, std::int64_t, std::int64_t, std::int64_t, float, const float*, std::int64_t,
                          const float*, std::int64_t, float, float*, std::int64_t);
extern "C" void cblas_sgemm(int, int, int, int, int, int, float, const float*, int, const float*, int, float, float*,
                            int);
extern "C" void omp_set_num_threads(int);

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s M N K REPS\n", argv[0]);
    return 2;
  }
  omp_set_num_threads(1);
  const int M = std::atoi(argv[1]), N = std::atoi(argv[2]), K = std::atoi(argv[3]), reps = std::atoi(argv[4]);
  if (M <= 0 || N <= 0 || K <= 0 || reps <= 0) {
    std::fprintf(stderr, "M, N, K and REPS must be positive\n");
    return 2;
  }
  std::vector<float> A(static_cast<std::size_t>(M) * K), B(static_cast<std::size_t>(K) * N);
  std::vector<float> C(static_cast<std::size_t>(M) * N), C2(C.size());
  for (std::size_t i = 0; i < A.size(); ++i) A[i] = static_cast<float>(i % 17) * 0.01f;
  for (std::size_t i = 0; i < B.size(); ++i) B[i] = static_cast<float>(i % 13) * 0.02f;
  using Clock = std::chrono::steady_clock;
  for (int pass = 0; pass < 2; ++pass) {
    const auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r) dnnl_sgemm('N', 'N', M, N, K, 1.f, A.data(), K, B.data(), N, 0.f, C.data(), N);
    const auto t1 = Clock::now();
    for (int r = 0; r < reps; ++r) {
      cblas_sgemm(101 /* row major */, 111, 111, M, N, K, 1.f, A.data(), K, B.data(), N, 0.f, C2.data(), N);
    }
    const auto t2 = Clock::now();
    const double flops = 2.0 * M * N * K * reps;
    const double d1 = std::chrono::duration<double>(t1 - t0).count();
    const double d2 = std::chrono::duration<double>(t2 - t1).count();
    double diff = 0;
    for (std::size_t i = 0; i < C.size(); ++i) diff = std::max(diff, static_cast<double>(std::fabs(C[i] - C2[i])));
    std::printf("%dx%dx%d dnnl %.1f GFLOP/s  openblas %.1f GFLOP/s  maxdiff %g\n", M, N, K, flops / d1 / 1e9,
                flops / d2 / 1e9, diff);
  }
  return 0;
}
