// The gate math of one LSTM step for LSTM-TD3's history LSTM (nets/lstm_td3.cpp wraps it in an
// autograd function), forward and backward, on raw float pointers (no torch). 16 floats at a time
// (GCC vector extensions), compiled for AVX-512, AVX2 and the x86-64 baseline and picked at load
// time (target_clones). RMF's GRU and LSTM have kernels of their own (kernels/rnn_gates.h): another
// layout, kept apart so that each algorithm's results stay as they are.
#pragma once

#include <cstdint>

namespace caerl::nets::kernels {

// One LSTM step of one network for all rows. z [B, 4H]: z_t without b_hh in, the activated
// gates out; bias = b_hh [4H]; c_prev, h_prev [B, H] (null at t = 0: zero); c, tc, h [B, H].
// mask: the rows' mask values at this step, mask[b * mask_stride], or null (all rows step). A row
// with mask 0 keeps its state (c = c_prev, h = h_prev) and leaves z and tc as they are (the
// backward pass does not read them).
void lstm_step_forward(float* z, const float* bias, const float* c_prev, const float* h_prev, float* c, float* tc,
                       float* h, const float* mask, std::int64_t mask_stride, std::int64_t B, std::int64_t H);

// The backward of lstm_step_forward. gates [B, 4H] (activated), tc, c_prev (null at t = 0),
// dh = dL/dh_t, dc = dL/dc_t from later steps (null: zero) [B, H] -> dz [B, 4H] = dL/dz_t and,
// unless t = 0 (dc_prev null), dc_prev = dL/dc_{t-1} and dh_base = dy_prev (null: zero) plus
// what reaches h_{t-1} directly (rows with mask 0); the caller adds dz W_hh to dh_base.
void lstm_step_backward(const float* gates, const float* tc, const float* c_prev, const float* dh, const float* dc,
                        const float* dy_prev, const float* mask, std::int64_t mask_stride, float* dz, float* dc_prev,
                        float* dh_base, std::int64_t B, std::int64_t H);

// tests: on, every call runs the x86-64 baseline build of the kernels (what machines without AVX2
// run); off, the fastest the CPU has (the default)
void force_baseline_lstm_gates(bool on);

}  // namespace caerl::nets::kernels
