// The fused GRU and LSTM gate kernels of RMF (kernels/rnn_gates.h).
#include "nets/kernels/rnn_gates.h"

#include <atomic>
#include <cmath>
#include <cstdint>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace caerl::nets::kernels {

namespace {

std::atomic<bool> g_scalar_only{false};

// Row-major blocks over the batch: gates of row b at b * G * H. A scalar version and an AVX2/FMA
// version (8 lanes; a Cephes-style expf polynomial, within 2 ulp; sigmoid and tanh from it, within
// 2e-7 absolute) chosen at run time, so the build stays portable; the columns past the last
// multiple of 8 take the scalar path.

inline float sigmoid1(float x) { return 1.0f / (1.0f + std::exp(-x)); }

inline void gru_fwd_scalar(const GruFwd& a, std::int64_t b, std::int64_t H, std::int64_t j0) {
  const float *x = a.gi + b * 3 * H, *g = a.gh + b * 3 * H, *hp = a.hprev + b * H, *bh = a.bhh;
  float *r = a.rz + b * 2 * H, *z = r + H, *n = a.n + b * H, *gn = a.ghn + b * H, *h = a.h + b * H;
  for (std::int64_t j = j0; j < H; ++j) {
    r[j] = sigmoid1(x[j] + g[j] + bh[j]);
    z[j] = sigmoid1(x[H + j] + g[H + j] + bh[H + j]);
    gn[j] = g[2 * H + j] + bh[2 * H + j];
    n[j] = std::tanh(x[2 * H + j] + r[j] * gn[j]);
    h[j] = n[j] + z[j] * (hp[j] - n[j]);
  }
}

inline void gru_bwd_scalar(const GruBwd& a, std::int64_t b, std::int64_t H, std::int64_t j0) {
  const float *r = a.rz + b * 2 * H, *z = r + H, *n = a.n + b * H, *gn = a.ghn + b * H;
  const float *hp = a.hprev + b * H, *up = a.up + b * H;
  const float* carry = a.carry + b * H;
  float *dir = a.direct + b * H, *gh = a.dgh + b * 3 * H, *gx = a.dgi + b * 3 * H;
  for (std::int64_t j = j0; j < H; ++j) {
    const float g = carry[j] + dir[j] + up[j];
    const float dnpre = g * (1.0f - z[j]) * (1.0f - n[j] * n[j]);
    const float dz = g * (hp[j] - n[j]) * z[j] * (1.0f - z[j]);
    const float dr = dnpre * gn[j] * r[j] * (1.0f - r[j]);
    gh[j] = gx[j] = dr;
    gh[H + j] = gx[H + j] = dz;
    gh[2 * H + j] = dnpre * r[j];
    gx[2 * H + j] = dnpre;
    dir[j] = g * z[j];
  }
}

inline void lstm_fwd_scalar(const LstmFwd& a, std::int64_t b, std::int64_t H, std::int64_t j0) {
  float *i = a.gates + b * 4 * H, *f = i + H, *g = i + 2 * H, *o = i + 3 * H;
  const float* cp = a.cprev + b * H;
  float *c = a.c + b * H, *tc = a.tc + b * H, *h = a.h + b * H;
  for (std::int64_t j = j0; j < H; ++j) {
    i[j] = sigmoid1(i[j]);
    f[j] = sigmoid1(f[j]);
    g[j] = std::tanh(g[j]);
    o[j] = sigmoid1(o[j]);
    c[j] = f[j] * cp[j] + i[j] * g[j];
    tc[j] = std::tanh(c[j]);
    h[j] = o[j] * tc[j];
  }
}

inline void lstm_bwd_scalar(const LstmBwd& a, std::int64_t b, std::int64_t H, std::int64_t j0) {
  const float *i = a.gates + b * 4 * H, *f = i + H, *g = i + 2 * H, *o = i + 3 * H;
  const float *tc = a.tc + b * H, *cp = a.cprev + b * H, *up = a.up + b * H;
  float *carry = a.carry + b * H, *dc = a.dc + b * H, *d = a.dg + b * 4 * H;
  for (std::int64_t j = j0; j < H; ++j) {
    const float gh = carry[j] + up[j];
    const float dcv = dc[j] + gh * o[j] * (1.0f - tc[j] * tc[j]);
    d[j] = dcv * g[j] * i[j] * (1.0f - i[j]);
    d[H + j] = dcv * cp[j] * f[j] * (1.0f - f[j]);
    d[2 * H + j] = dcv * i[j] * (1.0f - g[j] * g[j]);
    d[3 * H + j] = gh * tc[j] * o[j] * (1.0f - o[j]);
    dc[j] = dcv * f[j];
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define CAERL_RMF_AVX2 1
#define CAERL_AVX2 __attribute__((target("avx2,fma")))

CAERL_AVX2 inline __m256 set1(float v) { return _mm256_set1_ps(v); }

// e^x for |x| <= 87.3 (clamped): Cephes' expf as in simd.h (n = round(x / ln 2), r = x - n ln 2 in
// two parts, 1 + r + r^2 P(r) with P of degree 5, times 2^n), in AVX2 intrinsics: n from a
// rounded product and 1 + r added before the last FMA, so its last bits differ from simd.h's
CAERL_AVX2 inline __m256 exp8(__m256 x) {
  x = _mm256_min_ps(_mm256_max_ps(x, set1(-87.3f)), set1(87.3f));
  const __m256 fx =
      _mm256_round_ps(_mm256_mul_ps(x, set1(1.44269504088896341f)), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  x = _mm256_fnmadd_ps(fx, set1(0.693359375f), x);
  x = _mm256_fnmadd_ps(fx, set1(-2.12194440e-4f), x);
  __m256 p = set1(1.9875691500e-4f);
  p = _mm256_fmadd_ps(p, x, set1(1.3981999507e-3f));
  p = _mm256_fmadd_ps(p, x, set1(8.3334519073e-3f));
  p = _mm256_fmadd_ps(p, x, set1(4.1665795894e-2f));
  p = _mm256_fmadd_ps(p, x, set1(1.6666665459e-1f));
  p = _mm256_fmadd_ps(p, x, set1(5.0000001201e-1f));
  const __m256 y = _mm256_fmadd_ps(p, _mm256_mul_ps(x, x), _mm256_add_ps(x, set1(1.0f)));
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(fx), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(y, _mm256_castsi256_ps(e));
}
CAERL_AVX2 inline __m256 sigmoid8(__m256 x) {
  return _mm256_div_ps(set1(1.0f), _mm256_add_ps(set1(1.0f), exp8(_mm256_sub_ps(_mm256_setzero_ps(), x))));
}
// tanh x = 1 - 2 / (e^{2x} + 1)
CAERL_AVX2 inline __m256 tanh8(__m256 x) {
  const __m256 e = exp8(_mm256_add_ps(x, x));
  return _mm256_sub_ps(set1(1.0f), _mm256_div_ps(set1(2.0f), _mm256_add_ps(e, set1(1.0f))));
}
CAERL_AVX2 inline __m256 ld(const float* p) { return _mm256_loadu_ps(p); }
CAERL_AVX2 inline void st(float* p, __m256 v) { _mm256_storeu_ps(p, v); }
// x (1 - x)
CAERL_AVX2 inline __m256 dsig(__m256 x) { return _mm256_mul_ps(x, _mm256_sub_ps(set1(1.0f), x)); }
// 1 - x^2
CAERL_AVX2 inline __m256 dtanh(__m256 x) { return _mm256_fnmadd_ps(x, x, set1(1.0f)); }

CAERL_AVX2 void gru_fwd_avx2(const GruFwd& a, std::int64_t B, std::int64_t H) {
  const std::int64_t H8 = H / 8 * 8;
  for (std::int64_t b = 0; b < B; ++b) {
    const float *x = a.gi + b * 3 * H, *g = a.gh + b * 3 * H, *hp = a.hprev + b * H, *bh = a.bhh;
    float *r = a.rz + b * 2 * H, *z = r + H, *n = a.n + b * H, *gn = a.ghn + b * H, *h = a.h + b * H;
    for (std::int64_t j = 0; j < H8; j += 8) {
      const __m256 rv = sigmoid8(_mm256_add_ps(_mm256_add_ps(ld(x + j), ld(g + j)), ld(bh + j)));
      const __m256 zv = sigmoid8(_mm256_add_ps(_mm256_add_ps(ld(x + H + j), ld(g + H + j)), ld(bh + H + j)));
      const __m256 gnv = _mm256_add_ps(ld(g + 2 * H + j), ld(bh + 2 * H + j));
      const __m256 nv = tanh8(_mm256_fmadd_ps(rv, gnv, ld(x + 2 * H + j)));
      st(r + j, rv);
      st(z + j, zv);
      st(gn + j, gnv);
      st(n + j, nv);
      st(h + j, _mm256_fmadd_ps(zv, _mm256_sub_ps(ld(hp + j), nv), nv));
    }
    gru_fwd_scalar(a, b, H, H8);
  }
}

CAERL_AVX2 void gru_bwd_avx2(const GruBwd& a, std::int64_t B, std::int64_t H) {
  const std::int64_t H8 = H / 8 * 8;
  for (std::int64_t b = 0; b < B; ++b) {
    const float *r = a.rz + b * 2 * H, *z = r + H, *n = a.n + b * H, *gn = a.ghn + b * H;
    const float *hp = a.hprev + b * H, *up = a.up + b * H;
    const float* carry = a.carry + b * H;
    float *dir = a.direct + b * H, *gh = a.dgh + b * 3 * H, *gx = a.dgi + b * 3 * H;
    for (std::int64_t j = 0; j < H8; j += 8) {
      const __m256 g = _mm256_add_ps(_mm256_add_ps(ld(carry + j), ld(dir + j)), ld(up + j));
      const __m256 rv = ld(r + j), zv = ld(z + j), nv = ld(n + j);
      const __m256 dnpre = _mm256_mul_ps(_mm256_mul_ps(g, _mm256_sub_ps(set1(1.0f), zv)), dtanh(nv));
      const __m256 dz = _mm256_mul_ps(_mm256_mul_ps(g, _mm256_sub_ps(ld(hp + j), nv)), dsig(zv));
      const __m256 dr = _mm256_mul_ps(_mm256_mul_ps(dnpre, ld(gn + j)), dsig(rv));
      st(gh + j, dr);
      st(gx + j, dr);
      st(gh + H + j, dz);
      st(gx + H + j, dz);
      st(gh + 2 * H + j, _mm256_mul_ps(dnpre, rv));
      st(gx + 2 * H + j, dnpre);
      st(dir + j, _mm256_mul_ps(g, zv));
    }
    gru_bwd_scalar(a, b, H, H8);
  }
}

CAERL_AVX2 void lstm_fwd_avx2(const LstmFwd& a, std::int64_t B, std::int64_t H) {
  const std::int64_t H8 = H / 8 * 8;
  for (std::int64_t b = 0; b < B; ++b) {
    float *i = a.gates + b * 4 * H, *f = i + H, *g = i + 2 * H, *o = i + 3 * H;
    const float* cp = a.cprev + b * H;
    float *c = a.c + b * H, *tc = a.tc + b * H, *h = a.h + b * H;
    for (std::int64_t j = 0; j < H8; j += 8) {
      const __m256 iv = sigmoid8(ld(i + j)), fv = sigmoid8(ld(f + j)), gv = tanh8(ld(g + j));
      const __m256 ov = sigmoid8(ld(o + j));
      const __m256 cv = _mm256_fmadd_ps(fv, ld(cp + j), _mm256_mul_ps(iv, gv));
      const __m256 tv = tanh8(cv);
      st(i + j, iv);
      st(f + j, fv);
      st(g + j, gv);
      st(o + j, ov);
      st(c + j, cv);
      st(tc + j, tv);
      st(h + j, _mm256_mul_ps(ov, tv));
    }
    lstm_fwd_scalar(a, b, H, H8);
  }
}

CAERL_AVX2 void lstm_bwd_avx2(const LstmBwd& a, std::int64_t B, std::int64_t H) {
  const std::int64_t H8 = H / 8 * 8;
  for (std::int64_t b = 0; b < B; ++b) {
    const float *i = a.gates + b * 4 * H, *f = i + H, *g = i + 2 * H, *o = i + 3 * H;
    const float *tc = a.tc + b * H, *cp = a.cprev + b * H, *up = a.up + b * H;
    float *carry = a.carry + b * H, *dc = a.dc + b * H, *d = a.dg + b * 4 * H;
    for (std::int64_t j = 0; j < H8; j += 8) {
      const __m256 gh = _mm256_add_ps(ld(carry + j), ld(up + j));
      const __m256 iv = ld(i + j), fv = ld(f + j), gv = ld(g + j), ov = ld(o + j), tv = ld(tc + j);
      const __m256 dcv = _mm256_fmadd_ps(_mm256_mul_ps(gh, ov), dtanh(tv), ld(dc + j));
      st(d + j, _mm256_mul_ps(_mm256_mul_ps(dcv, gv), dsig(iv)));
      st(d + H + j, _mm256_mul_ps(_mm256_mul_ps(dcv, ld(cp + j)), dsig(fv)));
      st(d + 2 * H + j, _mm256_mul_ps(_mm256_mul_ps(dcv, iv), dtanh(gv)));
      st(d + 3 * H + j, _mm256_mul_ps(_mm256_mul_ps(gh, tv), dsig(ov)));
      st(dc + j, _mm256_mul_ps(dcv, fv));
    }
    lstm_bwd_scalar(a, b, H, H8);
  }
}

bool have_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
bool use_avx2() { return have_avx2() && !g_scalar_only.load(std::memory_order_relaxed); }
#endif

}  // namespace

void force_scalar_rnn_gates(bool on) { g_scalar_only.store(on); }

void gru_fwd(const GruFwd& a, std::int64_t B, std::int64_t H) {
#ifdef CAERL_RMF_AVX2
  if (use_avx2()) return gru_fwd_avx2(a, B, H);
#endif
  for (std::int64_t b = 0; b < B; ++b) gru_fwd_scalar(a, b, H, 0);
}
void gru_bwd(const GruBwd& a, std::int64_t B, std::int64_t H) {
#ifdef CAERL_RMF_AVX2
  if (use_avx2()) return gru_bwd_avx2(a, B, H);
#endif
  for (std::int64_t b = 0; b < B; ++b) gru_bwd_scalar(a, b, H, 0);
}
void lstm_fwd(const LstmFwd& a, std::int64_t B, std::int64_t H) {
#ifdef CAERL_RMF_AVX2
  if (use_avx2()) return lstm_fwd_avx2(a, B, H);
#endif
  for (std::int64_t b = 0; b < B; ++b) lstm_fwd_scalar(a, b, H, 0);
}
void lstm_bwd(const LstmBwd& a, std::int64_t B, std::int64_t H) {
#ifdef CAERL_RMF_AVX2
  if (use_avx2()) return lstm_bwd_avx2(a, B, H);
#endif
  for (std::int64_t b = 0; b < B; ++b) lstm_bwd_scalar(a, b, H, 0);
}

}  // namespace caerl::nets::kernels
