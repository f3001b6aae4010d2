#include "nets/lstm_td3.h"

#include <ATen/ops/addmm.h>
#include <ATen/ops/arange.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/empty.h>
#include <ATen/ops/gather.h>
#include <ATen/ops/mm.h>
#include <ATen/ops/relu.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/zeros.h>
#include <torch/autograd.h>
#include <torch/csrc/autograd/custom_function.h>

#include <cmath>
#include <cstring>
#include <string>
#include <tuple>

#include "core/error.h"

namespace caerl::nets {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// ---- the per-step gate math: plain loops over [B, H], 16 floats at a time (GCC vector
// extensions), compiled for AVX-512, AVX2 and the x86-64 baseline and picked at load time
// (target_clones); no ISA-specific code. Vectors go by reference (no vector ABI involved).

#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#define CAERL_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define CAERL_SIMD_CLONES
#endif

constexpr std::int64_t kLanes = 16;
typedef float Vec __attribute__((vector_size(kLanes * sizeof(float))));
typedef std::int32_t IVec __attribute__((vector_size(kLanes * sizeof(std::int32_t))));

inline void load(Vec& v, const float* p) { std::memcpy(&v, p, sizeof v); }
inline void store(float* p, const Vec& v) { std::memcpy(p, &v, sizeof v); }
// the first n < kLanes lanes (the rest zero)
inline void load_part(Vec& v, const float* p, std::int64_t n) {
  v = Vec{};
  std::memcpy(&v, p, static_cast<std::size_t>(n) * sizeof(float));
}
inline void store_part(float* p, const Vec& v, std::int64_t n) {
  std::memcpy(p, &v, static_cast<std::size_t>(n) * sizeof(float));
}

// x <- exp(x): Cephes' expf (range reduction by ln 2, degree-6 polynomial; ~1 ulp), inputs
// clamped to [-87, 88] so that 2^n stays a normal float
inline void exp_inplace(Vec& x) {
  x = x < -87.0f ? Vec{} - 87.0f : x;
  x = x > 88.0f ? Vec{} + 88.0f : x;
  // n = round(x / ln 2) by adding and removing 1.5 * 2^23
  const Vec n = (x * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
  x = x - n * 0.693359375f;
  x = x - n * -2.12194440e-4f;
  const Vec x2 = x * x;
  Vec y = Vec{} + 1.9875691500e-4f;
  y = y * x + 1.3981999507e-3f;
  y = y * x + 8.3334519073e-3f;
  y = y * x + 4.1665795894e-2f;
  y = y * x + 1.6666665459e-1f;
  y = y * x + 5.0000001201e-1f;
  y = y * x2 + x + 1.0f;
  const IVec bits = (__builtin_convertvector(n, IVec) + 127) << 23;  // 2^n
  Vec scale;
  std::memcpy(&scale, &bits, sizeof scale);
  x = y * scale;
}
inline void sigmoid_inplace(Vec& x) {  // 1 / (1 + exp(-x))
  x = -x;
  exp_inplace(x);
  x = 1.0f / (1.0f + x);
}
inline void tanh_inplace(Vec& x) {  // 2 / (1 + exp(-2x)) - 1
  x = -2.0f * x;
  exp_inplace(x);
  x = 2.0f / (1.0f + x) - 1.0f;
}

// one block of the forward step: gates in (pre-activation) and out (activated), c_{t-1} ->
// c~, tanh(c~), h~
inline void forward_block(Vec& i, Vec& f, Vec& g, Vec& o, const Vec& c_prev, Vec& c, Vec& tc,
                          Vec& h) {
  sigmoid_inplace(i);
  sigmoid_inplace(f);
  tanh_inplace(g);
  sigmoid_inplace(o);
  c = f * c_prev + i * g;
  tc = c;
  tanh_inplace(tc);
  h = o * tc;
}

// one LSTM step for all rows. z [B, 4H]: z_t in, the activated gates out; c_prev, h_prev,
// c, h, tc [B, H]; mask [B] or null (all rows step). A row with mask 0 keeps its state
// (c = c_prev, h = h_prev) and leaves z and tc as they are (the backward pass ignores them).
CAERL_SIMD_CLONES
void lstm_step_forward(float* __restrict z, const float* __restrict c_prev,
                       const float* __restrict h_prev, float* __restrict c, float* __restrict h,
                       float* __restrict tc, const float* __restrict mask, std::int64_t B,
                       std::int64_t H) {
  for (std::int64_t b = 0; b < B; ++b) {
    float* zb = z + b * 4 * H;
    const float* cpb = c_prev + b * H;
    float *cb = c + b * H, *hb = h + b * H, *tb = tc + b * H;
    if (mask != nullptr && !(mask[b] > 0.5f)) {
      std::memcpy(cb, cpb, static_cast<std::size_t>(H) * sizeof(float));
      std::memcpy(hb, h_prev + b * H, static_cast<std::size_t>(H) * sizeof(float));
      continue;
    }
    std::int64_t j = 0;
    Vec i, f, g, o, cp, cn, t, hn;
    for (; j + kLanes <= H; j += kLanes) {
      load(i, zb + j);
      load(f, zb + H + j);
      load(g, zb + 2 * H + j);
      load(o, zb + 3 * H + j);
      load(cp, cpb + j);
      forward_block(i, f, g, o, cp, cn, t, hn);
      store(zb + j, i);
      store(zb + H + j, f);
      store(zb + 2 * H + j, g);
      store(zb + 3 * H + j, o);
      store(cb + j, cn);
      store(tb + j, t);
      store(hb + j, hn);
    }
    if (j < H) {
      const std::int64_t n = H - j;
      load_part(i, zb + j, n);
      load_part(f, zb + H + j, n);
      load_part(g, zb + 2 * H + j, n);
      load_part(o, zb + 3 * H + j, n);
      load_part(cp, cpb + j, n);
      forward_block(i, f, g, o, cp, cn, t, hn);
      store_part(zb + j, i, n);
      store_part(zb + H + j, f, n);
      store_part(zb + 2 * H + j, g, n);
      store_part(zb + 3 * H + j, o, n);
      store_part(cb + j, cn, n);
      store_part(tb + j, t, n);
      store_part(hb + j, hn, n);
    }
  }
}

// one block of the backward step: from the activated gates, tanh(c~), c_{t-1} and the
// gradients of h_t, c_t to those of the pre-activation gates and of c_{t-1}
inline void backward_block(const Vec& i, const Vec& f, const Vec& g, const Vec& o,
                           const Vec& tc, const Vec& c_prev, const Vec& dh, const Vec& dc,
                           Vec& dzi, Vec& dzf, Vec& dzg, Vec& dzo, Vec& dc_prev) {
  dzo = dh * tc * o * (1.0f - o);                  // h~ = o tanh(c~)
  const Vec dcs = dc + dh * o * (1.0f - tc * tc);  // dL/dc~
  dzi = dcs * g * i * (1.0f - i);                  // c~ = f c_{t-1} + i g
  dzf = dcs * c_prev * f * (1.0f - f);
  dzg = dcs * i * (1.0f - g * g);
  dc_prev = dcs * f;
}

// the backward of lstm_step_forward for all rows. gates [B, 4H] (activated), tc, c_prev,
// dh (dL/dh_t), dc (dL/dc_t from later steps) [B, H] -> dz [B, 4H] (dL/dz_t); and, unless
// dc_prev is null (t = 0), dc_prev = dL/dc_{t-1} and dh_base = dy_prev + what passes through
// h_{t-1} directly (masked rows), to which the caller adds dz W_hh
CAERL_SIMD_CLONES
void lstm_step_backward(const float* __restrict gates, const float* __restrict tc,
                        const float* __restrict c_prev, const float* __restrict dh,
                        const float* __restrict dc, const float* __restrict dy_prev,
                        const float* __restrict mask, float* __restrict dz,
                        float* __restrict dc_prev, float* __restrict dh_base, std::int64_t B,
                        std::int64_t H) {
  const auto row = static_cast<std::size_t>(H) * sizeof(float);
  for (std::int64_t b = 0; b < B; ++b) {
    const float* gb = gates + b * 4 * H;
    float* dzb = dz + b * 4 * H;
    const float *tb = tc + b * H, *cpb = c_prev + b * H, *dhb = dh + b * H, *dcb = dc + b * H;
    if (mask != nullptr && !(mask[b] > 0.5f)) {
      std::memset(dzb, 0, 4 * row);
      if (dc_prev != nullptr) {
        std::memcpy(dc_prev + b * H, dcb, row);
        for (std::int64_t j = 0; j < H; ++j) dh_base[b * H + j] = dy_prev[b * H + j] + dhb[j];
      }
      continue;
    }
    if (dc_prev != nullptr) std::memcpy(dh_base + b * H, dy_prev + b * H, row);
    float* dcpb = dc_prev != nullptr ? dc_prev + b * H : nullptr;
    std::int64_t j = 0;
    Vec i, f, g, o, t, cp, dhv, dcv, dzi, dzf, dzg, dzo, dcp;
    for (; j + kLanes <= H; j += kLanes) {
      load(i, gb + j);
      load(f, gb + H + j);
      load(g, gb + 2 * H + j);
      load(o, gb + 3 * H + j);
      load(t, tb + j);
      load(cp, cpb + j);
      load(dhv, dhb + j);
      load(dcv, dcb + j);
      backward_block(i, f, g, o, t, cp, dhv, dcv, dzi, dzf, dzg, dzo, dcp);
      store(dzb + j, dzi);
      store(dzb + H + j, dzf);
      store(dzb + 2 * H + j, dzg);
      store(dzb + 3 * H + j, dzo);
      if (dcpb != nullptr) store(dcpb + j, dcp);
    }
    if (j < H) {
      const std::int64_t n = H - j;
      load_part(i, gb + j, n);
      load_part(f, gb + H + j, n);
      load_part(g, gb + 2 * H + j, n);
      load_part(o, gb + 3 * H + j, n);
      load_part(t, tb + j, n);
      load_part(cp, cpb + j, n);
      load_part(dhv, dhb + j, n);
      load_part(dcv, dcb + j, n);
      backward_block(i, f, g, o, t, cp, dhv, dcv, dzi, dzf, dzg, dzo, dcp);
      store_part(dzb + j, dzi, n);
      store_part(dzb + H + j, dzf, n);
      store_part(dzb + 2 * H + j, dzg, n);
      store_part(dzb + 3 * H + j, dzo, n);
      if (dcpb != nullptr) store_part(dcpb + j, dcp, n);
    }
  }
}

// per step: the mask row, or null when every row takes the step
std::vector<const float*> step_masks(const torch::Tensor& mask) {
  const std::int64_t T = mask.size(0), B = mask.size(1);
  const float* m = mask.data_ptr<float>();
  std::vector<const float*> out(static_cast<std::size_t>(T), nullptr);
  for (std::int64_t t = 0; t < T; ++t) {
    for (std::int64_t b = 0; b < B; ++b) {
      if (!(m[t * B + b] > 0.5f)) {
        out[static_cast<std::size_t>(t)] = m + t * B;
        break;
      }
    }
  }
  return out;
}

// One masked LSTM layer as one autograd node.
//   forward  z_t = W_ih x_t + b_ih + b_hh + W_hh h_{t-1}  (the W_ih x part for all t at once)
//            i, f, o = sigmoid(z_i, z_f, z_o), g = tanh(z_g)
//            c~ = f c_{t-1} + i g,  h~ = o tanh(c~)
//            (h_t, c_t) = (h~, c~) where m_t = 1, (h_{t-1}, c_{t-1}) where m_t = 0;
//            h_{-1} = c_{-1} = 0
//   saved    x, mask, weights, the activated gates, c_t, h_t, tanh(c~_t)
struct MaskedLstmLayer : torch::autograd::Function<MaskedLstmLayer> {
  // x [T, B, I], mask [T, B] (0/1 floats, contiguous), w_ih [4H, I], w_hh [4H, H],
  // b_ih, b_hh [4H] -> h [T, B, H]
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x_in,
                               const torch::Tensor& mask, const torch::Tensor& w_ih,
                               const torch::Tensor& w_hh, const torch::Tensor& b_ih,
                               const torch::Tensor& b_hh) {
    const auto x = x_in.contiguous();
    const std::int64_t T = x.size(0), B = x.size(1), I = x.size(2), H = w_hh.size(1);
    const auto masks = step_masks(mask);
    // the input part of every step's gates: [T * B, 4H], one product
    auto gates = at::addmm(b_ih + b_hh, x.view({T * B, I}), w_ih.t()).view({T, B, 4 * H});
    auto c = at::empty({T, B, H}, x.options());
    auto h = at::empty({T, B, H}, x.options());
    auto tc = at::empty({T, B, H}, x.options());
    const auto zero = at::zeros({B, H}, x.options());
    float *pg = gates.data_ptr<float>(), *pc = c.data_ptr<float>(), *ph = h.data_ptr<float>(),
          *pt = tc.data_ptr<float>();
    const float* p0 = zero.data_ptr<float>();
    const std::int64_t G = B * 4 * H, S = B * H;  // elements per step
    const auto w_hh_t = w_hh.t();
    for (std::int64_t t = 0; t < T; ++t) {
      if (t > 0) gates.select(0, t).addmm_(h.select(0, t - 1), w_hh_t);
      lstm_step_forward(pg + t * G, t > 0 ? pc + (t - 1) * S : p0, t > 0 ? ph + (t - 1) * S : p0,
                        pc + t * S, ph + t * S, pt + t * S, masks[static_cast<std::size_t>(t)],
                        B, H);
    }
    ctx->save_for_backward({x, mask, w_ih, w_hh, gates, c, h, tc});
    return h;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_out) {
    const auto s = ctx->get_saved_variables();
    const auto &x = s[0], &mask = s[1], &w_ih = s[2], &w_hh = s[3], &gates = s[4], &c = s[5],
               &h = s[6], &tc = s[7];
    const std::int64_t T = x.size(0), B = x.size(1), I = x.size(2), H = w_hh.size(1);
    const auto masks = step_masks(mask);
    const auto dy = grad_out[0].contiguous();  // [T, B, H]
    auto dz = at::empty({T, B, 4 * H}, x.options());
    // ping-pong buffers for dL/dh and dL/dc of the step being processed and the one before
    auto dh_buf = at::empty({2, B, H}, x.options());
    auto dc_buf = at::zeros({2, B, H}, x.options());
    const auto zero = at::zeros({B, H}, x.options());
    const float *pg = gates.data_ptr<float>(), *pc = c.data_ptr<float>(),
                *pt = tc.data_ptr<float>(), *py = dy.data_ptr<float>(),
                *p0 = zero.data_ptr<float>();
    float *pz = dz.data_ptr<float>(), *pdc = dc_buf.data_ptr<float>();
    const std::int64_t G = B * 4 * H, S = B * H;
    const float* dh = py + (T - 1) * S;  // dL/dh_{T-1}: the output's gradient only
    const float* dc = p0;                // dL/dc_{T-1}: nothing flows back into it
    for (std::int64_t t = T - 1; t >= 0; --t) {
      const auto k = static_cast<std::int64_t>(t % 2);
      float* dc_prev = t > 0 ? pdc + k * S : nullptr;
      auto dh_prev = dh_buf.select(0, k);
      lstm_step_backward(pg + t * G, pt + t * S, t > 0 ? pc + (t - 1) * S : p0, dh, dc,
                         t > 0 ? py + (t - 1) * S : nullptr, masks[static_cast<std::size_t>(t)],
                         pz + t * G, dc_prev, t > 0 ? dh_prev.data_ptr<float>() : nullptr, B, H);
      if (t == 0) break;
      // z_t = ... + W_hh h_{t-1}: dL/dh_{t-1} = dy_{t-1} (+ pass-through) + dz_t W_hh
      dh_prev.addmm_(dz.select(0, t), w_hh);
      dh = dh_prev.data_ptr<float>();
      dc = dc_prev;
    }

    const auto dz2 = dz.view({T * B, 4 * H});
    torch::Tensor dx, dw_ih, dw_hh, db;
    if (ctx->needs_input_grad(0)) dx = at::mm(dz2, w_ih).view({T, B, I});
    if (ctx->needs_input_grad(2)) dw_ih = at::mm(dz2.t(), x.view({T * B, I}));
    if (ctx->needs_input_grad(3)) {
      // sum_t dz_t^T h_{t-1} over t >= 1 (h_{-1} = 0), one product
      dw_hh = T > 1 ? at::mm(dz.slice(0, 1, T).reshape({(T - 1) * B, 4 * H}).t(),
                             h.slice(0, 0, T - 1).reshape({(T - 1) * B, H}))
                    : at::zeros({4 * H, H}, x.options());
    }
    if (ctx->needs_input_grad(4) || ctx->needs_input_grad(5)) db = dz2.sum(0);
    return {dx, torch::Tensor(), dw_ih, dw_hh, db, db};
  }
};

}  // namespace

// ---- FastLstm

FastLstmImpl::FastLstmImpl(const FastLstmOptions& o) : o_(o) {
  CAERL_CHECK(o.input > 0 && o.hidden > 0 && o.layers > 0, "FastLstm: sizes must be positive");
  std::int64_t in = o.input;
  for (std::int64_t l = 0; l < o.layers; ++l) {
    const std::string k = std::to_string(l);
    w_ih_.push_back(register_parameter("weight_ih_l" + k, at::empty({4 * o.hidden, in})));
    w_hh_.push_back(register_parameter("weight_hh_l" + k, at::empty({4 * o.hidden, o.hidden})));
    b_ih_.push_back(register_parameter("bias_ih_l" + k, at::empty({4 * o.hidden})));
    b_hh_.push_back(register_parameter("bias_hh_l" + k, at::empty({4 * o.hidden})));
    in = o.hidden;
  }
  // torch::nn::LSTM's initialisation, in its parameter order: U(-1/sqrt(H), 1/sqrt(H))
  torch::NoGradGuard no_grad;
  const double stdv = 1.0 / std::sqrt(static_cast<double>(o.hidden));
  for (auto& p : parameters()) p.uniform_(-stdv, stdv);
}

torch::Tensor FastLstmImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  // x [T, B, in], mask [T, B] -> [T, B, H]
  CAERL_CHECK(x.dim() == 3 && mask.dim() == 2 && mask.size(0) == x.size(0) &&
                  mask.size(1) == x.size(1) && x.size(2) == o_.input,
              "FastLstm: expected x [T, B, ", o_.input, "] and mask [T, B]");
  const auto m = mask.to(at::kFloat).contiguous();
  torch::Tensor y = x;
  for (std::size_t l = 0; l < w_ih_.size(); ++l) {
    y = MaskedLstmLayer::apply(y, m, w_ih_[l], w_hh_[l], b_ih_[l], b_hh_[l]);
  }
  return y;
}

// ---- ReluStack

ReluStackImpl::ReluStackImpl(std::int64_t in, const std::vector<std::int64_t>& sizes) : out_(in) {
  std::size_t k = 0;
  for (std::int64_t s : sizes) {
    layers_.push_back(register_module("fc" + std::to_string(k++), torch::nn::Linear(out_, s)));
    out_ = s;
  }
}

torch::Tensor ReluStackImpl::forward(torch::Tensor x) {
  for (auto& l : layers_) x = at::relu(l->forward(x));
  return x;
}

// ---- history and memory branch

LstmHistory make_lstm_history(const torch::Tensor& obs, const torch::Tensor& past_act,
                              const torch::Tensor& mask, bool stock_layout) {
  const std::int64_t B = obs.size(0), T = obs.size(1) - 1;
  CAERL_CHECK(T >= 1, "lstm_td3: the window must hold at least one history step");
  const auto m = mask.slice(1, 0, T);  // [B, T]
  auto x = obs.slice(1, 0, T);         // [B, T, D]: o_{t-N..t-1}
  if (past_act.defined()) x = at::cat({x, past_act}, 2);  // (o, a) pairs
  // masked positions hold zeros (the replay buffer stores them so; here made certain)
  x = x * m.unsqueeze(2);
  LstmHistory h;
  if (!stock_layout) {
    h.x = x.transpose(0, 1).contiguous();  // [T, B, in]
    // left padding: the real steps are the last ones. The last position always takes a step:
    // with no history at all that step reads a zero input, the reference's length-1 all-zero
    // history
    h.mask = m.t().clone(at::MemoryFormat::Contiguous);  // [T, B]
    h.mask.select(0, T - 1).fill_(1.0);
    return h;
  }
  // the reference layout: k real steps moved to positions 0..k-1, zeros after them
  const auto len = m.sum(1).to(at::kLong);  // [B]
  const auto pos = (at::arange(T, obs.options().dtype(at::kLong)).unsqueeze(0) +
                    (T - len).unsqueeze(1))
                       .remainder(T);  // [B, T]: j >= len wraps onto a (zero) padded position
  h.x = at::gather(x, 1, pos.unsqueeze(2).expand({B, T, x.size(2)}));
  h.last = (len - 1).clamp_min(0);  // a zero length is read as length 1
  return h;
}

LstmMemoryImpl::LstmMemoryImpl(std::int64_t in, const LstmTd3NetOptions& o) : stock_(o.stock_lstm) {
  pre_ = register_module("pre", ReluStack(in, o.pre_lstm));
  if (stock_) {
    stock_lstm_ = register_module(
        "lstm", torch::nn::LSTM(torch::nn::LSTMOptions(pre_->out_dim(), o.lstm_hidden)
                                    .num_layers(o.lstm_layers)
                                    .batch_first(true)));
  } else {
    lstm_ = register_module("lstm", FastLstm(FastLstmOptions{pre_->out_dim(), o.lstm_hidden,
                                                             o.lstm_layers}));
  }
  after_ = register_module("after", ReluStack(o.lstm_hidden, o.after_lstm));
}

torch::Tensor LstmMemoryImpl::forward(const LstmHistory& h) {
  if (!stock_) {
    const std::int64_t T = h.x.size(0), B = h.x.size(1);
    const auto x = pre_->forward(h.x.view({T * B, h.x.size(2)}));  // [T * B, P]
    const auto y = lstm_->forward(x.view({T, B, x.size(1)}), h.mask);  // [T, B, H]
    // the after-LSTM layers act per step: applied to the one step read
    return after_->forward(y.select(0, T - 1));  // [B, out]
  }
  const std::int64_t B = h.x.size(0);
  const auto y = std::get<0>(stock_lstm_->forward(pre_->forward(h.x)));  // [B, T, H]
  const auto idx = h.last.view({B, 1, 1}).expand({B, 1, y.size(2)});
  return after_->forward(at::gather(y, 1, idx).squeeze(1));
}

// ---- actor

LstmTd3Actor::LstmTd3Actor(const LstmTd3NetOptions& o) : o_(o) {
  memory_ = register_module(
      "memory", LstmMemory(o.obs_dim + (o.past_actions ? o.act_dim : 0), o));
  current_ = register_module("current", ReluStack(o.obs_dim, o.current));
  post_ = register_module(
      "post", Mlp(MlpOptions{memory_->out_dim() + current_->out_dim(), o.post, o.act_dim}));
}

torch::Tensor LstmTd3Actor::forward(const torch::Tensor& obs, const torch::Tensor& past_act,
                                    const torch::Tensor& mask) {
  // obs [B, W, D], past_act [B, W-1, A], mask [B, W] -> [B, A]
  const auto hist = make_lstm_history(obs, o_.past_actions ? past_act : torch::Tensor(), mask,
                                      o_.stock_lstm);
  const auto mem = memory_->forward(hist);                         // [B, M]
  const auto cur = current_->forward(obs.select(1, obs.size(1) - 1));  // [B, C]
  return at::tanh(post_->forward(at::cat({mem, cur}, 1)));
}

// ---- critic

LstmTd3QImpl::LstmTd3QImpl(const LstmTd3NetOptions& o) {
  memory_ = register_module(
      "memory", LstmMemory(o.obs_dim + (o.past_actions ? o.act_dim : 0), o));
  current_ = register_module("current", ReluStack(o.obs_dim + o.act_dim, o.current));
  post_ = register_module(
      "post", Mlp(MlpOptions{memory_->out_dim() + current_->out_dim(), o.post, 1}));
}

torch::Tensor LstmTd3QImpl::forward(const LstmHistory& h, const torch::Tensor& current,
                                    bool detach_memory) {
  torch::Tensor mem;
  if (detach_memory) {
    torch::NoGradGuard no_grad;
    mem = memory_->forward(h);
  } else {
    mem = memory_->forward(h);
  }
  return post_->forward(at::cat({mem, current_->forward(current)}, 1));  // [B, 1]
}

LstmTd3TwinCritic::LstmTd3TwinCritic(const LstmTd3NetOptions& o) : o_(o) {
  q1_ = register_module("q1", LstmTd3Q(o));
  q2_ = register_module("q2", LstmTd3Q(o));
}

LstmHistory LstmTd3TwinCritic::history(const torch::Tensor& obs, const torch::Tensor& act,
                                       const torch::Tensor& mask) const {
  const auto W = obs.size(1);
  return make_lstm_history(obs, o_.past_actions ? act.slice(1, 0, W - 1) : torch::Tensor(), mask,
                           o_.stock_lstm);
}

torch::Tensor LstmTd3TwinCritic::current_input(const torch::Tensor& obs, const torch::Tensor& act) {
  // (o_t, a_t): [B, D + A]
  return at::cat({obs.select(1, obs.size(1) - 1), act.select(1, act.size(1) - 1)}, 1);
}

std::pair<torch::Tensor, torch::Tensor> LstmTd3TwinCritic::forward(const torch::Tensor& obs,
                                                                   const torch::Tensor& act,
                                                                   const torch::Tensor& mask) {
  const auto h = history(obs, act, mask);
  const auto cur = current_input(obs, act);
  return {q1_->forward(h, cur, false), q2_->forward(h, cur, false)};
}

torch::Tensor LstmTd3TwinCritic::q1(const torch::Tensor& obs, const torch::Tensor& act,
                                    const torch::Tensor& mask) {
  return q1_->forward(history(obs, act, mask), current_input(obs, act), true);
}

std::int64_t LstmTd3TwinCritic::single_critic_params() const { return count_params(*q1_); }

}  // namespace caerl::nets
