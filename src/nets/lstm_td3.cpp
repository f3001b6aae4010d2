#include "nets/lstm_td3.h"

#include <cmath>
#include <cstring>
#include <string>

#include <ATen/ops/baddbmm.h>
#include <ATen/ops/bmm.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/empty.h>
#include <ATen/ops/mul.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/zeros.h>
#include <torch/autograd.h>
#include <torch/csrc/autograd/custom_function.h>

#include "core/error.h"
#include "nets/kernels/lstm_gates.h"
#include "nets/mlp.h"

namespace caerl::nets {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

using kernels::lstm_step_backward;
using kernels::lstm_step_forward;

// per step: the mask column (row b at [b * stride_b]), or null when every row takes the step
std::vector<const float*> step_masks(const torch::Tensor& mask, bool force_last) {
  const std::int64_t B = mask.size(0), T = mask.size(1);
  const std::int64_t sb = mask.stride(0), st = mask.stride(1);
  const float* m = mask.data_ptr<float>();
  std::vector<const float*> out(static_cast<std::size_t>(T), nullptr);
  for (std::int64_t t = 0; t < (force_last ? T - 1 : T); ++t) {
    for (std::int64_t b = 0; b < B; ++b) {
      if (!(m[b * sb + t * st] > 0.5f)) {
        out[static_cast<std::size_t>(t)] = m + t * st;
        break;
      }
    }
  }
  return out;
}

// One masked LSTM layer of K networks as one autograd node.
//   forward  z_t = W_ih x_t + b_ih + b_hh + W_hh h_{t-1}  (the W_ih x part for all t at once)
//            i, f, o = sigmoid(z_i, z_f, z_o), g = tanh(z_g)
//            c~ = f c_{t-1} + i g,  h~ = o tanh(c~)
//            (h_t, c_t) = (h~, c~) where m_t = 1, (h_{t-1}, c_{t-1}) where m_t = 0;
//            h_{-1} = c_{-1} = 0
//   saved    x, mask, weights, the activated gates, c_t, tanh(c~_t), h_t (t < T - 1)
struct MaskedLstmLayer : torch::autograd::Function<MaskedLstmLayer> {
  // x [K, T, B, I] (or [T, B, I], shared), mask [B, T] (0/1 floats), w_ih [K, 4H, I],
  // w_hh [K, 4H, H], b_ih, b_hh [K, 4H] -> h [K, T, B, H], or [K, B, H] (the last step) when
  // last_only
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x_in, const torch::Tensor& mask,
                               const torch::Tensor& w_ih, const torch::Tensor& w_hh, const torch::Tensor& b_ih,
                               const torch::Tensor& b_hh, bool force_last, bool last_only) {
    const std::int64_t K = w_ih.size(0), H = w_hh.size(2), I = w_ih.size(2);
    const std::int64_t T = x_in.size(-3), B = x_in.size(-2);
    const auto x = x_in.dim() == 3 ? x_in.contiguous().view({1, T * B, I}).expand({K, T * B, I})
                                   : x_in.contiguous().view({K, T * B, I});
    const auto masks = step_masks(mask, force_last);
    const auto opt = x.options();
    // the input part of every step's gates, one product per network: [K, T, B, 4H]
    auto gates = at::baddbmm(b_ih.unsqueeze(1), x, w_ih.transpose(1, 2)).view({K, T, B, 4 * H});
    auto c = at::empty({K, T, B, H}, opt);
    auto tc = at::empty({K, T, B, H}, opt);
    // h of the steps before the last (the backward pass needs them), then the output
    auto h = at::empty({K, last_only ? T - 1 : T, B, H}, opt);
    auto out = last_only ? at::empty({K, B, H}, opt) : h;
    const auto b_hh_c = b_hh.contiguous();
    const auto w_hh_t = w_hh.transpose(1, 2);
    const std::int64_t S = B * H;
    auto h_at = [&](std::int64_t k, std::int64_t t) {
      return last_only && t == T - 1 ? out.data_ptr<float>() + k * S : h.data_ptr<float>() + (k * h.size(1) + t) * S;
    };
    for (std::int64_t t = 0; t < T; ++t) {
      // [K, B, 4H] += [K, B, H] x [K, H, 4H]
      if (t > 0) gates.select(1, t).baddbmm_(h.select(1, t - 1), w_hh_t);
      const float* m = masks[static_cast<std::size_t>(t)];
      for (std::int64_t k = 0; k < K; ++k) {
        const std::int64_t kt = (k * T + t) * S;
        lstm_step_forward(gates.data_ptr<float>() + kt * 4, b_hh_c.data_ptr<float>() + k * 4 * H,
                          t > 0 ? c.data_ptr<float>() + kt - S : nullptr, t > 0 ? h_at(k, t - 1) : nullptr,
                          c.data_ptr<float>() + kt, tc.data_ptr<float>() + kt, h_at(k, t), m, mask.stride(0), B, H);
      }
    }
    ctx->save_for_backward({x, mask, w_ih, w_hh, gates, c, tc, h});
    ctx->saved_data["force_last"] = force_last;
    ctx->saved_data["last_only"] = last_only;
    ctx->saved_data["shared_x"] = x_in.dim() == 3;
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_out) {
    const auto s = ctx->get_saved_variables();
    const auto &x = s[0], &mask = s[1], &w_ih = s[2], &w_hh = s[3], &gates = s[4], &c = s[5], &tc = s[6], &h = s[7];
    const bool force_last = ctx->saved_data["force_last"].toBool();
    const bool last_only = ctx->saved_data["last_only"].toBool();
    const std::int64_t K = w_ih.size(0), H = w_hh.size(2), I = w_ih.size(2);
    const std::int64_t T = gates.size(1), B = gates.size(2), S = B * H;
    const auto masks = step_masks(mask, force_last);
    const auto opt = gates.options();
    const auto dy = grad_out[0].contiguous();  // [K, B, H] (last_only) or [K, T, B, H]
    auto dz = at::empty({K, T, B, 4 * H}, opt);
    // dL/dh and dL/dc of the step before the one being processed, ping-pong
    auto dh_buf = at::empty({2, K, B, H}, opt);
    auto dc_buf = at::empty({2, K, B, H}, opt);
    float *pdh = dh_buf.data_ptr<float>(), *pdc = dc_buf.data_ptr<float>();
    auto dy_at = [&](std::int64_t k, std::int64_t t) -> const float* {
      if (last_only) return t == T - 1 ? dy.data_ptr<float>() + k * S : nullptr;
      return dy.data_ptr<float>() + (k * T + t) * S;
    };
    for (std::int64_t t = T - 1; t >= 0; --t) {
      const auto slot = t % 2, next = (t + 1) % 2;  // written at t, written at t + 1
      const float* m = masks[static_cast<std::size_t>(t)];
      for (std::int64_t k = 0; k < K; ++k) {
        const std::int64_t kt = (k * T + t) * S;
        const float* dh = t == T - 1 ? dy_at(k, t) : pdh + (next * K + k) * S;
        const float* dc = t == T - 1 ? nullptr : pdc + (next * K + k) * S;
        lstm_step_backward(gates.data_ptr<float>() + kt * 4, tc.data_ptr<float>() + kt,
                           t > 0 ? c.data_ptr<float>() + kt - S : nullptr, dh, dc, t > 0 ? dy_at(k, t - 1) : nullptr, m,
                           mask.stride(0), dz.data_ptr<float>() + kt * 4, t > 0 ? pdc + (slot * K + k) * S : nullptr,
                           t > 0 ? pdh + (slot * K + k) * S : nullptr, B, H);
      }
      // z_t = ... + W_hh h_{t-1}: dL/dh_{t-1} = base + dz_t W_hh, [K, B, H]
      if (t > 0) dh_buf.select(0, slot).baddbmm_(dz.select(1, t), w_hh);
    }

    const auto dz3 = dz.view({K, T * B, 4 * H});
    torch::Tensor dx, dw_ih, dw_hh, db;
    if (ctx->needs_input_grad(0)) {
      dx = at::bmm(dz3, w_ih).view({K, T, B, I});
      if (ctx->saved_data["shared_x"].toBool()) dx = dx.sum(0);
    }
    if (ctx->needs_input_grad(2)) dw_ih = at::bmm(dz3.transpose(1, 2), x);
    if (ctx->needs_input_grad(3)) {
      // sum_t dz_t^T h_{t-1} over t >= 1 (h_{-1} = 0), one product per network
      dw_hh = T > 1 ? at::bmm(dz.slice(1, 1, T).reshape({K, (T - 1) * B, 4 * H}).transpose(1, 2),
                              h.slice(1, 0, T - 1).reshape({K, (T - 1) * B, H}))
                    : at::zeros({K, 4 * H, H}, opt);
    }
    if (ctx->needs_input_grad(4) || ctx->needs_input_grad(5)) db = dz3.sum(1);
    return {dx, torch::Tensor(), dw_ih, dw_hh, db, db, torch::Tensor(), torch::Tensor()};
  }
};

torch::Tensor slice_k(const torch::Tensor& p, std::int64_t only) { return only < 0 ? p : p.slice(0, only, only + 1); }

}  // namespace

// ---- stacked layers

StackedLinearImpl::StackedLinearImpl(std::int64_t k, std::int64_t in, std::int64_t out) : k_(k) {
  weight = register_parameter("weight", at::empty({k, out, in}));
  bias = register_parameter("bias", at::empty({k, out}));
  // torch::nn::Linear's initialisation: kaiming_uniform(a = sqrt(5)) = U(-1/sqrt(in), 1/sqrt(in))
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  weight.uniform_(-bound, bound);
  bias.uniform_(-bound, bound);
}

torch::Tensor StackedLinearImpl::forward(const torch::Tensor& x, std::int64_t only) {
  // [K, N, in] -> [K, N, out]
  return at::baddbmm(slice_k(bias, only).unsqueeze(1), x, slice_k(weight, only).transpose(1, 2));
}

StackedReluLayersImpl::StackedReluLayersImpl(std::int64_t k, std::int64_t in, const std::vector<std::int64_t>& sizes)
    : out_(in) {
  std::size_t n = 0;
  for (std::int64_t s : sizes) {
    layers_.push_back(register_module("fc" + std::to_string(n++), StackedLinear(k, out_, s)));
    out_ = s;
  }
}

torch::Tensor StackedReluLayersImpl::forward(torch::Tensor x, std::int64_t only) {
  for (auto& l : layers_) x = l->forward(x, only).relu_();  // in place on a fresh output
  return x;
}

// ---- FastLstm

FastLstmImpl::FastLstmImpl(const FastLstmOptions& o) : o_(o) {
  CAERL_CHECK(o.input > 0 && o.hidden > 0 && o.layers > 0 && o.count > 0, "FastLstm: sizes must be positive");
  std::int64_t in = o.input;
  for (std::int64_t l = 0; l < o.layers; ++l) {
    const std::string n = std::to_string(l);
    w_ih_.push_back(register_parameter("weight_ih_l" + n, at::empty({o.count, 4 * o.hidden, in})));
    w_hh_.push_back(register_parameter("weight_hh_l" + n, at::empty({o.count, 4 * o.hidden, o.hidden})));
    b_ih_.push_back(register_parameter("bias_ih_l" + n, at::empty({o.count, 4 * o.hidden})));
    b_hh_.push_back(register_parameter("bias_hh_l" + n, at::empty({o.count, 4 * o.hidden})));
    in = o.hidden;
  }
  // torch::nn::LSTM's initialisation: U(-1/sqrt(H), 1/sqrt(H)) for every parameter
  torch::NoGradGuard no_grad;
  const double stdv = 1.0 / std::sqrt(static_cast<double>(o.hidden));
  for (auto& p : parameters()) p.uniform_(-stdv, stdv);
}

torch::Tensor FastLstmImpl::forward(const torch::Tensor& x, const torch::Tensor& mask, bool force_last,
                                    std::int64_t only) {
  CAERL_CHECK((x.dim() == 3 || x.dim() == 4) && x.size(-1) == o_.input && mask.dim() == 2 &&
                  mask.size(0) == x.size(-2) && mask.size(1) == x.size(-3),
              "FastLstm: expected x [K, T, B, ", o_.input, "] or [T, B, ", o_.input, "] and mask [B, T]");
  const auto m = mask.scalar_type() == at::kFloat ? mask : mask.to(at::kFloat);
  torch::Tensor y = x;
  const auto L = static_cast<std::size_t>(o_.layers);
  for (std::size_t l = 0; l < L; ++l) {
    y = MaskedLstmLayer::apply(y, m, slice_k(w_ih_[l], only), slice_k(w_hh_[l], only), slice_k(b_ih_[l], only),
                               slice_k(b_hh_[l], only), force_last, l + 1 == L);
  }
  return y;  // [K, B, H]
}

// ---- history

LstmHistory make_lstm_history(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask) {
  const std::int64_t B = obs.size(0), T = obs.size(1) - 1;
  CAERL_CHECK(T >= 1, "lstm_td3: the window must hold at least one history step");
  LstmHistory h;
  h.mask = mask.slice(1, 0, T);                           // [B, T]
  auto x = obs.slice(1, 0, T);                            // [B, T, D]: o_{t-N..t-1}
  if (past_act.defined()) x = at::cat({x, past_act}, 2);  // (o, a) pairs
  // replay data (the current action, which may come from the policy, is not part of it): no
  // gradient flows into the history
  x = x.detach();
  // time-major, and zeros at masked positions (the replay buffer stores them so; made certain
  // here: a length-0 history is read as one step of zero input)
  h.x = at::empty({T, B, x.size(2)}, obs.options());
  at::mul_out(h.x, x.transpose(0, 1), h.mask.t().unsqueeze(2));
  return h;
}

// ---- the network

LstmTd3NetImpl::LstmTd3NetImpl(std::int64_t k, const LstmTd3NetOptions& o, std::int64_t current_dim,
                               std::int64_t out_dim)
    : k_(k) {
  const std::int64_t hist_dim = o.obs_dim + (o.past_actions ? o.act_dim : 0);
  pre_ = register_module("pre", StackedReluLayers(k, hist_dim, o.pre_lstm));
  lstm_ = register_module("lstm", FastLstm(FastLstmOptions{pre_->out_dim(), o.lstm_hidden, o.lstm_layers, k}));
  after_ = register_module("after", StackedReluLayers(k, o.lstm_hidden, o.after_lstm));
  current_ = register_module("current", StackedReluLayers(k, current_dim, o.current));
  post_ = register_module("post", StackedReluLayers(k, after_->out_dim() + current_->out_dim(), o.post));
  out_ = register_module("out", StackedLinear(k, post_->out_dim(), out_dim));
}

torch::Tensor LstmTd3NetImpl::forward(const LstmHistory& h, const torch::Tensor& current, std::int64_t only,
                                      bool detach_memory) {
  const std::int64_t K = only < 0 ? k_ : 1;
  const std::int64_t T = h.x.size(0), B = h.x.size(1);
  auto memory = [&] {
    // the same history [T, B, in] for every network; the pre-LSTM layers make it [K, T, B, P]
    torch::Tensor x = h.x;
    if (!pre_->empty()) {
      const auto shared = h.x.view({1, T * B, h.x.size(2)}).expand({K, T * B, h.x.size(2)});
      x = pre_->forward(shared, only).view({K, T, B, pre_->out_dim()});
    }
    // the output at the last step (the most recent real one): [K, B, H]
    return after_->forward(lstm_->forward(x, h.mask, /*force_last=*/true, only), only);
  };
  torch::Tensor mem;
  if (detach_memory) {
    torch::NoGradGuard no_grad;
    mem = memory();
  } else {
    mem = memory();
  }
  const auto cur = current_->forward(current.unsqueeze(0).expand({K, B, current.size(1)}), only);  // [K, B, C]
  return out_->forward(post_->forward(at::cat({mem, cur}, 2), only), only);
}

// ---- actor

LstmTd3Actor::LstmTd3Actor(const LstmTd3NetOptions& o) : o_(o) {
  net_ = register_module("net", LstmTd3Net(1, o, o.obs_dim, o.act_dim));
}

torch::Tensor LstmTd3Actor::forward(const torch::Tensor& obs, const torch::Tensor& past_act,
                                    const torch::Tensor& mask) {
  // obs [B, W, D], past_act [B, W-1, A], mask [B, W] -> [B, A]
  const auto hist = make_lstm_history(obs, o_.past_actions ? past_act : torch::Tensor(), mask);
  return squash(net_->forward(hist, obs.select(1, obs.size(1) - 1)).squeeze(0));
}

// ---- critic

LstmTd3TwinCritic::LstmTd3TwinCritic(const LstmTd3NetOptions& o) : o_(o) {
  net_ = register_module("net", LstmTd3Net(2, o, o.obs_dim + o.act_dim, 1));
}

LstmHistory LstmTd3TwinCritic::history(const torch::Tensor& obs, const torch::Tensor& act,
                                       const torch::Tensor& mask) const {
  const auto W = obs.size(1);
  return make_lstm_history(obs, o_.past_actions ? act.slice(1, 0, W - 1) : torch::Tensor(), mask);
}

namespace {
// (o_t, a_t): [B, D + A]
torch::Tensor current_input(const torch::Tensor& obs, const torch::Tensor& act) {
  return at::cat({obs.select(1, obs.size(1) - 1), act.select(1, act.size(1) - 1)}, 1);
}
}  // namespace

std::pair<torch::Tensor, torch::Tensor> LstmTd3TwinCritic::forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                                   const torch::Tensor& mask) {
  const auto q = net_->forward(history(obs, act, mask), current_input(obs, act));  // [2, B, 1]
  return {q[0], q[1]};
}

torch::Tensor LstmTd3TwinCritic::q1(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) {
  return net_->forward(history(obs, act, mask), current_input(obs, act), /*only=*/0,
                       /*detach_memory=*/true)[0];
}

std::int64_t LstmTd3TwinCritic::single_critic_params() const { return count_params(*net_) / 2; }

}  // namespace caerl::nets
