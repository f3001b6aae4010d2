// LSTM-TD3's LSTM gate kernels (kernels/lstm_gates.h).
#include "nets/kernels/lstm_gates.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "nets/kernels/simd.h"

namespace caerl::nets::kernels {

namespace {

// ---- the per-step gate math: loops over the rows of [B, H] blocks, 16 floats at a time (GCC
// vector extensions), compiled for AVX-512, AVX2 and the x86-64 baseline and picked at load time
// (target_clones). No ISA-specific code; vectors go by reference (no vector ABI involved).

#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#define CAERL_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define CAERL_SIMD_CLONES
#endif

constexpr std::int64_t kLanes = 16;
typedef float Vec __attribute__((vector_size(kLanes * sizeof(float))));
typedef std::int32_t IVec __attribute__((vector_size(kLanes * sizeof(std::int32_t))));

CAERL_SIMD_INLINE void load(Vec& v, const float* p) { std::memcpy(&v, p, sizeof v); }
CAERL_SIMD_INLINE void store(float* p, const Vec& v) { std::memcpy(p, &v, sizeof v); }
// the first n < kLanes lanes (the others zero)
CAERL_SIMD_INLINE void load(Vec& v, const float* p, std::int64_t n) {
  v = Vec{};
  std::memcpy(&v, p, static_cast<std::size_t>(n) * sizeof(float));
}
CAERL_SIMD_INLINE void store(float* p, const Vec& v, std::int64_t n) {
  std::memcpy(p, &v, static_cast<std::size_t>(n) * sizeof(float));
}

// x <- exp(x), the input clamped to [-87, 88] so that 2^n stays a normal float
CAERL_SIMD_INLINE void exp_inplace(Vec& x) {
  x = x < -87.0f ? Vec{} - 87.0f : x;
  x = x > 88.0f ? Vec{} + 88.0f : x;
  simd::cephes_exp<Vec, IVec>(x);
}
CAERL_SIMD_INLINE void sigmoid_inplace(Vec& x) {  // 1 / (1 + exp(-x))
  x = -x;
  exp_inplace(x);
  x = 1.0f / (1.0f + x);
}
CAERL_SIMD_INLINE void tanh_inplace(Vec& x) {  // 2 / (1 + exp(-2x)) - 1
  x = -2.0f * x;
  exp_inplace(x);
  x = 2.0f / (1.0f + x) - 1.0f;
}

// forward of one row block: gates (+ b_hh) in, activated out; c_{t-1} -> c~, tanh(c~), h~
template <bool kFirst>
CAERL_SIMD_INLINE void forward_block(Vec& i, Vec& f, Vec& g, Vec& o, const Vec* bias, const Vec& c_prev, Vec& c,
                                     Vec& tc, Vec& h) {
  i += bias[0];
  f += bias[1];
  g += bias[2];
  o += bias[3];
  sigmoid_inplace(i);
  sigmoid_inplace(f);
  tanh_inplace(g);
  sigmoid_inplace(o);
  c = kFirst ? i * g : f * c_prev + i * g;
  tc = c;
  tanh_inplace(tc);
  h = o * tc;
}

// one row of a forward step, lanes [j, j + n) of each gate block
template <bool kFirst>
CAERL_SIMD_INLINE void forward_lanes(float* z, const float* bias, const float* cp, float* c, float* tc, float* h,
                                     std::int64_t H, std::int64_t j, std::int64_t n) {
  Vec i, f, g, o, b[4], cpv{}, cv, tv, hv;
  const bool full = n == kLanes;
  for (int q = 0; q < 4; ++q) full ? load(b[q], bias + q * H + j) : load(b[q], bias + q * H + j, n);
  if (full) {
    load(i, z + j), load(f, z + H + j), load(g, z + 2 * H + j), load(o, z + 3 * H + j);
    if (!kFirst) load(cpv, cp + j);
  } else {
    load(i, z + j, n), load(f, z + H + j, n), load(g, z + 2 * H + j, n), load(o, z + 3 * H + j, n);
    if (!kFirst) load(cpv, cp + j, n);
  }
  forward_block<kFirst>(i, f, g, o, b, cpv, cv, tv, hv);
  if (full) {
    store(z + j, i), store(z + H + j, f), store(z + 2 * H + j, g), store(z + 3 * H + j, o);
    store(c + j, cv), store(tc + j, tv), store(h + j, hv);
  } else {
    store(z + j, i, n), store(z + H + j, f, n), store(z + 2 * H + j, g, n);
    store(z + 3 * H + j, o, n), store(c + j, cv, n), store(tc + j, tv, n), store(h + j, hv, n);
  }
}

// the forward step (lstm_gates.h), inlined into each entry point below
CAERL_SIMD_INLINE void forward_step(float* __restrict z, const float* __restrict bias, const float* __restrict c_prev,
                                    const float* __restrict h_prev, float* __restrict c, float* __restrict tc,
                                    float* __restrict h, const float* __restrict mask, std::int64_t mask_stride,
                                    std::int64_t B, std::int64_t H) {
  const auto row = static_cast<std::size_t>(H) * sizeof(float);
  for (std::int64_t b = 0; b < B; ++b) {
    float* zb = z + b * 4 * H;
    float *cb = c + b * H, *tb = tc + b * H, *hb = h + b * H;
    if (mask != nullptr && !(mask[b * mask_stride] > 0.5f)) {
      if (c_prev != nullptr) {
        std::memcpy(cb, c_prev + b * H, row);
        std::memcpy(hb, h_prev + b * H, row);
      } else {
        std::memset(cb, 0, row);
        std::memset(hb, 0, row);
      }
      continue;
    }
    for (std::int64_t j = 0; j < H; j += kLanes) {
      const std::int64_t n = std::min(kLanes, H - j);
      if (c_prev == nullptr) {
        forward_lanes<true>(zb, bias, nullptr, cb, tb, hb, H, j, n);
      } else {
        forward_lanes<false>(zb, bias, c_prev + b * H, cb, tb, hb, H, j, n);
      }
    }
  }
}

// backward of one row block: from the activated gates, tanh(c~), c_{t-1} and the gradients of
// h_t, c_t to those of the pre-activation gates and of c_{t-1}
CAERL_SIMD_INLINE void backward_block(const Vec& i, const Vec& f, const Vec& g, const Vec& o, const Vec& tc,
                                      const Vec& c_prev, const Vec& dh, const Vec& dc, Vec& dzi, Vec& dzf, Vec& dzg,
                                      Vec& dzo, Vec& dc_prev) {
  dzo = dh * tc * o * (1.0f - o);                  // h~ = o tanh(c~)
  const Vec dcs = dc + dh * o * (1.0f - tc * tc);  // dL/dc~
  dzi = dcs * g * i * (1.0f - i);                  // c~ = f c_{t-1} + i g
  dzf = dcs * c_prev * f * (1.0f - f);
  dzg = dcs * i * (1.0f - g * g);
  dc_prev = dcs * f;
}

CAERL_SIMD_INLINE void backward_lanes(const float* gates, const float* tc, const float* cp, const float* dh,
                                      const float* dc, float* dz, float* dc_prev, std::int64_t H, std::int64_t j,
                                      std::int64_t n) {
  Vec i, f, g, o, t, cpv{}, dhv, dcv{}, dzi, dzf, dzg, dzo, dcp;
  if (n == kLanes) {
    load(i, gates + j), load(f, gates + H + j), load(g, gates + 2 * H + j);
    load(o, gates + 3 * H + j), load(t, tc + j), load(dhv, dh + j);
    if (cp != nullptr) load(cpv, cp + j);
    if (dc != nullptr) load(dcv, dc + j);
  } else {
    load(i, gates + j, n), load(f, gates + H + j, n), load(g, gates + 2 * H + j, n);
    load(o, gates + 3 * H + j, n), load(t, tc + j, n), load(dhv, dh + j, n);
    if (cp != nullptr) load(cpv, cp + j, n);
    if (dc != nullptr) load(dcv, dc + j, n);
  }
  backward_block(i, f, g, o, t, cpv, dhv, dcv, dzi, dzf, dzg, dzo, dcp);
  if (n == kLanes) {
    store(dz + j, dzi), store(dz + H + j, dzf), store(dz + 2 * H + j, dzg);
    store(dz + 3 * H + j, dzo);
    if (dc_prev != nullptr) store(dc_prev + j, dcp);
  } else {
    store(dz + j, dzi, n), store(dz + H + j, dzf, n), store(dz + 2 * H + j, dzg, n);
    store(dz + 3 * H + j, dzo, n);
    if (dc_prev != nullptr) store(dc_prev + j, dcp, n);
  }
}

// the backward step (lstm_gates.h), inlined into each entry point below
CAERL_SIMD_INLINE void backward_step(const float* __restrict gates, const float* __restrict tc,
                                     const float* __restrict c_prev, const float* __restrict dh,
                                     const float* __restrict dc, const float* __restrict dy_prev,
                                     const float* __restrict mask, std::int64_t mask_stride, float* __restrict dz,
                                     float* __restrict dc_prev, float* __restrict dh_base, std::int64_t B,
                                     std::int64_t H) {
  const auto row = static_cast<std::size_t>(H) * sizeof(float);
  for (std::int64_t b = 0; b < B; ++b) {
    float* dzb = dz + b * 4 * H;
    const float* dhb = dh + b * H;
    const float* dcb = dc != nullptr ? dc + b * H : nullptr;
    const bool steps = mask == nullptr || mask[b * mask_stride] > 0.5f;
    if (dc_prev != nullptr) {
      float* base = dh_base + b * H;
      if (dy_prev != nullptr) {
        std::memcpy(base, dy_prev + b * H, row);
      } else {
        std::memset(base, 0, row);
      }
      if (!steps) {  // the state passed through unchanged
        for (std::int64_t j = 0; j < H; ++j) base[j] += dhb[j];
        if (dcb != nullptr) {
          std::memcpy(dc_prev + b * H, dcb, row);
        } else {
          std::memset(dc_prev + b * H, 0, row);
        }
      }
    }
    if (!steps) {
      std::memset(dzb, 0, 4 * row);
      continue;
    }
    const float* cpb = c_prev != nullptr ? c_prev + b * H : nullptr;
    float* dcpb = dc_prev != nullptr ? dc_prev + b * H : nullptr;
    for (std::int64_t j = 0; j < H; j += kLanes) {
      backward_lanes(gates + b * 4 * H, tc + b * H, cpb, dhb, dcb, dzb, dcpb, H, j, std::min(kLanes, H - j));
    }
  }
}

// each step twice: the clones for AVX-512, AVX2 and the baseline, picked at load time, and the
// baseline alone (what a machine without AVX2 runs), for tests to force on
CAERL_SIMD_CLONES void forward_best(float* z, const float* bias, const float* c_prev, const float* h_prev, float* c,
                                    float* tc, float* h, const float* mask, std::int64_t mask_stride, std::int64_t B,
                                    std::int64_t H) {
  forward_step(z, bias, c_prev, h_prev, c, tc, h, mask, mask_stride, B, H);
}
void forward_baseline(float* z, const float* bias, const float* c_prev, const float* h_prev, float* c, float* tc,
                      float* h, const float* mask, std::int64_t mask_stride, std::int64_t B, std::int64_t H) {
  forward_step(z, bias, c_prev, h_prev, c, tc, h, mask, mask_stride, B, H);
}
CAERL_SIMD_CLONES void backward_best(const float* gates, const float* tc, const float* c_prev, const float* dh,
                                     const float* dc, const float* dy_prev, const float* mask, std::int64_t mask_stride,
                                     float* dz, float* dc_prev, float* dh_base, std::int64_t B, std::int64_t H) {
  backward_step(gates, tc, c_prev, dh, dc, dy_prev, mask, mask_stride, dz, dc_prev, dh_base, B, H);
}
void backward_baseline(const float* gates, const float* tc, const float* c_prev, const float* dh, const float* dc,
                       const float* dy_prev, const float* mask, std::int64_t mask_stride, float* dz, float* dc_prev,
                       float* dh_base, std::int64_t B, std::int64_t H) {
  backward_step(gates, tc, c_prev, dh, dc, dy_prev, mask, mask_stride, dz, dc_prev, dh_base, B, H);
}

std::atomic<bool> g_baseline_only{false};

}  // namespace

void lstm_step_forward(float* z, const float* bias, const float* c_prev, const float* h_prev, float* c, float* tc,
                       float* h, const float* mask, std::int64_t mask_stride, std::int64_t B, std::int64_t H) {
  if (g_baseline_only.load(std::memory_order_relaxed)) {
    forward_baseline(z, bias, c_prev, h_prev, c, tc, h, mask, mask_stride, B, H);
  } else {
    forward_best(z, bias, c_prev, h_prev, c, tc, h, mask, mask_stride, B, H);
  }
}

void lstm_step_backward(const float* gates, const float* tc, const float* c_prev, const float* dh, const float* dc,
                        const float* dy_prev, const float* mask, std::int64_t mask_stride, float* dz, float* dc_prev,
                        float* dh_base, std::int64_t B, std::int64_t H) {
  if (g_baseline_only.load(std::memory_order_relaxed)) {
    backward_baseline(gates, tc, c_prev, dh, dc, dy_prev, mask, mask_stride, dz, dc_prev, dh_base, B, H);
  } else {
    backward_best(gates, tc, c_prev, dh, dc, dy_prev, mask, mask_stride, dz, dc_prev, dh_base, B, H);
  }
}

void force_baseline_lstm_gates(bool on) { g_baseline_only.store(on, std::memory_order_relaxed); }

}  // namespace caerl::nets::kernels
