// The fused gate math of one time step of a GRU and an LSTM (PyTorch's gate order and formulas),
// forward and backward, for RMF's recurrent encoders (nets/rmf.cpp wraps them in autograd
// functions). Torch-free: raw float pointers, row-major [B, G * H] blocks. A scalar version and an
// AVX2/FMA version (8 lanes; Cephes' expf polynomial, within 2 ulp; sigmoid and tanh from it,
// within 2e-7 absolute) chosen at run time; the columns past the last multiple of 8 take the
// scalar path. (LSTM-TD3's LSTM has kernels of its own, kernels/lstm_gates.h: another layout and
// vector width, kept apart so that each algorithm's results stay as they are.)
#pragma once

#include <cstdint>

namespace caerl::nets::kernels {

struct GruFwd {             // one step of the GRU
  const float* gi;          // [B, 3H]  x W_ih^T + b_ih
  const float* gh;          // [B, 3H]  h W_hh^T
  const float* bhh;         // [3H]     b_hh
  const float* hprev;       // [B, H]
  float *rz, *n, *ghn, *h;  // [B, 2H] r and z, [B, H] n, (W_hn h + b_hn), h'
};
struct GruBwd {
  const float *rz, *n, *ghn, *hprev;  // saved by the forward step
  const float* up;                    // [B, H] dL/dh_t from the outputs
  const float* carry;                 // [B, H] dgh_{t+1} W_hh: dL/dh_t through the gates of t+1
  float* direct;                      // [B, H] in: g_{t+1} z_{t+1} (dL/dh_t through h_{t+1});
                                      //        out: g_t z_t
  float *dgh, *dgi;                   // [B, 3H] (out)
};
struct LstmFwd {
  float* gates;        // [B, 4H] pre-activations in, activations i, f, g, o out
  const float* cprev;  // [B, H]
  float *c, *tc, *h;   // [B, H]
};
struct LstmBwd {
  const float *gates, *cprev, *tc, *up;
  float* carry;  // [B, H] dL/dh_t through h_{t+1} (in)
  float* dc;     // [B, H] dL/dc_t (in), dL/dc_{t-1} (out)
  float* dg;     // [B, 4H] (out)
};

void gru_fwd(const GruFwd& a, std::int64_t B, std::int64_t H);
void gru_bwd(const GruBwd& a, std::int64_t B, std::int64_t H);
void lstm_fwd(const LstmFwd& a, std::int64_t B, std::int64_t H);
void lstm_bwd(const LstmBwd& a, std::int64_t B, std::int64_t H);

// tests: on, every call takes the scalar path (the one machines without AVX2 run); off, the
// fastest the CPU has (the default)
void force_scalar_rnn_gates(bool on);

}  // namespace caerl::nets::kernels
