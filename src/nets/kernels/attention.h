// The hand-written CPU kernels of the CAE encoder's attention block, on raw float pointers (no
// torch; nets/cae.cpp wraps them in autograd functions and splits the batch over threads). Each
// call is single-threaded with a fixed summation order and each sample's arithmetic is independent
// of the others: bit-identical from run to run and whatever the split. attention.cpp says how they are
// vectorised.
#pragma once

#include <cstdint>

namespace caerl::nets::kernels {

// Multi-head scaled dot-product attention, per head h (channels h*dh .. h*dh+dh-1, dh = C / H):
//   o_i = sum_j p_ij v_j,  p_i = softmax_j(q_i . k_j / sqrt(dh) + m_j)
// qkv [B, L, 3C] (q, k, v side by side), mask [B, L] additive (0 or -1e9) or null,
// -> o [B, L, C] and, when p is not null, the weights p [B, H, L, L] (the backward needs them).
void attention_forward(const float* qkv, const float* mask, float* o, float* p, std::int64_t B, std::int64_t L,
                       std::int64_t C, std::int64_t H);

// its backward: from qkv, p and g = dL/do [B, L, C] -> d = dL/dqkv [B, L, 3C] (every element
// written)
void attention_backward(const float* qkv, const float* p, const float* g, float* d, std::int64_t B, std::int64_t L,
                        std::int64_t C, std::int64_t H);

// The same two kernels with the batch in the vector lanes, kLaneTile samples at a time: bit for bit
// what attention_forward and attention_backward compute for each sample (attention.cpp says why),
// about twice as fast at the CAE encoder's sizes. Their attention weights are lane-major,
// p [ceil(B / kLaneTile)][H][L][L][kLaneTile] (lanes past B hold what zero inputs give), which only
// attention_backward_lanes reads.
constexpr std::int64_t kLaneTile = 16;
void attention_forward_lanes(const float* qkv, const float* mask, float* o, float* p, std::int64_t B, std::int64_t L,
                             std::int64_t C, std::int64_t H);
void attention_backward_lanes(const float* qkv, const float* p, const float* g, float* d, std::int64_t B,
                              std::int64_t L, std::int64_t C, std::int64_t H);

// y = LayerNorm(x + a) over rows of C floats, N rows: r = x + a (kept for the backward), per row
// mean and biased variance, y = (r - mean) rstd w + b with rstd = 1 / sqrt(var + eps);
// stats [N, 2] = (mean, rstd)
void residual_norm_forward(const float* X, const float* A, const float* W, const float* Bi, float* R, float* Y,
                           float* stats, std::int64_t N, std::int64_t C, float eps);

// its backward, from dy: row b * L + l read at DY + b * s0 + l * s1 (strided: the mean pooling's
// gradient is an expanded row) -> DR = dL/dr [N, C] (the same for x and a), DW, DB [C]
void residual_norm_backward(const float* R, const float* stats, const float* W, const float* DY, std::int64_t s0,
                            std::int64_t s1, std::int64_t L, float* DR, float* DW, float* DB, std::int64_t N,
                            std::int64_t C);

// tests: on, every call runs the x86-64 baseline build of these kernels (what machines without AVX2
// run); off, the fastest the CPU has (the default)
void force_baseline_attention_kernels(bool on);

}  // namespace caerl::nets::kernels
