#include "nets/lstm_td3.h"

#include <ATen/ops/add.h>
#include <ATen/ops/addmm.h>
#include <ATen/ops/arange.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/empty.h>
#include <ATen/ops/gather.h>
#include <ATen/ops/mm.h>
#include <ATen/ops/mul.h>
#include <ATen/ops/relu.h>
#include <ATen/ops/sigmoid_backward.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/tanh_backward.h>
#include <ATen/ops/zeros.h>
#include <torch/autograd.h>
#include <torch/csrc/autograd/custom_function.h>

#include <cmath>
#include <string>
#include <tuple>

#include "core/error.h"

namespace caerl::nets {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// per step: true when every row of the batch takes the step (no masking work needed)
std::vector<char> full_steps(const torch::Tensor& mask) {
  const auto m = mask.amin(1).contiguous();  // [T]
  const float* p = m.data_ptr<float>();
  std::vector<char> full(static_cast<std::size_t>(m.numel()));
  for (std::size_t t = 0; t < full.size(); ++t) full[t] = p[t] > 0.5f;
  return full;
}

// One masked LSTM layer as one autograd node.
//   forward  z_t = W_ih x_t + b_ih + b_hh + W_hh h_{t-1}  (the W_ih x part for all t at once)
//            i, f, o = sigmoid(z_i, z_f, z_o), g = tanh(z_g)
//            c~ = f c_{t-1} + i g,  h~ = o tanh(c~)
//            (h_t, c_t) = m_t (h~, c~) + (1 - m_t) (h_{t-1}, c_{t-1}),  h_{-1} = c_{-1} = 0
//   saved    x, mask, weights, the activated gates, c_t, h_t, tanh(c~_t)
struct MaskedLstmLayer : torch::autograd::Function<MaskedLstmLayer> {
  // x [T, B, I], mask [T, B] (0/1 floats), w_ih [4H, I], w_hh [4H, H], b_ih, b_hh [4H]
  // -> h [T, B, H]
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x_in,
                               const torch::Tensor& mask, const torch::Tensor& w_ih,
                               const torch::Tensor& w_hh, const torch::Tensor& b_ih,
                               const torch::Tensor& b_hh) {
    const auto x = x_in.contiguous();
    const std::int64_t T = x.size(0), B = x.size(1), I = x.size(2), H = w_hh.size(1);
    const auto full = full_steps(mask);
    bool any_masked = false;
    for (char f : full) any_masked = any_masked || !f;
    torch::Tensor m, nm;  // [T, B, 1]
    if (any_masked) {
      m = mask.unsqueeze(2);
      nm = 1.0 - m;
    }

    // the input part of every step's gates: [T * B, 4H], one product. tanh is computed as
    // 2 sigmoid(2 x) - 1 (ATen's vectorised tanh costs ~4x its sigmoid): the g block of the
    // gates is doubled (here for the input part, through a doubled copy of W_hh's g rows for
    // the recurrent part) so that one sigmoid covers all four gates
    auto gates = at::addmm(b_ih + b_hh, x.view({T * B, I}), w_ih.t()).view({T, B, 4 * H});
    gates.narrow(2, 2 * H, H).mul_(2.0);
    const auto w_hh2 = w_hh.clone();
    w_hh2.narrow(0, 2 * H, H).mul_(2.0);
    const auto w_hh2_t = w_hh2.t();
    auto c = at::empty({T, B, H}, x.options());
    auto h = at::empty({T, B, H}, x.options());
    auto tc = at::empty({T, B, H}, x.options());
    auto cs = at::empty({B, H}, x.options());  // c~, h~ of a masked step
    auto hs = at::empty({B, H}, x.options());
    for (std::int64_t t = 0; t < T; ++t) {
      auto z = gates.select(0, t);  // [B, 4H], activated in place
      if (t > 0) z.addmm_(h.select(0, t - 1), w_hh2_t);
      z.sigmoid_();
      auto i = z.narrow(1, 0, H), f = z.narrow(1, H, H), g = z.narrow(1, 2 * H, H),
           o = z.narrow(1, 3 * H, H);
      g.mul_(2.0).sub_(1.0);  // tanh(z_g)
      const bool ft = full[static_cast<std::size_t>(t)] != 0;
      auto ct = c.select(0, t), ht = h.select(0, t), tct = tc.select(0, t);
      auto cn = ft ? ct : cs;
      auto hn = ft ? ht : hs;
      if (t == 0) {
        at::mul_out(cn, i, g);
      } else {
        at::mul_out(cn, f, c.select(0, t - 1));
        cn.addcmul_(i, g);
      }
      at::add_out(tct, cn, cn).sigmoid_().mul_(2.0).sub_(1.0);  // tanh(c~)
      at::mul_out(hn, o, tct);
      if (!ft) {
        // exact for 0/1 masks: x * 1 + y * 0 = x, x * 0 + y * 1 = y (finite x, y)
        const auto mt = m.select(0, t), nmt = nm.select(0, t);
        at::mul_out(ct, cn, mt);
        at::mul_out(ht, hn, mt);
        if (t > 0) {
          ct.addcmul_(c.select(0, t - 1), nmt);
          ht.addcmul_(h.select(0, t - 1), nmt);
        }
      }
    }
    ctx->save_for_backward({x, mask, w_ih, w_hh, gates, c, h, tc});
    return h;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_out) {
    const auto s = ctx->get_saved_variables();
    const auto &x = s[0], &mask = s[1], &w_ih = s[2], &w_hh = s[3], &gates = s[4], &c = s[5],
               &h = s[6], &tc = s[7];
    const std::int64_t T = x.size(0), B = x.size(1), I = x.size(2), H = w_hh.size(1);
    const auto dy = grad_out[0].contiguous();  // [T, B, H]
    const auto full = full_steps(mask);
    torch::Tensor m, nm;
    for (char f : full) {
      if (!f) {
        m = mask.unsqueeze(2);
        nm = 1.0 - m;
        break;
      }
    }

    auto dz = at::empty({T, B, 4 * H}, x.options());  // gradient of the pre-activation gates
    auto tmp = at::empty({B, H}, x.options());
    auto dcs = at::empty({B, H}, x.options());
    torch::Tensor dh = dy.select(0, T - 1);  // total gradient of h_t
    torch::Tensor dc;                        // gradient of c_t from step t + 1 (undefined: 0)
    for (std::int64_t t = T - 1; t >= 0; --t) {
      const auto g_t = gates.select(0, t);
      const auto i = g_t.narrow(1, 0, H), f = g_t.narrow(1, H, H), g = g_t.narrow(1, 2 * H, H),
                 o = g_t.narrow(1, 3 * H, H);
      const auto tct = tc.select(0, t);
      auto dz_t = dz.select(0, t);
      auto dz_i = dz_t.narrow(1, 0, H), dz_f = dz_t.narrow(1, H, H),
           dz_g = dz_t.narrow(1, 2 * H, H), dz_o = dz_t.narrow(1, 3 * H, H);
      const bool ft = full[static_cast<std::size_t>(t)] != 0;
      // the step's own share of the state gradients, and what passes through to t - 1
      torch::Tensor dht = dh, dct = dc, carry_h, carry_c;
      if (!ft) {
        const auto mt = m.select(0, t), nmt = nm.select(0, t);
        dht = dh * mt;
        carry_h = dh * nmt;
        if (dc.defined()) {
          dct = dc * mt;
          carry_c = dc * nmt;
        }
      }
      // h~ = o tanh(c~)
      at::mul_out(tmp, dht, tct);
      at::sigmoid_backward_out(dz_o, tmp, o);
      at::mul_out(tmp, dht, o);
      at::tanh_backward_out(dcs, tmp, tct);
      if (dct.defined()) dcs.add_(dct);
      // c~ = f c_{t-1} + i g
      at::mul_out(tmp, dcs, g);
      at::sigmoid_backward_out(dz_i, tmp, i);
      at::mul_out(tmp, dcs, i);
      at::tanh_backward_out(dz_g, tmp, g);
      if (t == 0) {
        dz_f.zero_();
        break;
      }
      at::mul_out(tmp, dcs, c.select(0, t - 1));
      at::sigmoid_backward_out(dz_f, tmp, f);
      dc = dcs * f;
      if (carry_c.defined()) dc.add_(carry_c);
      // z_t = ... + W_hh h_{t-1}: dh_{t-1} = dy_{t-1} (+ carry) + dz_t W_hh
      auto base = dy.select(0, t - 1);
      if (carry_h.defined()) base = base + carry_h;
      dh = at::addmm(base, dz_t, w_hh);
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
  torch::Tensor y = x;
  for (std::size_t l = 0; l < w_ih_.size(); ++l) {
    y = MaskedLstmLayer::apply(y, mask, w_ih_[l], w_hh_[l], b_ih_[l], b_hh_[l]);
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
