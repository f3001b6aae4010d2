// Vectorised float math shared by the hand-written kernels (nets/kernels/attention.cpp,
// nets/kernels/lstm_gates.cpp): GCC vector extensions over any lane count, no ISA-specific code
// (the callers compile clones per instruction set with target_clones). No torch.
#pragma once

#include <cstring>

#if defined(__GNUC__)
#define CAERL_SIMD_INLINE inline __attribute__((always_inline))
#else
#define CAERL_SIMD_INLINE inline
#endif

namespace caerl::nets::simd {

// x <- exp(x) lane by lane, for x in [-87, 88] (the caller clamps or masks outside): Cephes' expf,
// n = round(x / ln 2), r = x - n ln 2 in two parts, e^r = 1 + r + r^2 P(r) with P of degree 5
// (Cephes' six coefficients), times 2^n; ~1 ulp. V is a float vector type, IV the int32 vector of
// the same lane count; by reference (no vector ABI involved). The attention and LSTM-TD3 kernels
// use it; RMF's AVX2 gate kernels (rnn_gates.cpp) have their own copy of the same polynomial,
// rounded differently (explicit FMA intrinsics), which keeps RMF's results as they are.
template <class V, class IV>
CAERL_SIMD_INLINE void cephes_exp(V& x) {
  // n = round(x / ln 2), by adding and removing 1.5 * 2^23
  const V n = (x * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
  x = x - n * 0.693359375f;
  x = x - n * -2.12194440e-4f;
  const V x2 = x * x;
  V y = V{} + 1.9875691500e-4f;
  y = y * x + 1.3981999507e-3f;
  y = y * x + 8.3334519073e-3f;
  y = y * x + 4.1665795894e-2f;
  y = y * x + 1.6666665459e-1f;
  y = y * x + 5.0000001201e-1f;
  y = y * x2 + x + 1.0f;
  const IV bits = (__builtin_convertvector(n, IV) + 127) << 23;  // 2^n
  V scale;
  std::memcpy(&scale, &bits, sizeof scale);
  x = y * scale;
}

}  // namespace caerl::nets::simd
