#include "nets/rmf.h"

#include <cmath>
#include <string>

#include <ATen/ops/addmm.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/empty.h>
#include <ATen/ops/index_select.h>
#include <ATen/ops/min.h>
#include <ATen/ops/mm.h>
#include <ATen/ops/mv.h>
#include <ATen/ops/relu.h>
#include <ATen/ops/stack.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/threshold_backward.h>
#include <ATen/ops/zeros.h>
#include <torch/autograd.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/nn/init.h>

#include "core/error.h"
#include "nets/kernels/rnn_gates.h"
#include "nets/mlp.h"

namespace caerl::nets {

using kernels::gru_bwd;
using kernels::gru_fwd;
using kernels::lstm_bwd;
using kernels::lstm_fwd;
using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

RnnCell parse_rnn_cell(const std::string& name) {
  if (name == "gru") return RnnCell::kGru;
  if (name == "lstm") return RnnCell::kLstm;
  throw Error("rmf: unknown recurrent cell '" + name + "' (gru | lstm)");
}

namespace {

float* fptr(const Tensor& t) { return t.data_ptr<float>(); }

// ---- GRU: r = s(Wir x + bir + Whr h + bhr), z = s(Wiz x + biz + Whz h + bhz),
//           n = tanh(Win x + bin + r * (Whn h + bhn)), h' = (1 - z) n + z h   (PyTorch's GRU)
struct GruRecurrence : public torch::autograd::Function<GruRecurrence> {
  // gi [L, B, 3H] = x W_ih^T + b_ih (all steps), h0 [B, H], w_hh [3H, H], b_hh [3H]
  // -> hidden states [L, B, H]
  static variable_list forward(AutogradContext* ctx, const Tensor& gi_in, const Tensor& h0, const Tensor& w_hh,
                               const Tensor& b_hh) {
    const Tensor gi = gi_in.contiguous();
    const std::int64_t L = gi.size(0), B = gi.size(1), H = gi.size(2) / 3;
    const auto f32 = gi.options();
    Tensor hs = at::empty({L + 1, B, H}, f32);  // [h0, h_1, ..., h_L]
    hs.select(0, 0).copy_(h0);
    Tensor rz = at::empty({L, B, 2 * H}, f32), n = at::empty({L, B, H}, f32);
    Tensor ghn = at::empty({L, B, H}, f32), gh = at::empty({B, 3 * H}, f32);
    const Tensor w_t = w_hh.t(), bias = b_hh.contiguous();
    for (std::int64_t t = 0; t < L; ++t) {
      at::mm_out(gh, hs.select(0, t), w_t);  // [B, 3H]; b_hh is added in the gate math
      const std::int64_t s = t * B * H;
      gru_fwd({fptr(gi) + 3 * s, fptr(gh), fptr(bias), fptr(hs) + s, fptr(rz) + 2 * s, fptr(n) + s, fptr(ghn) + s,
               fptr(hs) + s + B * H},
              B, H);
    }
    ctx->saved_data["hs"] = hs;
    ctx->saved_data["rz"] = rz;
    ctx->saved_data["n"] = n;
    ctx->saved_data["ghn"] = ghn;
    ctx->saved_data["w_hh"] = w_hh;
    return {hs.slice(0, 1, L + 1)};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const Tensor dhs = grads[0].contiguous();  // [L, B, H]
    const Tensor hs = ctx->saved_data["hs"].toTensor(), rz = ctx->saved_data["rz"].toTensor();
    const Tensor n = ctx->saved_data["n"].toTensor(), ghn = ctx->saved_data["ghn"].toTensor();
    const Tensor w_hh = ctx->saved_data["w_hh"].toTensor();
    const std::int64_t L = n.size(0), B = n.size(1), H = n.size(2);
    const auto f32 = n.options();
    Tensor dgh = at::empty({L, B, 3 * H}, f32), dgi = at::empty({L, B, 3 * H}, f32);
    // dL/dh_{t-1} = carry + direct: carry = dgh_t W_hh (through the gates), direct = g_t z_t
    Tensor carry = at::zeros({B, H}, f32), direct = at::zeros({B, H}, f32);
    for (std::int64_t t = L - 1; t >= 0; --t) {
      const std::int64_t s = t * B * H;
      gru_bwd({fptr(rz) + 2 * s, fptr(n) + s, fptr(ghn) + s, fptr(hs) + s, fptr(dhs) + s, fptr(carry), fptr(direct),
               fptr(dgh) + 3 * s, fptr(dgi) + 3 * s},
              B, H);
      at::mm_out(carry, dgh.select(0, t), w_hh);
    }
    const Tensor dgh2 = dgh.view({L * B, 3 * H});
    Tensor dw = at::mm(dgh2.t(), hs.slice(0, 0, L).reshape({L * B, H}));  // [3H, H]
    Tensor db = dgh2.sum(0);
    return {dgi, ctx->needs_input_grad(1) ? carry + direct : Tensor(), dw, db};
  }
};

// ---- LSTM: [i, f, g, o] = [s, s, tanh, s](W_ih x + b_ih + W_hh h + b_hh), c' = f c + i g,
//            h' = o tanh(c')   (PyTorch's LSTM)
struct LstmRecurrence : public torch::autograd::Function<LstmRecurrence> {
  // gi [L, B, 4H] = x W_ih^T + b_ih + b_hh, h0 and c0 [B, H], w_hh [4H, H]
  // -> hidden states [L, B, H] and the last cell state [B, H]
  static variable_list forward(AutogradContext* ctx, const Tensor& gi_in, const Tensor& h0, const Tensor& c0,
                               const Tensor& w_hh) {
    const Tensor gi = gi_in.contiguous();
    const std::int64_t L = gi.size(0), B = gi.size(1), H = gi.size(2) / 4;
    const auto f32 = gi.options();
    Tensor hs = at::empty({L + 1, B, H}, f32), cs = at::empty({L + 1, B, H}, f32);
    hs.select(0, 0).copy_(h0);
    cs.select(0, 0).copy_(c0);
    Tensor gates = at::empty({L, B, 4 * H}, f32), tc = at::empty({L, B, H}, f32);
    const Tensor w_t = w_hh.t();
    for (std::int64_t t = 0; t < L; ++t) {
      Tensor g_t = gates.select(0, t);
      at::addmm_out(g_t, gi.select(0, t), hs.select(0, t), w_t);  // [B, 4H]
      const std::int64_t s = t * B * H;
      lstm_fwd({fptr(gates) + 4 * s, fptr(cs) + s, fptr(cs) + s + B * H, fptr(tc) + s, fptr(hs) + s + B * H}, B, H);
    }
    ctx->saved_data["hs"] = hs;
    ctx->saved_data["cs"] = cs;
    ctx->saved_data["gates"] = gates;
    ctx->saved_data["tc"] = tc;
    ctx->saved_data["w_hh"] = w_hh;
    return {hs.slice(0, 1, L + 1), cs.select(0, L)};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const Tensor dhs = grads[0].contiguous();  // [L, B, H]
    const Tensor hs = ctx->saved_data["hs"].toTensor(), cs = ctx->saved_data["cs"].toTensor();
    const Tensor gates = ctx->saved_data["gates"].toTensor(), tc = ctx->saved_data["tc"].toTensor();
    const Tensor w_hh = ctx->saved_data["w_hh"].toTensor();
    const std::int64_t L = tc.size(0), B = tc.size(1), H = tc.size(2);
    const auto f32 = tc.options();
    Tensor dg = at::empty({L, B, 4 * H}, f32);
    Tensor dh = at::zeros({B, H}, f32), dc = grads[1].contiguous().clone();
    for (std::int64_t t = L - 1; t >= 0; --t) {
      const std::int64_t s = t * B * H;
      lstm_bwd({fptr(gates) + 4 * s, fptr(cs) + s, fptr(tc) + s, fptr(dhs) + s, fptr(dh), fptr(dc), fptr(dg) + 4 * s},
               B, H);
      at::mm_out(dh, dg.select(0, t), w_hh);  // dh_{t-1} = dgates W_hh
    }
    Tensor dw = at::mm(dg.view({L * B, 4 * H}).t(), hs.slice(0, 0, L).reshape({L * B, H}));
    return {dg, ctx->needs_input_grad(1) ? dh : Tensor(), ctx->needs_input_grad(2) ? dc : Tensor(), dw};
  }
};

// [B, L, ...] <-> [L, B, ...]
Tensor time_major(const Tensor& x) { return x.transpose(0, 1).contiguous(); }

// relu(x W^T + b) over the last dimension, any leading shape
Tensor linear_relu(torch::nn::Linear& fc, const Tensor& x) { return at::relu(fc->forward(x)); }

// ---- the actor loss's critic: Q as a function of the action alone ----------------------------

// everything in the critic that does not depend on the evaluated action, detached
struct FrozenCritic {
  Tensor sc_obs;    // [N, I]  o_k W_sc,o^T + b_sc
  Tensor w_sc_act;  // [I, A]
  // per head: pre[h] = h_k W_1,h^T + b_1 [N, W1], w1_sc [W1, I], then the later layers
  std::vector<Tensor> pre, w1_sc;
  std::vector<std::vector<Tensor>> w, b;  // layers 1.. of each head
  bool both = true;
};

struct FrozenQ : public torch::autograd::Function<FrozenQ> {
  // act [N, A] -> min(Q1, Q2) (or Q1) [N, 1]
  static Tensor forward(AutogradContext* ctx, const Tensor& act, const FrozenCritic* k) {
    const Tensor sc = at::addmm(k->sc_obs, act, k->w_sc_act.t()).relu_();  // [N, I]
    const std::size_t heads = k->both ? 2 : 1;
    std::vector<Tensor> q(heads);
    for (std::size_t i = 0; i < heads; ++i) {
      std::vector<Tensor> acts;  // post-ReLU activations of the hidden layers
      acts.push_back(at::addmm(k->pre[i], sc, k->w1_sc[i].t()).relu_());
      const std::size_t nl = k->w[i].size();  // later layers; the last one is the output
      for (std::size_t l = 0; l + 1 < nl; ++l) {
        acts.push_back(at::addmm(k->b[i][l], acts.back(), k->w[i][l].t()).relu_());
      }
      q[i] = at::mv(acts.back(), k->w[i][nl - 1].view({-1})).unsqueeze(1) + k->b[i][nl - 1];  // [N, 1]
      ctx->saved_data["acts" + std::to_string(i)] = acts;
      ctx->saved_data["w" + std::to_string(i)] = k->w[i];
      ctx->saved_data["w1_sc" + std::to_string(i)] = k->w1_sc[i];
      ctx->saved_data["q" + std::to_string(i)] = q[i];
    }
    ctx->saved_data["sc"] = sc;
    ctx->saved_data["w_sc_act"] = k->w_sc_act;
    ctx->saved_data["heads"] = static_cast<std::int64_t>(heads);
    return heads == 2 ? at::min(q[0], q[1]) : q[0];
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const Tensor dm = grads[0].reshape({-1});  // [N]
    const auto heads = static_cast<std::size_t>(ctx->saved_data["heads"].toInt());
    const Tensor sc = ctx->saved_data["sc"].toTensor();
    Tensor dsc = at::zeros_like(sc);
    // at::min's gradient: the smaller head gets all of it, ties split it in halves
    Tensor share[2];
    if (heads == 2) {
      const Tensor q1 = ctx->saved_data["q0"].toTensor().reshape({-1});
      const Tensor q2 = ctx->saved_data["q1"].toTensor().reshape({-1});
      const Tensor tie = (q1 == q2).to(at::kFloat) * 0.5;
      share[0] = dm * ((q1 < q2).to(at::kFloat) + tie);
      share[1] = dm * ((q2 < q1).to(at::kFloat) + tie);
    } else {
      share[0] = dm;
    }
    for (std::size_t i = 0; i < heads; ++i) {
      const auto key = std::to_string(i);
      const auto acts = ctx->saved_data["acts" + key].toTensorVector();
      const auto w = ctx->saved_data["w" + key].toTensorVector();
      const Tensor w1_sc = ctx->saved_data["w1_sc" + key].toTensor();
      // only the rows this head's gradient reaches (its minimum positions, valid steps)
      const Tensor rows = share[i].nonzero().reshape({-1});
      if (rows.numel() == 0) continue;
      const Tensor dq = share[i].index_select(0, rows).unsqueeze(1);  // [n, 1]
      Tensor da = at::mm(dq, w.back());                               // [n, W_last_in]
      for (std::size_t l = acts.size(); l-- > 0;) {
        const Tensor dz = at::threshold_backward(da, acts[l].index_select(0, rows), 0.0);
        da = at::mm(dz, l > 0 ? w[l - 1] : w1_sc);
      }
      dsc.index_add_(0, rows, da);  // [n, I]
    }
    const Tensor dpre = at::threshold_backward(dsc, sc, 0.0);
    return {at::mm(dpre, ctx->saved_data["w_sc_act"].toTensor()), Tensor()};
  }
};

}  // namespace

// ---- FastRnn ---------------------------------------------------------------------------------

FastRnnImpl::FastRnnImpl(const FastRnnOptions& o) : o_(o) {
  const std::int64_t gh = gates() * o.hidden;
  weight_ih = register_parameter("weight_ih_l0", at::empty({gh, o.input}));
  weight_hh = register_parameter("weight_hh_l0", at::empty({gh, o.hidden}));
  bias_ih = register_parameter("bias_ih_l0", at::empty({gh}));
  bias_hh = register_parameter("bias_hh_l0", at::empty({gh}));
  torch::NoGradGuard no_grad;
  // pomdp-baselines: orthogonal weights (each whole matrix, as named_parameters() yields it),
  // zero biases
  torch::nn::init::orthogonal_(weight_ih);
  torch::nn::init::orthogonal_(weight_hh);
  bias_ih.zero_();
  bias_hh.zero_();
}

Tensor FastRnnImpl::forward(const Tensor& x, RnnState* state) {
  const std::int64_t L = x.size(0), B = x.size(1), H = o_.hidden, G = gates();
  CAERL_CHECK(x.dim() == 3 && x.size(2) == o_.input, "FastRnn: expected input [L, B, ", o_.input, "], got ", x.sizes());
  const Tensor x2 = x.reshape({L * B, o_.input});
  const bool have = state != nullptr && state->h.defined();
  const Tensor h0 = have ? state->h : at::zeros({B, H}, x.options());
  if (o_.cell == RnnCell::kGru) {
    const Tensor gi = at::addmm(bias_ih, x2, weight_ih.t()).view({L, B, G * H});
    Tensor hs = GruRecurrence::apply(gi, h0, weight_hh, bias_hh)[0];
    if (state) state->h = hs.select(0, L - 1).clone();
    return hs;
  }
  const Tensor gi = at::addmm(bias_ih + bias_hh, x2, weight_ih.t()).view({L, B, G * H});
  const Tensor c0 = have && state->c.defined() ? state->c : at::zeros({B, H}, x.options());
  auto out = LstmRecurrence::apply(gi, h0, c0, weight_hh);
  if (state) {
    state->h = out[0].select(0, L - 1).clone();
    state->c = out[1].clone();
  }
  return out[0];
}

// ---- heads, memory ---------------------------------------------------------------------------

namespace {
Tensor output_layer(torch::nn::Linear& fc, const Tensor& x) {
  // a 1-3 wide output layer as matrix-vector products: OpenBLAS' sgemm runs [N, 256] x [256, 1]
  // at ~6 GFLOP/s, its sgemv 5x faster (forward and the weight gradient)
  const std::int64_t out = fc->weight.size(0);
  if (out > 4) return at::addmm(fc->bias, x, fc->weight.t());
  if (out == 1) return at::mv(x, fc->weight.view({-1})).unsqueeze(1) + fc->bias;
  std::vector<Tensor> cols;
  for (std::int64_t i = 0; i < out; ++i) cols.push_back(at::mv(x, fc->weight.select(0, i)));
  return at::stack(cols, 1) + fc->bias;  // [N, out]
}
}  // namespace

RmfHeadImpl::RmfHeadImpl(std::int64_t in, const std::vector<std::int64_t>& hidden, std::int64_t out, double last_init) {
  torch::NoGradGuard no_grad;
  std::int64_t width = in;
  std::size_t k = 0;
  for (std::int64_t h : hidden) {
    auto fc = register_module("fc" + std::to_string(k++), torch::nn::Linear(width, h));
    // torchkit's fanin_init: bound 1 / sqrt(weight.size(0)) (= out_features of nn.Linear)
    const double bound = 1.0 / std::sqrt(static_cast<double>(fc->weight.size(0)));
    fc->weight.uniform_(-bound, bound);
    fc->bias.fill_(0.1);
    layers.push_back(fc);
    width = h;
  }
  auto last = register_module("fc" + std::to_string(k), torch::nn::Linear(width, out));
  last->weight.uniform_(-last_init, last_init);
  last->bias.uniform_(-last_init, last_init);
  layers.push_back(last);
}

Tensor RmfHeadImpl::forward(Tensor x) {
  // [..., in] -> [N, in] for the matmuls
  const auto lead = x.sizes().vec();
  x = x.reshape({-1, x.size(-1)});
  for (std::size_t i = 0; i + 1 < layers.size(); ++i) {
    x = at::addmm(layers[i]->bias, x, layers[i]->weight.t()).relu_();
  }
  x = output_layer(layers.back(), x);
  std::vector<std::int64_t> shape(lead.begin(), lead.end() - 1);
  shape.push_back(x.size(1));
  return x.view(shape);
}

RmfMemoryImpl::RmfMemoryImpl(const RmfOptions& o) {
  // embedders: Linear + ReLU, PyTorch's default Linear init (pomdp-baselines' FeatureExtractor)
  if (o.action_embed > 0) {
    act_emb_ = register_module("action_embedder", torch::nn::Linear(o.act_dim, o.action_embed));
  }
  if (o.reward_embed > 0) {
    rew_emb_ = register_module("reward_embedder", torch::nn::Linear(1, o.reward_embed));
  }
  obs_emb_ = register_module("observ_embedder", torch::nn::Linear(o.obs_dim, o.obs_embed));
  rnn = register_module("rnn", FastRnn(FastRnnOptions{o.cell, o.rnn_input(), o.hidden}));
}

Tensor RmfMemoryImpl::forward(const Tensor& obs, const Tensor& prev_act, const Tensor& prev_reward, RnnState* state) {
  // concat(emb(a_{k-1}), emb(r_{k-1}), emb(o_k)): [L, B, I]
  std::vector<Tensor> in;
  if (act_emb_) in.push_back(linear_relu(act_emb_, prev_act));
  if (rew_emb_) in.push_back(linear_relu(rew_emb_, prev_reward));
  in.push_back(linear_relu(obs_emb_, obs));
  return rnn->forward(in.size() == 1 ? in[0] : at::cat(in, -1), state);  // [L, B, H]
}

// ---- actor -----------------------------------------------------------------------------------

RmfActorImpl::RmfActorImpl(const RmfOptions& o) : o_(o) {
  memory_ = register_module("memory", RmfMemory(o));
  shortcut_ = register_module("current_observ_embedder", torch::nn::Linear(o.obs_dim, o.shortcut));
  policy_ = register_module("policy", RmfHead(o.hidden + o.shortcut, o.heads, o.act_dim, 1e-3));
}

Tensor RmfActorImpl::head(const Tensor& h, const Tensor& obs) {
  // pi(h_k, shortcut(o_k)) = tanh(MLP(concat(h_k, relu(W o_k + b))))
  return at::tanh(policy_->forward(at::cat({h, linear_relu(shortcut_, obs)}, -1)));
}

Tensor RmfActorImpl::forward(const Tensor& obs, const Tensor& prev_act, const Tensor& prev_reward, std::int64_t from) {
  const Tensor o = time_major(obs);                                                     // [L, B, D]
  const Tensor h = memory_->forward(o, time_major(prev_act), time_major(prev_reward));  // [L, B, H]
  const std::int64_t L = o.size(0);
  return head(h.slice(0, from, L), o.slice(0, from, L)).transpose(0, 1);  // [B, L - from, A]
}

Tensor RmfActorImpl::step(const Tensor& obs, const Tensor& prev_act, const Tensor& prev_reward, RnnState& state) {
  const Tensor o = obs.unsqueeze(0);  // [1, B, D]
  const Tensor h = memory_->forward(o, prev_act.unsqueeze(0), prev_reward.unsqueeze(0), &state);
  return head(h, o).squeeze(0);  // [B, A]
}

void RmfActorImpl::advance(const Tensor& obs, const Tensor& prev_act, const Tensor& prev_reward, RnnState& state) {
  memory_->forward(obs.unsqueeze(0), prev_act.unsqueeze(0), prev_reward.unsqueeze(0), &state);
}

RnnState RmfActorImpl::initial_state(std::int64_t batch) const {
  RnnState s;
  s.h = at::zeros({batch, o_.hidden});
  if (o_.cell == RnnCell::kLstm) s.c = at::zeros({batch, o_.hidden});
  return s;
}

// ---- critic ----------------------------------------------------------------------------------

RmfCriticImpl::RmfCriticImpl(const RmfOptions& o) : o_(o) {
  memory_ = register_module("memory", RmfMemory(o));
  // the current (o_k, a_k) branch, as wide as the RNN input
  shortcut_ = register_module("current_shortcut_embedder", torch::nn::Linear(o.obs_dim + o.act_dim, o.rnn_input()));
  q1_ = register_module("qf1", RmfHead(o.hidden + o.rnn_input(), o.heads, 1, 3e-3));
  q2_ = register_module("qf2", RmfHead(o.hidden + o.rnn_input(), o.heads, 1, 3e-3));
}

std::pair<Tensor, Tensor> RmfCriticImpl::forward(const Tensor& obs, const Tensor& prev_act, const Tensor& prev_reward,
                                                 const Tensor& act, std::int64_t from) {
  const Tensor o = time_major(obs);                                                     // [L, B, D]
  const Tensor h = memory_->forward(o, time_major(prev_act), time_major(prev_reward));  // [L, B, H]
  const std::int64_t L = o.size(0);
  const Tensor sc = linear_relu(shortcut_, at::cat({o.slice(0, from, L), time_major(act)}, -1));
  const Tensor x = at::cat({h.slice(0, from, L), sc}, -1);  // [L - from, B, H + I]
  return {q1_->forward(x).transpose(0, 1), q2_->forward(x).transpose(0, 1)};
}

Tensor RmfCriticImpl::frozen_q(const Tensor& obs, const Tensor& prev_act, const Tensor& prev_reward, const Tensor& act,
                               bool min_of_both) {
  const std::int64_t B = obs.size(0), L = obs.size(1), D = o_.obs_dim, H = o_.hidden;
  const std::int64_t N = L * B;
  FrozenCritic k;
  k.both = min_of_both;
  {
    torch::NoGradGuard no_grad;
    const Tensor o = time_major(obs);
    const Tensor h = memory_->forward(o, time_major(prev_act), time_major(prev_reward)).reshape({N, H});
    const Tensor w_sc = shortcut_->weight.detach();  // [I, D + A]
    k.sc_obs = at::addmm(shortcut_->bias.detach(), o.reshape({N, D}), w_sc.slice(1, 0, D).t());
    k.w_sc_act = w_sc.slice(1, D, w_sc.size(1)).contiguous();
    for (RmfHead* q : {&q1_, &q2_}) {
      if (!min_of_both && q == &q2_) break;
      const auto& layers = (*q)->layers;
      const Tensor w1 = layers[0]->weight.detach();  // [W1, H + I]
      k.pre.push_back(at::addmm(layers[0]->bias.detach(), h, w1.slice(1, 0, H).t()));
      k.w1_sc.push_back(w1.slice(1, H, w1.size(1)).contiguous());
      std::vector<Tensor> w, b;
      for (std::size_t l = 1; l < layers.size(); ++l) {
        w.push_back(layers[l]->weight.detach());
        b.push_back(layers[l]->bias.detach());
      }
      k.w.push_back(w);
      k.b.push_back(b);
    }
  }
  const Tensor a = act.transpose(0, 1).reshape({N, o_.act_dim});  // [L * B, A]
  return FrozenQ::apply(a, &k).view({L, B, 1}).transpose(0, 1);   // [B, L, 1]
}

std::int64_t RmfCriticImpl::single_critic_params() const {
  return count_params(*memory_) + count_params(*shortcut_) + count_params(*q1_);
}

}  // namespace caerl::nets
