// The hand-written kernels of the CAE encoder's attention block (declared in
// nets/kernels/attention.h): scaled dot-product attention forward and backward, residual +
// LayerNorm forward and backward. Raw float pointers, no torch: nets/cae.cpp wraps them in autograd
// functions.
#include "nets/kernels/attention.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <vector>

#include "nets/kernels/simd.h"

namespace caerl::nets::kernels {

namespace {

// Scaled dot-product attention over many tiny matrices (B * H of [L, dh], L <= ~100), in
// hand-vectorised loops (cae.cpp makes them one autograd node): LibTorch 1.13's CPU bmm runs one small
// GEMM (with select/as_strided dispatch overhead) per matrix, which made attention ~10x slower
// than its arithmetic. Input: the packed projection qkv [B, L, 3C] (q, k, v side by side,
// C = H * dh, head h = channels h*dh .. h*dh+dh-1), so there are no slices, permutes or copies
// around it; mask [B, L] additive (0 or -1e9) or undefined. Output [B, L, C].
//
// The kernels work on one (b, h) at a time, in 8-float vectors (GCC vector extensions, compiled
// for x86-64-v4, x86-64-v3 (AVX2 + FMA) and the baseline and picked at load time by
// target_clones; no ISA-specific code, vectors go by reference so no vector ABI is involved):
//   - rows of the score matrix are vectors over the keys j (K^T gathered once per (b, h), keys
//     padded to a multiple of 8 with zero keys at mask -inf), so q k^T, the mask, the softmax
//     (a vectorised Cephes expf) and its backward run 8 keys at a time;
//   - products with rows of V, K, Q, dO (p v, ds k, p^T dO, ds^T q) take a head row (dh = 8: one
//     vector) times a broadcast scalar;
//   - R = 4 query rows at a time share every load of K^T, V^T and the head rows (4 independent
//     accumulators per FMA chain).
// Other head sizes run the same code on zero-padded copies of the head rows (dh rounded up to a
// multiple of 8). Reductions run in a fixed order (no threads inside a call; samples are
// independent, so splitting the batch changes nothing): results are bit-identical run to
// run; they differ from a plain loop in the last bits (summation order, FMA, expf within ~1 ulp).

#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#define CAERL_CAE_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define CAERL_CAE_CLONES
#endif
#define CAERL_CAE_UNROLL _Pragma("GCC unroll 8")  // the loops over a block's rows: registers, not memory

constexpr std::int64_t kW = 8;  // lanes
constexpr int kRows = 4;        // query rows per block
typedef float Vec __attribute__((vector_size(kW * sizeof(float))));
typedef std::int32_t IVec __attribute__((vector_size(kW * sizeof(std::int32_t))));
template <int R>
using Vecs = Vec[static_cast<std::size_t>(R)];  // one per query row of a block

CAERL_SIMD_INLINE void load(Vec& v, const float* p) { std::memcpy(&v, p, sizeof v); }
CAERL_SIMD_INLINE void store(float* p, const Vec& v) { std::memcpy(p, &v, sizeof v); }
CAERL_SIMD_INLINE float hsum(const Vec& v) { return ((v[0] + v[4]) + (v[1] + v[5])) + ((v[2] + v[6]) + (v[3] + v[7])); }
// dst[0, n) = src[0, n) (full vectors, then the tail)
CAERL_SIMD_INLINE void copy_row(float* dst, const float* src, std::int64_t n) {
  std::int64_t j = 0;
  for (; j + kW <= n; j += kW) {
    Vec v;
    load(v, src + j);
    store(dst + j, v);
  }
  for (; j < n; ++j) dst[j] = src[j];
}

#if defined(__clang__)
#define CAERL_CAE_SHUFFLE(a, b, ...) __builtin_shufflevector(a, b, __VA_ARGS__)
#else
#define CAERL_CAE_SHUFFLE(a, b, ...) __builtin_shuffle(a, b, IVec{__VA_ARGS__})
#endif

// the sum and the maximum of the 8 lanes, in every lane (three shuffle steps)
CAERL_SIMD_INLINE void hsum_all(Vec& v) {
  v += CAERL_CAE_SHUFFLE(v, v, 4, 5, 6, 7, 0, 1, 2, 3);
  v += CAERL_CAE_SHUFFLE(v, v, 2, 3, 0, 1, 6, 7, 4, 5);
  v += CAERL_CAE_SHUFFLE(v, v, 1, 0, 3, 2, 5, 4, 7, 6);
}
CAERL_SIMD_INLINE void vmax(Vec& a, const Vec& b) { a = b > a ? b : a; }
CAERL_SIMD_INLINE void hmax_all(Vec& v) {
  vmax(v, CAERL_CAE_SHUFFLE(v, v, 4, 5, 6, 7, 0, 1, 2, 3));
  vmax(v, CAERL_CAE_SHUFFLE(v, v, 2, 3, 0, 1, 6, 7, 4, 5));
  vmax(v, CAERL_CAE_SHUFFLE(v, v, 1, 0, 3, 2, 5, 4, 7, 6));
}

// dst[e * ld + j] = src[j * stride + e] for e < 8, j < n: n head rows of 8 floats (n <= 8) to 8
// rows of n, through an in-register 8 x 8 transpose; lanes n .. 7 of dst become 0
CAERL_SIMD_INLINE void transpose8(float* dst, std::int64_t ld, const float* src, std::int64_t stride, std::int64_t n) {
  Vec r[kW];
  CAERL_CAE_UNROLL for (int k = 0; k < kW; ++k) {
    if (k < n) {
      load(r[k], src + k * stride);
    } else {
      r[k] = Vec{};
    }
  }
  Vec t[kW], u[kW];
  CAERL_CAE_UNROLL for (int k = 0; k < kW; k += 2) {
    t[k] = CAERL_CAE_SHUFFLE(r[k], r[k + 1], 0, 8, 1, 9, 4, 12, 5, 13);
    t[k + 1] = CAERL_CAE_SHUFFLE(r[k], r[k + 1], 2, 10, 3, 11, 6, 14, 7, 15);
  }
  CAERL_CAE_UNROLL for (int k = 0; k < kW; k += 4) {
    u[k] = CAERL_CAE_SHUFFLE(t[k], t[k + 2], 0, 1, 8, 9, 4, 5, 12, 13);            // columns 0 | 4
    u[k + 1] = CAERL_CAE_SHUFFLE(t[k], t[k + 2], 2, 3, 10, 11, 6, 7, 14, 15);      // 1 | 5
    u[k + 2] = CAERL_CAE_SHUFFLE(t[k + 1], t[k + 3], 0, 1, 8, 9, 4, 5, 12, 13);    // 2 | 6
    u[k + 3] = CAERL_CAE_SHUFFLE(t[k + 1], t[k + 3], 2, 3, 10, 11, 6, 7, 14, 15);  // 3 | 7
  }
  CAERL_CAE_UNROLL for (int e = 0; e < 4; ++e) {
    store(dst + e * ld, CAERL_CAE_SHUFFLE(u[e], u[e + 4], 0, 1, 2, 3, 8, 9, 10, 11));
    store(dst + (e + 4) * ld, CAERL_CAE_SHUFFLE(u[e], u[e + 4], 4, 5, 6, 7, 12, 13, 14, 15));
  }
}

// dst[e * Lp + j] = src[j * stride + e] for e < dh, j < L: K^T or V^T of one head
template <std::int64_t DH>
CAERL_SIMD_INLINE void transpose_head(float* dst, std::int64_t Lp, const float* src, std::int64_t stride,
                                      std::int64_t L, std::int64_t dh) {
  if (DH == kW) {
    for (std::int64_t j = 0; j < L; j += kW) transpose8(dst + j, Lp, src + j * stride, stride, std::min(kW, L - j));
  } else {
    for (std::int64_t j = 0; j < L; ++j) {
      for (std::int64_t e = 0; e < dh; ++e) dst[e * Lp + j] = src[j * stride + e];
    }
  }
}

// x <- exp(x) for the softmax's x = s - max s <= 0: Cephes' expf (range reduction by ln 2 in two
// parts, its polynomial; ~1 ulp); x < -87 (masked keys at -1e9, padding keys at -inf) gives
// exactly 0 (expf's value there is below 2e-38, and 0 from -104 on)
template <class V = Vec, class IV = IVec>
CAERL_SIMD_INLINE void softmax_exp(V& x) {
  const IV under = x < -87.0f;
  x = under ? V{} - 87.0f : x;
  simd::cephes_exp<V, IV>(x);
  x = under ? V{} : x;
}

// Shapes of one call. A head row (q_i, k_j, v_j, o_i, dO_i and their gradients) is dh floats;
// the kernels read and write ne = ceil(dh / 8) whole vectors of it, so with dh % 8 != 0 they work
// on zero-padded copies of the rows (dp = 8 * ne floats apart) instead of the packed tensors.
struct Dims {
  std::int64_t L, dh, Lp, nc, dp, ne;  // tokens, head size, L padded to 8, L / 8 chunks, dh padded, dh / 8
  float scale;
};
Dims dims_of(std::int64_t L, std::int64_t dh) {
  const std::int64_t nc = (L + kW - 1) / kW, ne = (dh + kW - 1) / kW;
  return {L, dh, nc * kW, nc, ne * kW, ne, 1.0f / std::sqrt(static_cast<float>(dh))};
}

// acc_r = sum_e x[(i0 + r) * xs + e] * t[e * Lp + 8c .. 8c + 7] for each chunk c of 8 keys, two
// chunks at a time (independent accumulators), handed to finish(acc, c) in the order of c:
// q k^T (t = K^T) in the forward, dO v^T (t = V^T) in the backward
template <int R, class Finish>
CAERL_SIMD_INLINE void rows_times_chunks(const float* x, std::int64_t xs, std::int64_t i0, const float* t,
                                         std::int64_t dh, const Dims& d, Finish&& finish) {
  std::int64_t c = 0;
  for (; c + 2 <= d.nc; c += 2) {
    Vecs<R> acc, acc2;
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] = Vec{}, acc2[r] = Vec{};
    for (std::int64_t e = 0; e < dh; ++e) {
      Vec k, k2;
      load(k, t + e * d.Lp + c * kW);
      load(k2, t + e * d.Lp + (c + 1) * kW);
      CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
        const float q = x[(i0 + r) * xs + e];
        acc[r] += q * k;
        acc2[r] += q * k2;
      }
    }
    finish(acc, c);
    finish(acc2, c + 1);
  }
  if (c < d.nc) {
    Vecs<R> acc;
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] = Vec{};
    for (std::int64_t e = 0; e < dh; ++e) {
      Vec k;
      load(k, t + e * d.Lp + c * kW);
      CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] += x[(i0 + r) * xs + e] * k;
    }
    finish(acc, c);
  }
}

// out_r = sum_j w[r * Lp + j] y_j over the keys j < L, for vector c of the head rows y_j (at stride
// ys); even and odd keys in separate accumulators: p V in the forward, ds K in the backward
template <int R>
CAERL_SIMD_INLINE void weighted_rows(const float* w, const float* y, std::int64_t ys, std::int64_t c, const Dims& d,
                                     Vecs<R>& out) {
  Vecs<R> acc, acc2;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] = Vec{}, acc2[r] = Vec{};
  std::int64_t j = 0;
  for (; j + 2 <= d.L; j += 2) {
    Vec v, v2;
    load(v, y + j * ys + c * kW);
    load(v2, y + (j + 1) * ys + c * kW);
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      acc[r] += w[r * d.Lp + j] * v;
      acc2[r] += w[r * d.Lp + j + 1] * v2;
    }
  }
  if (j < d.L) {
    Vec v;
    load(v, y + j * ys + c * kW);
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] += w[r * d.Lp + j] * v;
  }
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) out[r] = acc[r] + acc2[r];
}

// forward of one (b, h), query rows i0 .. i0 + R - 1:
//   s_ij = q_i . k_j * scale + m_j; p_i = softmax_j(s_i) (-> P [L, L] when P != null); o_i = p_i V
struct HeadFwd {
  const float *q, *v, *kt, *m;  // q, v rows at stride qs, vs; kt = K^T [dh][Lp]; m [Lp] mask, -inf past L
  std::int64_t qs, vs;
  float* o;  // output rows at stride os
  std::int64_t os;
  float* P;  // [L, L] or null
  float* s;  // scratch [R][Lp]
};

template <int R, std::int64_t DH>  // DH = 8: the head size known at compile time (one vector); 0: any
CAERL_SIMD_INLINE void forward_rows(const HeadFwd& a, const Dims& d, std::int64_t i0) {
  const std::int64_t ne = DH > 0 ? 1 : d.ne, dh = DH > 0 ? DH : d.dh;
  Vecs<R> mx;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) mx[r] = Vec{} - std::numeric_limits<float>::infinity();
  // scores, 8 keys at a time (two chunks of keys at once: independent accumulators)
  auto finish = [&](Vecs<R>& acc, std::int64_t c) {
    Vec m;
    load(m, a.m + c * kW);
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      acc[r] = acc[r] * d.scale + m;
      store(a.s + r * d.Lp + c * kW, acc[r]);
      vmax(mx[r], acc[r]);
    }
  };
  rows_times_chunks<R>(a.q, a.qs, i0, a.kt, dh, d, finish);
  // softmax numerators e_ij = exp(s_ij - max_j s_ij) and their sums, the R rows interleaved
  Vecs<R> sum;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) hmax_all(mx[r]), sum[r] = Vec{};
  for (std::int64_t c = 0; c < d.nc; ++c) {
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      Vec x;
      load(x, a.s + r * d.Lp + c * kW);
      x -= mx[r];
      softmax_exp(x);
      sum[r] += x;
      store(a.s + r * d.Lp + c * kW, x);
    }
  }
  Vecs<R>& inv = sum;  // 1 / sum_j e_ij in every lane
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) hsum_all(sum[r]), inv[r] = 1.0f / sum[r];
  if (a.P != nullptr) {  // p_ij = e_ij / sum_j e_ij
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      const float* sr = a.s + r * d.Lp;
      float* pr = a.P + (i0 + r) * d.L;
      std::int64_t j = 0;
      for (; j + kW <= d.L; j += kW) {
        Vec x;
        load(x, sr + j);
        store(pr + j, x * inv[r]);
      }
      for (; j < d.L; ++j) pr[j] = sr[j] * inv[r][0];
    }
  }
  // o_i = (sum_j e_ij v_j) / sum_j e_ij; even and odd keys in separate accumulators
  for (std::int64_t c = 0; c < ne; ++c) {
    Vecs<R> acc;
    weighted_rows<R>(a.s, a.v, a.vs, c, d, acc);
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) store(a.o + (i0 + r) * a.os + c * kW, acc[r] * inv[r]);
  }
}

template <std::int64_t DH>
CAERL_SIMD_INLINE void forward_head(const HeadFwd& a, const Dims& d) {
  std::int64_t i = 0;
  for (; i + kRows <= d.L; i += kRows) forward_rows<kRows, DH>(a, d, i);
  for (; i < d.L; ++i) forward_rows<1, DH>(a, d, i);
}

// the whole forward: QKV [B, L, 3C], M [B, L] or null -> O [B, L, C], P [B, H, L, L] (or null)
template <std::int64_t DH>
CAERL_SIMD_INLINE void attention_forward_impl(const float* QKV, const float* M, float* O, float* P, std::int64_t B,
                                              std::int64_t L, std::int64_t C, std::int64_t H) {
  const Dims d = dims_of(L, C / H);
  const std::int64_t S = 3 * C, dh = d.dh;
  const bool padded = d.dp != dh;  // head rows copied to zero-padded scratch
  std::vector<float> buf(static_cast<std::size_t>((dh + 1 + kRows) * d.Lp + (padded ? 2 * L * d.dp : 0)), 0.0f);
  float* kt = buf.data();
  float* m = kt + dh * d.Lp;
  float* s = m + d.Lp;
  float* vpad = s + kRows * d.Lp;  // [L][dp] (padded only)
  float* opad = vpad + L * d.dp;   // [L][dp]
  for (std::int64_t j = L; j < d.Lp; ++j) m[j] = -std::numeric_limits<float>::infinity();
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t j = 0; j < L; ++j) m[j] = M != nullptr ? M[b * L + j] : 0.0f;
    for (std::int64_t h = 0; h < H; ++h) {
      const float* Q = QKV + b * L * S + h * dh;
      const float* K = Q + C;
      const float* V = Q + 2 * C;
      transpose_head<DH>(kt, d.Lp, K, S, L, dh);
      HeadFwd a{Q, V, kt, m, S, S, O + b * L * C + h * dh, C, P != nullptr ? P + (b * H + h) * L * L : nullptr, s};
      if (padded) {
        for (std::int64_t j = 0; j < L; ++j) std::copy(V + j * S, V + j * S + dh, vpad + j * d.dp);
        a.v = vpad, a.vs = d.dp, a.o = opad, a.os = d.dp;
      }
      forward_head<DH>(a, d);
      if (padded) {
        float* Ob = O + b * L * C + h * dh;
        for (std::int64_t i = 0; i < L; ++i) std::copy(opad + i * d.dp, opad + i * d.dp + dh, Ob + i * C);
      }
    }
  }
}

CAERL_CAE_CLONES
void attention_forward_dh8(const float* QKV, const float* M, float* O, float* P, std::int64_t B, std::int64_t L,
                           std::int64_t C, std::int64_t H) {
  attention_forward_impl<8>(QKV, M, O, P, B, L, C, H);
}

void attention_forward_dh8_baseline(const float* QKV, const float* M, float* O, float* P, std::int64_t B,
                                    std::int64_t L, std::int64_t C, std::int64_t H) {
  attention_forward_impl<8>(QKV, M, O, P, B, L, C, H);
}

CAERL_CAE_CLONES
void attention_forward_any(const float* QKV, const float* M, float* O, float* P, std::int64_t B, std::int64_t L,
                           std::int64_t C, std::int64_t H) {
  attention_forward_impl<0>(QKV, M, O, P, B, L, C, H);
}

void attention_forward_any_baseline(const float* QKV, const float* M, float* O, float* P, std::int64_t B,
                                    std::int64_t L, std::int64_t C, std::int64_t H) {
  attention_forward_impl<0>(QKV, M, O, P, B, L, C, H);
}

// backward of one (b, h), query rows i0 .. i0 + R - 1, from P and G = dL/dO:
//   dv_j += sum_i p_ij g_i;  dp_ij = g_i . v_j;  ds_ij = p_ij (dp_ij - sum_j' p_ij' dp_ij') scale
//   dq_i = sum_j ds_ij k_j;  dk_j += sum_i ds_ij q_i
struct HeadBwd {
  const float *q, *k, *g, *vt, *P;  // q, k, g rows at stride qs, ks, gs; vt = V^T [dh][Lp]; P [L, L]
  std::int64_t qs, ks, gs;
  float *dq, *dk, *dv;  // rows at stride dqs, dks (dk and dv); dk, dv accumulate (zeroed first)
  std::int64_t dqs, dks;
  float *p, *ds;  // scratch [R][Lp]: P rows (zero past L), ds rows
};

template <int R, std::int64_t DH>
CAERL_SIMD_INLINE void backward_rows(const HeadBwd& a, const Dims& d, std::int64_t i0) {
  const std::int64_t ne = DH > 0 ? 1 : d.ne, dh = DH > 0 ? DH : d.dh;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) copy_row(a.p + r * d.Lp, a.P + (i0 + r) * d.L, d.L);
  // dp, 8 keys at a time (two chunks at once), and the row sums of p * dp
  Vecs<R> rsum;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) rsum[r] = Vec{};
  auto finish = [&](const Vecs<R>& acc, std::int64_t c) {
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      Vec p;
      load(p, a.p + r * d.Lp + c * kW);
      rsum[r] += p * acc[r];
      store(a.ds + r * d.Lp + c * kW, acc[r]);
    }
  };
  rows_times_chunks<R>(a.g, a.gs, i0, a.vt, dh, d, finish);
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
    Vec& rs = rsum[r];  // sum_j p_ij dp_ij in every lane
    hsum_all(rs);
    for (std::int64_t c = 0; c < d.nc; ++c) {
      Vec p, dp;
      load(p, a.p + r * d.Lp + c * kW);
      load(dp, a.ds + r * d.Lp + c * kW);
      store(a.ds + r * d.Lp + c * kW, p * (dp - rs) * d.scale);
    }
  }
  for (std::int64_t c = 0; c < ne; ++c) {
    // dv_j, dk_j for every key j
    Vecs<R> g, q;
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      load(g[r], a.g + (i0 + r) * a.gs + c * kW);
      load(q[r], a.q + (i0 + r) * a.qs + c * kW);
    }
    for (std::int64_t j = 0; j < d.L; ++j) {
      Vec dv, dk;
      load(dv, a.dv + j * a.dks + c * kW);
      load(dk, a.dk + j * a.dks + c * kW);
      CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
        dv += a.p[r * d.Lp + j] * g[r];
        dk += a.ds[r * d.Lp + j] * q[r];
      }
      store(a.dv + j * a.dks + c * kW, dv);
      store(a.dk + j * a.dks + c * kW, dk);
    }
    // dq_i
    Vecs<R> dq;
    weighted_rows<R>(a.ds, a.k, a.ks, c, d, dq);
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) store(a.dq + (i0 + r) * a.dqs + c * kW, dq[r]);
  }
}

template <std::int64_t DH>
CAERL_SIMD_INLINE void backward_head(const HeadBwd& a, const Dims& d) {
  std::int64_t i = 0;
  for (; i + kRows <= d.L; i += kRows) backward_rows<kRows, DH>(a, d, i);
  for (; i < d.L; ++i) backward_rows<1, DH>(a, d, i);
}

// the whole backward: QKV [B, L, 3C], P [B, H, L, L], G [B, L, C] -> D = dL/dQKV [B, L, 3C]
// (every element written)
template <std::int64_t DH>
CAERL_SIMD_INLINE void attention_backward_impl(const float* QKV, const float* P, const float* G, float* D,
                                               std::int64_t B, std::int64_t L, std::int64_t C, std::int64_t H) {
  const Dims d = dims_of(L, C / H);
  const std::int64_t S = 3 * C, dh = d.dh, dp = d.dp;
  const bool padded = dp != dh;
  // vt [dh][Lp], p and ds [R][Lp]; padded: q, k, g, dq, dk, dv [L][dp]
  std::vector<float> buf(static_cast<std::size_t>((dh + 2 * kRows) * d.Lp + (padded ? 6 * L * dp : 0)), 0.0f);
  float* vt = buf.data();
  float* ps = vt + dh * d.Lp;
  float* ds = ps + kRows * d.Lp;
  float* pad = ds + kRows * d.Lp;
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t h = 0; h < H; ++h) {
      const std::int64_t off = b * L * S + h * dh;
      const float* Q = QKV + off;
      const float* K = Q + C;
      const float* V = Q + 2 * C;
      const float* Gb = G + b * L * C + h * dh;
      float* DQ = D + off;
      transpose_head<DH>(vt, d.Lp, V, S, L, dh);
      HeadBwd a{Q, K, Gb, vt, P + (b * H + h) * L * L, S, S, C, DQ, DQ + C, DQ + 2 * C, S, S, ps, ds};
      if (padded) {
        float *q = pad, *k = q + L * dp, *g = k + L * dp;
        for (std::int64_t j = 0; j < L; ++j) {
          std::copy(Q + j * S, Q + j * S + dh, q + j * dp);
          std::copy(K + j * S, K + j * S + dh, k + j * dp);
          std::copy(Gb + j * C, Gb + j * C + dh, g + j * dp);
        }
        a.q = q, a.k = k, a.g = g, a.qs = a.ks = a.gs = dp;
        a.dq = g + L * dp, a.dk = a.dq + L * dp, a.dv = a.dk + L * dp, a.dqs = a.dks = dp;
        std::fill(a.dk, a.dk + 2 * L * dp, 0.0f);  // dk, dv
      } else {
        for (std::int64_t j = 0; j < L; ++j) {
          std::fill(a.dk + j * S, a.dk + j * S + dh, 0.0f);
          std::fill(a.dv + j * S, a.dv + j * S + dh, 0.0f);
        }
      }
      backward_head<DH>(a, d);
      if (padded) {
        for (std::int64_t j = 0; j < L; ++j) {
          std::copy(a.dq + j * dp, a.dq + j * dp + dh, DQ + j * S);
          std::copy(a.dk + j * dp, a.dk + j * dp + dh, DQ + C + j * S);
          std::copy(a.dv + j * dp, a.dv + j * dp + dh, DQ + 2 * C + j * S);
        }
      }
    }
  }
}

CAERL_CAE_CLONES
void attention_backward_dh8(const float* QKV, const float* P, const float* G, float* D, std::int64_t B, std::int64_t L,
                            std::int64_t C, std::int64_t H) {
  attention_backward_impl<8>(QKV, P, G, D, B, L, C, H);
}

void attention_backward_dh8_baseline(const float* QKV, const float* P, const float* G, float* D, std::int64_t B,
                                     std::int64_t L, std::int64_t C, std::int64_t H) {
  attention_backward_impl<8>(QKV, P, G, D, B, L, C, H);
}

CAERL_CAE_CLONES
void attention_backward_any(const float* QKV, const float* P, const float* G, float* D, std::int64_t B, std::int64_t L,
                            std::int64_t C, std::int64_t H) {
  attention_backward_impl<0>(QKV, P, G, D, B, L, C, H);
}

void attention_backward_any_baseline(const float* QKV, const float* P, const float* G, float* D, std::int64_t B,
                                     std::int64_t L, std::int64_t C, std::int64_t H) {
  attention_backward_impl<0>(QKV, P, G, D, B, L, C, H);
}

// ---- the same attention with the batch in the lanes --------------------------------------------
//
// For a batch, 16 samples at a time (a tile) share every vector: lane s holds sample b0 + s, so
// each score, exponential and product is one vertical vector operation over 16 samples, with no
// key padding, no horizontal reduction and no broadcast. Each lane performs, in the same order,
// exactly the operations the row kernels above perform for its sample: the same FMA chains over
// the head size, the same even/odd key accumulators, the softmax sums in the row kernels' order
// (lane l of 8 takes keys l, l + 8, l + 16, ..., then hsum_all's three-step tree) and the same
// expf. The results are therefore bit-identical to the row kernels' (the tests compare bits), for
// any batch, split or tile. A tile's q, k, v (and dO) rows of one head are transposed into
// lane-major scratch with the 8 x 8 in-register transpose and the results transposed back; the
// attention weights stay lane-major between the forward and the backward: [tile][h][i][j][16].

constexpr std::int64_t kT = kLaneTile;  // lanes of a tile vector: samples per tile
typedef float TVec __attribute__((vector_size(kT * sizeof(float))));
typedef std::int32_t TIVec __attribute__((vector_size(kT * sizeof(std::int32_t))));
template <int R>
using TVecs = TVec[static_cast<std::size_t>(R)];  // one per query row of a block

// dst[(l * n + e) * 16 + s] = src[s * bs + l * ls + e] for s < ns, l < L, e < n; lanes ns .. 15
// become 0
CAERL_SIMD_INLINE void to_lanes(TVec* dst, const float* src, std::int64_t bs, std::int64_t ls, std::int64_t L,
                                std::int64_t n, std::int64_t ns) {
  float* d = reinterpret_cast<float*>(dst);
  for (std::int64_t l = 0; l < L; ++l) {
    std::int64_t e0 = 0;
    for (; e0 + kW <= n; e0 += kW) {
      for (std::int64_t half = 0; half < kT; half += kW) {
        float* out = d + (l * n + e0) * kT + half;
        const std::int64_t cnt = std::min(kW, ns - half);
        if (cnt > 0) {
          transpose8(out, kT, src + half * bs + l * ls + e0, bs, cnt);
        } else {
          for (std::int64_t e = 0; e < kW; ++e) store(out + e * kT, Vec{});
        }
      }
    }
    for (; e0 < n; ++e0) {
      float* out = d + (l * n + e0) * kT;
      for (std::int64_t s = 0; s < kT; ++s) out[s] = s < ns ? src[s * bs + l * ls + e0] : 0.0f;
    }
  }
}

// dst[s * bs + l * ls + e] = src[(l * n + e) * 16 + s] for s < ns, l < L, e < n
CAERL_SIMD_INLINE void from_lanes(float* dst, const TVec* src, std::int64_t bs, std::int64_t ls, std::int64_t L,
                                  std::int64_t n, std::int64_t ns) {
  const float* sp = reinterpret_cast<const float*>(src);
  for (std::int64_t l = 0; l < L; ++l) {
    std::int64_t e0 = 0;
    for (; e0 + kW <= n; e0 += kW) {
      for (std::int64_t half = 0; half < kT && half < ns; half += kW) {
        const float* in = sp + (l * n + e0) * kT + half;
        float* out = dst + half * bs + l * ls + e0;
        if (ns - half >= kW) {
          transpose8(out, bs, in, kT, kW);
        } else {
          for (std::int64_t s = 0; s < ns - half; ++s) {
            for (std::int64_t e = 0; e < kW; ++e) out[s * bs + e] = in[e * kT + s];
          }
        }
      }
    }
    for (; e0 < n; ++e0) {
      for (std::int64_t s = 0; s < ns; ++s) dst[s * bs + l * ls + e0] = sp[(l * n + e0) * kT + s];
    }
  }
}

CAERL_SIMD_INLINE void tvmax(TVec& a, const TVec& b) { a = b > a ? b : a; }
// the attention weights cross from the forward to the backward in memory of any alignment
CAERL_SIMD_INLINE void tload(TVec& v, const float* p) { std::memcpy(&v, p, sizeof v); }
CAERL_SIMD_INLINE void tstore(float* p, const TVec& v) { std::memcpy(p, &v, sizeof v); }

// sum_j x[r * L + j] (* y[r * L + j] when Y) for j < L, in the row kernels' order: 8 partial sums,
// partial l taking j = l, l + 8, ... in turn (from 0), then ((0 + 4) + (2 + 6)) + ((1 + 5) + (3 + 7))
template <bool Y>
CAERL_SIMD_INLINE void row_sum(TVec& sum, const TVec* x, const TVec* y, std::int64_t L) {
  TVec t[kW];
  CAERL_CAE_UNROLL for (int l = 0; l < kW; ++l) t[l] = TVec{};
  auto add = [&](std::int64_t j, int l) {
    if (Y) {
      t[l] += x[j] * y[j];
    } else {
      t[l] += x[j];
    }
  };
  std::int64_t c = 0;
  for (; c + kW <= L; c += kW) {
    CAERL_CAE_UNROLL for (int l = 0; l < kW; ++l) add(c + l, l);
  }
  for (int l = 0; c + l < L; ++l) add(c + l, l);
  sum = ((t[0] + t[4]) + (t[2] + t[6])) + ((t[1] + t[5]) + (t[3] + t[7]));
}

// out_r = sum_j w[r * L + j] y[j * dh + x] over the keys j < L, for column x of the head rows y;
// even and odd keys in separate accumulators, as weighted_rows: p V in the forward, ds K in the
// backward
template <int R>
CAERL_SIMD_INLINE void lanes_weighted_rows(const TVec* w, const TVec* y, std::int64_t L, std::int64_t dh,
                                           std::int64_t x, TVecs<R>& out) {
  TVecs<R> acc, acc2;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] = TVec{}, acc2[r] = TVec{};
  std::int64_t j = 0;
  for (; j + 2 <= L; j += 2) {
    const TVec v = y[j * dh + x], v2 = y[(j + 1) * dh + x];
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      acc[r] += w[r * L + j] * v;
      acc2[r] += w[r * L + j + 1] * v2;
    }
  }
  if (j < L) {
    const TVec v = y[j * dh + x];
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] += w[r * L + j] * v;
  }
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) out[r] = acc[r] + acc2[r];
}

// one (tile, head), lane-major: q, k, v [L][dh], mask m [L]
struct LaneHead {
  const TVec *q, *k, *v, *m;
  std::int64_t L, dh;
  float scale;
};

// forward rows i0 .. i0 + R - 1: o [L][dh]; P [L][L][16] floats (or null); e: scratch [R][L]
template <int R, std::int64_t DH>  // DH: the head size known at compile time (8), or 0 (any)
CAERL_SIMD_INLINE void lanes_forward_rows(const LaneHead& a, std::int64_t i0, TVec* o, float* P, TVec* e) {
  const std::int64_t L = a.L, dh = DH > 0 ? DH : a.dh;
  const TVec* q = a.q + i0 * dh;
  TVecs<R> mx;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) mx[r] = TVec{} - std::numeric_limits<float>::infinity();
  for (std::int64_t j = 0; j < L; ++j) {
    TVecs<R> acc;
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] = TVec{};
    const TVec* kj = a.k + j * dh;
    for (std::int64_t x = 0; x < dh; ++x) {
      CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] += q[r * dh + x] * kj[x];
    }
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      acc[r] = acc[r] * a.scale + a.m[j];
      e[r * L + j] = acc[r];
      tvmax(mx[r], acc[r]);
    }
  }
  TVecs<R> inv;
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
    for (std::int64_t j = 0; j < L; ++j) {
      TVec x = e[r * L + j];
      x -= mx[r];
      softmax_exp<TVec, TIVec>(x);
      e[r * L + j] = x;
    }
    row_sum<false>(inv[r], e + r * L, nullptr, L);
    inv[r] = 1.0f / inv[r];
  }
  if (P != nullptr) {
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
      for (std::int64_t j = 0; j < L; ++j) tstore(P + ((i0 + r) * L + j) * kT, e[r * L + j] * inv[r]);
    }
  }
  for (std::int64_t x = 0; x < dh; ++x) {
    TVecs<R> acc;
    lanes_weighted_rows<R>(e, a.v, L, dh, x, acc);
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) o[(i0 + r) * dh + x] = acc[r] * inv[r];
  }
}

// scratch of one thread: n vectors, aligned to a vector (std::vector does not align beyond 16
// bytes here), reused from call to call
TVec* lane_scratch(std::size_t n) {
  struct Buffer {
    TVec* data = nullptr;
    std::size_t size = 0;
    ~Buffer() { std::free(data); }
  };
  thread_local Buffer buf;
  if (buf.size < n) {
    std::free(buf.data);
    buf.data = static_cast<TVec*>(std::aligned_alloc(sizeof(TVec), n * sizeof(TVec)));
    if (buf.data == nullptr) throw std::bad_alloc();
    buf.size = n;
  }
  return buf.data;
}

template <std::int64_t DH>
CAERL_SIMD_INLINE void attention_forward_lanes_dh(const float* QKV, const float* M, float* O, float* P, std::int64_t B,
                                                  std::int64_t L, std::int64_t C, std::int64_t H) {
  const std::int64_t dh = C / H, S = 3 * C, hs = L * dh;
  TVec* q = lane_scratch(static_cast<std::size_t>(4 * hs + L + kRows * L));
  TVec *k = q + hs, *v = k + hs, *o = v + hs, *m = o + hs, *e = m + L;
  const LaneHead a{q, k, v, m, L, dh, dims_of(L, dh).scale};
  for (std::int64_t b0 = 0; b0 < B; b0 += kT) {
    const std::int64_t ns = std::min(kT, B - b0);
    for (std::int64_t j = 0; j < L; ++j) {
      for (std::int64_t s = 0; s < kT; ++s) m[j][s] = M != nullptr && s < ns ? M[(b0 + s) * L + j] : 0.0f;
    }
    for (std::int64_t h = 0; h < H; ++h) {
      const float* src = QKV + b0 * L * S + h * dh;
      to_lanes(q, src, L * S, S, L, dh, ns);
      to_lanes(k, src + C, L * S, S, L, dh, ns);
      to_lanes(v, src + 2 * C, L * S, S, L, dh, ns);
      float* p = P != nullptr ? P + ((b0 / kT) * H + h) * L * L * kT : nullptr;
      std::int64_t i = 0;
      for (; i + kRows <= L; i += kRows) lanes_forward_rows<kRows, DH>(a, i, o, p, e);
      for (; i < L; ++i) lanes_forward_rows<1, DH>(a, i, o, p, e);
      from_lanes(O + b0 * L * C + h * dh, o, L * C, C, L, dh, ns);
    }
  }
}

// backward rows i0 .. i0 + R - 1 from P [L][L][16] floats and g = dL/do [L][dh]: dq rows; dk, dv
// accumulate; p, ds: scratch [R][L]
template <int R, std::int64_t DH>
CAERL_SIMD_INLINE void lanes_backward_rows(const LaneHead& a, const TVec* g, const float* P, std::int64_t i0, TVec* dq,
                                           TVec* dk, TVec* dv, TVec* p, TVec* ds) {
  const std::int64_t L = a.L, dh = DH > 0 ? DH : a.dh;
  const TVec *q = a.q + i0 * dh, *gi = g + i0 * dh;
  for (std::int64_t x = 0; x < R * L; ++x) tload(p[x], P + (i0 * L + x) * kT);
  // dp_ij = g_i . v_j (into ds), then ds_ij = p_ij (dp_ij - sum_j' p_ij' dp_ij') scale
  for (std::int64_t j = 0; j < L; ++j) {
    TVecs<R> acc;
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] = TVec{};
    const TVec* vj = a.v + j * dh;
    for (std::int64_t x = 0; x < dh; ++x) {
      CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) acc[r] += gi[r * dh + x] * vj[x];
    }
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) ds[r * L + j] = acc[r];
  }
  CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
    TVec rs;
    row_sum<true>(rs, p + r * L, ds + r * L, L);
    for (std::int64_t j = 0; j < L; ++j) ds[r * L + j] = p[r * L + j] * (ds[r * L + j] - rs) * a.scale;
  }
  for (std::int64_t j = 0; j < L; ++j) {
    for (std::int64_t x = 0; x < dh; ++x) {
      TVec dvx = dv[j * dh + x], dkx = dk[j * dh + x];
      CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) {
        dvx += p[r * L + j] * gi[r * dh + x];
        dkx += ds[r * L + j] * q[r * dh + x];
      }
      dv[j * dh + x] = dvx;
      dk[j * dh + x] = dkx;
    }
  }
  for (std::int64_t x = 0; x < dh; ++x) {
    TVecs<R> acc;
    lanes_weighted_rows<R>(ds, a.k, L, dh, x, acc);
    CAERL_CAE_UNROLL for (int r = 0; r < R; ++r) dq[(i0 + r) * dh + x] = acc[r];
  }
}

template <std::int64_t DH>
CAERL_SIMD_INLINE void attention_backward_lanes_dh(const float* QKV, const float* P, const float* G, float* D,
                                                   std::int64_t B, std::int64_t L, std::int64_t C, std::int64_t H) {
  const std::int64_t dh = C / H, S = 3 * C, hs = L * dh;
  TVec* q = lane_scratch(static_cast<std::size_t>(7 * hs + 2 * kRows * L));
  TVec *k = q + hs, *v = k + hs, *g = v + hs, *dq = g + hs, *dk = dq + hs, *dv = dk + hs, *ds = dv + hs;
  TVec* ps = ds + kRows * L;
  const LaneHead a{q, k, v, nullptr, L, dh, dims_of(L, dh).scale};
  for (std::int64_t b0 = 0; b0 < B; b0 += kT) {
    const std::int64_t ns = std::min(kT, B - b0);
    for (std::int64_t h = 0; h < H; ++h) {
      const float* src = QKV + b0 * L * S + h * dh;
      to_lanes(q, src, L * S, S, L, dh, ns);
      to_lanes(k, src + C, L * S, S, L, dh, ns);
      to_lanes(v, src + 2 * C, L * S, S, L, dh, ns);
      to_lanes(g, G + b0 * L * C + h * dh, L * C, C, L, dh, ns);
      std::fill(dk, dk + 2 * hs, TVec{});  // dk, dv
      const float* p = P + ((b0 / kT) * H + h) * L * L * kT;
      std::int64_t i = 0;
      for (; i + kRows <= L; i += kRows) lanes_backward_rows<kRows, DH>(a, g, p, i, dq, dk, dv, ps, ds);
      for (; i < L; ++i) lanes_backward_rows<1, DH>(a, g, p, i, dq, dk, dv, ps, ds);
      float* dst = D + b0 * L * S + h * dh;
      from_lanes(dst, dq, L * S, S, L, dh, ns);
      from_lanes(dst + C, dk, L * S, S, L, dh, ns);
      from_lanes(dst + 2 * C, dv, L * S, S, L, dh, ns);
    }
  }
}

// the head size 8 compiled as a constant (the CAE default), any other at run time
CAERL_SIMD_INLINE void attention_forward_lanes_impl(const float* QKV, const float* M, float* O, float* P,
                                                    std::int64_t B, std::int64_t L, std::int64_t C, std::int64_t H) {
  if (C / H == kW) {
    attention_forward_lanes_dh<kW>(QKV, M, O, P, B, L, C, H);
  } else {
    attention_forward_lanes_dh<0>(QKV, M, O, P, B, L, C, H);
  }
}
CAERL_SIMD_INLINE void attention_backward_lanes_impl(const float* QKV, const float* P, const float* G, float* D,
                                                     std::int64_t B, std::int64_t L, std::int64_t C, std::int64_t H) {
  if (C / H == kW) {
    attention_backward_lanes_dh<kW>(QKV, P, G, D, B, L, C, H);
  } else {
    attention_backward_lanes_dh<0>(QKV, P, G, D, B, L, C, H);
  }
}

CAERL_CAE_CLONES
void attention_forward_lanes_best(const float* QKV, const float* M, float* O, float* P, std::int64_t B, std::int64_t L,
                                  std::int64_t C, std::int64_t H) {
  attention_forward_lanes_impl(QKV, M, O, P, B, L, C, H);
}
void attention_forward_lanes_baseline(const float* QKV, const float* M, float* O, float* P, std::int64_t B,
                                      std::int64_t L, std::int64_t C, std::int64_t H) {
  attention_forward_lanes_impl(QKV, M, O, P, B, L, C, H);
}
CAERL_CAE_CLONES
void attention_backward_lanes_best(const float* QKV, const float* P, const float* G, float* D, std::int64_t B,
                                   std::int64_t L, std::int64_t C, std::int64_t H) {
  attention_backward_lanes_impl(QKV, P, G, D, B, L, C, H);
}
void attention_backward_lanes_baseline(const float* QKV, const float* P, const float* G, float* D, std::int64_t B,
                                       std::int64_t L, std::int64_t C, std::int64_t H) {
  attention_backward_lanes_impl(QKV, P, G, D, B, L, C, H);
}

// ---- residual connection + LayerNorm over rows of C floats (8 at a time, then the tail) -------

// row i: r = x + a; mean, var (two passes, biased); rstd = 1 / sqrt(var + eps);
// y = (r - mean) rstd w + b; stats[i] = (mean, rstd)
CAERL_SIMD_INLINE void residual_norm_forward_impl(const float* X, const float* A, const float* W, const float* Bi,
                                                  float* R, float* Y, float* stats, std::int64_t N, std::int64_t C,
                                                  float eps) {
  const std::int64_t C8 = C / kW * kW;
  const float inv_c = 1.0f / static_cast<float>(C);
  for (std::int64_t i = 0; i < N; ++i) {
    const float *x = X + i * C, *a = A + i * C;
    float *r = R + i * C, *y = Y + i * C;
    Vec sv{};
    float ss = 0.0f;
    std::int64_t j = 0;
    for (; j < C8; j += kW) {
      Vec xv, av;
      load(xv, x + j);
      load(av, a + j);
      const Vec rv = xv + av;
      store(r + j, rv);
      sv += rv;
    }
    for (; j < C; ++j) ss += (r[j] = x[j] + a[j]);
    const float mean = (hsum(sv) + ss) * inv_c;
    Vec qv{};
    float qs = 0.0f;
    for (j = 0; j < C8; j += kW) {
      Vec rv;
      load(rv, r + j);
      rv -= mean;
      qv += rv * rv;
    }
    for (; j < C; ++j) qs += (r[j] - mean) * (r[j] - mean);
    const float rstd = 1.0f / std::sqrt((hsum(qv) + qs) * inv_c + eps);
    for (j = 0; j < C8; j += kW) {
      Vec rv, wv, bv;
      load(rv, r + j);
      load(wv, W + j);
      load(bv, Bi + j);
      store(y + j, (rv - mean) * rstd * wv + bv);
    }
    for (; j < C; ++j) y[j] = (r[j] - mean) * rstd * W[j] + Bi[j];
    stats[2 * i] = mean;
    stats[2 * i + 1] = rstd;
  }
}

// backward from dy (row b * L + l at DY + b * s0 + l * s1): with xh = (r - mean) rstd, g = dy w,
// dr = rstd (g - mean_j g - xh mean_j (g xh)); dw += dy xh, db += dy (rows in order)
CAERL_SIMD_INLINE void residual_norm_backward_impl(const float* R, const float* stats, const float* W, const float* DY,
                                                   std::int64_t s0, std::int64_t s1, std::int64_t L, float* DR,
                                                   float* DW, float* DB, std::int64_t N, std::int64_t C) {
  const std::int64_t C8 = C / kW * kW;
  const float inv_c = 1.0f / static_cast<float>(C);
  std::fill(DW, DW + C, 0.0f);
  std::fill(DB, DB + C, 0.0f);
  for (std::int64_t i = 0; i < N; ++i) {
    const float* r = R + i * C;
    const float* dy = DY + (i / L) * s0 + (i % L) * s1;
    float* dr = DR + i * C;
    const float mean = stats[2 * i], rstd = stats[2 * i + 1];
    Vec s1v{}, s2v{};
    float s1s = 0.0f, s2s = 0.0f;
    std::int64_t j = 0;
    for (; j < C8; j += kW) {
      Vec rv, dyv, wv, dwv, dbv;
      load(rv, r + j);
      load(dyv, dy + j);
      load(wv, W + j);
      load(dwv, DW + j);
      load(dbv, DB + j);
      const Vec xh = (rv - mean) * rstd, g = dyv * wv;
      s1v += g;
      s2v += g * xh;
      store(DW + j, dwv + dyv * xh);
      store(DB + j, dbv + dyv);
    }
    for (; j < C; ++j) {
      const float xh = (r[j] - mean) * rstd, g = dy[j] * W[j];
      s1s += g;
      s2s += g * xh;
      DW[j] += dy[j] * xh;
      DB[j] += dy[j];
    }
    const float m1 = (hsum(s1v) + s1s) * inv_c, m2 = (hsum(s2v) + s2s) * inv_c;
    for (j = 0; j < C8; j += kW) {
      Vec rv, dyv, wv;
      load(rv, r + j);
      load(dyv, dy + j);
      load(wv, W + j);
      const Vec xh = (rv - mean) * rstd;
      store(dr + j, (dyv * wv - m1 - xh * m2) * rstd);
    }
    for (; j < C; ++j) dr[j] = (dy[j] * W[j] - m1 - (r[j] - mean) * rstd * m2) * rstd;
  }
}

CAERL_CAE_CLONES
void residual_norm_forward_best(const float* X, const float* A, const float* W, const float* Bi, float* R, float* Y,
                                float* stats, std::int64_t N, std::int64_t C, float eps) {
  residual_norm_forward_impl(X, A, W, Bi, R, Y, stats, N, C, eps);
}
void residual_norm_forward_baseline(const float* X, const float* A, const float* W, const float* Bi, float* R, float* Y,
                                    float* stats, std::int64_t N, std::int64_t C, float eps) {
  residual_norm_forward_impl(X, A, W, Bi, R, Y, stats, N, C, eps);
}
CAERL_CAE_CLONES
void residual_norm_backward_best(const float* R, const float* stats, const float* W, const float* DY, std::int64_t s0,
                                 std::int64_t s1, std::int64_t L, float* DR, float* DW, float* DB, std::int64_t N,
                                 std::int64_t C) {
  residual_norm_backward_impl(R, stats, W, DY, s0, s1, L, DR, DW, DB, N, C);
}
void residual_norm_backward_baseline(const float* R, const float* stats, const float* W, const float* DY,
                                     std::int64_t s0, std::int64_t s1, std::int64_t L, float* DR, float* DW, float* DB,
                                     std::int64_t N, std::int64_t C) {
  residual_norm_backward_impl(R, stats, W, DY, s0, s1, L, DR, DW, DB, N, C);
}

// every entry point twice: the clones for x86-64-v4, v3 and the baseline, picked at load time
// (*_best, *_dh8, *_any), and the baseline build alone (*_baseline), which tests force on
std::atomic<bool> g_baseline_only{false};
bool baseline_only() { return g_baseline_only.load(std::memory_order_relaxed); }

}  // namespace

void residual_norm_forward(const float* X, const float* A, const float* W, const float* Bi, float* R, float* Y,
                           float* stats, std::int64_t N, std::int64_t C, float eps) {
  (baseline_only() ? residual_norm_forward_baseline : residual_norm_forward_best)(X, A, W, Bi, R, Y, stats, N, C, eps);
}

void residual_norm_backward(const float* R, const float* stats, const float* W, const float* DY, std::int64_t s0,
                            std::int64_t s1, std::int64_t L, float* DR, float* DW, float* DB, std::int64_t N,
                            std::int64_t C) {
  (baseline_only() ? residual_norm_backward_baseline : residual_norm_backward_best)(R, stats, W, DY, s0, s1, L, DR, DW,
                                                                                    DB, N, C);
}

void attention_forward(const float* qkv, const float* mask, float* o, float* p, std::int64_t B, std::int64_t L,
                       std::int64_t C, std::int64_t H) {
  const bool dh8 = C / H == kW;
  if (baseline_only()) {
    (dh8 ? attention_forward_dh8_baseline : attention_forward_any_baseline)(qkv, mask, o, p, B, L, C, H);
  } else {
    (dh8 ? attention_forward_dh8 : attention_forward_any)(qkv, mask, o, p, B, L, C, H);
  }
}

void attention_backward(const float* qkv, const float* p, const float* g, float* d, std::int64_t B, std::int64_t L,
                        std::int64_t C, std::int64_t H) {
  const bool dh8 = C / H == kW;
  if (baseline_only()) {
    (dh8 ? attention_backward_dh8_baseline : attention_backward_any_baseline)(qkv, p, g, d, B, L, C, H);
  } else {
    (dh8 ? attention_backward_dh8 : attention_backward_any)(qkv, p, g, d, B, L, C, H);
  }
}

void attention_forward_lanes(const float* qkv, const float* mask, float* o, float* p, std::int64_t B, std::int64_t L,
                             std::int64_t C, std::int64_t H) {
  (baseline_only() ? attention_forward_lanes_baseline : attention_forward_lanes_best)(qkv, mask, o, p, B, L, C, H);
}

void attention_backward_lanes(const float* qkv, const float* p, const float* g, float* d, std::int64_t B,
                              std::int64_t L, std::int64_t C, std::int64_t H) {
  (baseline_only() ? attention_backward_lanes_baseline : attention_backward_lanes_best)(qkv, p, g, d, B, L, C, H);
}

void force_baseline_attention_kernels(bool on) { g_baseline_only.store(on, std::memory_order_relaxed); }

}  // namespace caerl::nets::kernels
