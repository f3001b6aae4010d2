#include "nets/cae.h"

#include <ATen/ops/cat.h>
#include <ATen/ops/constant_pad_nd.h>
#include <ATen/ops/linear.h>
#include <ATen/ops/stack.h>
#include <ATen/ops/zeros.h>
#include <torch/types.h>
#include <torch/autograd.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/nn/init.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace caerl::nets {

// ---------------------------------------------------------------------------------------------
// self-attention

SelfAttentionImpl::SelfAttentionImpl(std::int64_t channels, std::int64_t heads)
    : channels_(channels), heads_(heads) {
  CAERL_CHECK(channels % heads == 0, "CAE encoder: channels (", channels,
              ") must be divisible by heads (", heads, ")");
  in_proj_weight = register_parameter("in_proj_weight", torch::empty({3 * channels, channels}));
  in_proj_bias = register_parameter("in_proj_bias", torch::zeros({3 * channels}));
  out_proj_weight = register_parameter("out_proj_weight", torch::empty({channels, channels}));
  out_proj_bias = register_parameter("out_proj_bias", torch::zeros({channels}));
  // as torch::nn::MultiheadAttention: xavier-uniform in-projection, Linear-style out-projection
  torch::nn::init::xavier_uniform_(in_proj_weight);
  torch::nn::init::kaiming_uniform_(out_proj_weight, std::sqrt(5.0));
}

namespace {

// Scaled dot-product attention over many tiny matrices (B * H of [L, dh], L <= ~100), as one
// custom autograd function with plain loops: LibTorch 1.13's CPU bmm runs one small GEMM (with
// select/as_strided dispatch overhead) per matrix, which made attention ~10x slower than its
// arithmetic. Input: the packed projection qkv [B, L, 3C] (q, k, v side by side, C = H * dh,
// head h = channels h*dh .. h*dh+dh-1), so there are no slices, permutes or copies around it;
// mask [B, L] additive (0 or -1e9) or undefined. Output [B, L, C].
template <int DH>  // DH > 0: head size known at compile time (vectorised); 0: runtime dh
struct AttentionKernel {
  static void forward(const float* QKV, const float* M, float* O, float* P, std::int64_t B,
                      std::int64_t L, std::int64_t C, std::int64_t H, std::int64_t dh_rt) {
    const std::int64_t dh = DH > 0 ? DH : dh_rt, S = 3 * C;
    const float scale = 1.0f / std::sqrt(static_cast<float>(dh));
    for (std::int64_t b = 0; b < B; ++b) {
      const float* m = M ? M + b * L : nullptr;
      for (std::int64_t h = 0; h < H; ++h) {
        const float* Qb = QKV + b * L * S + h * dh;
        const float* Kb = Qb + C;
        const float* Vb = Qb + 2 * C;
        float* Ob = O + b * L * C + h * dh;
        for (std::int64_t i = 0; i < L; ++i) {
          float* pi = P + ((b * H + h) * L + i) * L;
          const float* qi = Qb + i * S;
          float mx = -std::numeric_limits<float>::infinity();
          for (std::int64_t j = 0; j < L; ++j) {
            const float* kj = Kb + j * S;
            float s = 0.0f;
            for (std::int64_t e = 0; e < dh; ++e) s += qi[e] * kj[e];
            s = s * scale + (m ? m[j] : 0.0f);
            pi[j] = s;
            mx = std::max(mx, s);
          }
          float sum = 0.0f;
          for (std::int64_t j = 0; j < L; ++j) {
            pi[j] = std::exp(pi[j] - mx);
            sum += pi[j];
          }
          const float inv = 1.0f / sum;
          float acc[DH > 0 ? static_cast<std::size_t>(DH) : 64u] = {};
          float* oi = Ob + i * C;
          if (DH == 0) std::fill(oi, oi + dh, 0.0f);
          for (std::int64_t j = 0; j < L; ++j) {
            pi[j] *= inv;
            const float pj = pi[j];
            const float* vj = Vb + j * S;
            if (DH > 0) {
              for (std::int64_t e = 0; e < dh; ++e) acc[e] += pj * vj[e];
            } else {
              for (std::int64_t e = 0; e < dh; ++e) oi[e] += pj * vj[e];
            }
          }
          if (DH > 0) std::copy(acc, acc + dh, oi);
        }
      }
    }
  }

  static void backward(const float* QKV, const float* P, const float* G, float* D, std::int64_t B,
                       std::int64_t L, std::int64_t C, std::int64_t H, std::int64_t dh_rt,
                       float* dp) {
    const std::int64_t dh = DH > 0 ? DH : dh_rt, S = 3 * C;
    const float scale = 1.0f / std::sqrt(static_cast<float>(dh));
    for (std::int64_t b = 0; b < B; ++b) {
      for (std::int64_t h = 0; h < H; ++h) {
        const std::int64_t off = b * L * S + h * dh;
        const float* Qb = QKV + off;
        const float* Kb = Qb + C;
        const float* Vb = Qb + 2 * C;
        float* DQb = D + off;
        float* DKb = DQb + C;
        float* DVb = DQb + 2 * C;
        const float* Gb = G + b * L * C + h * dh;
        for (std::int64_t i = 0; i < L; ++i) {
          const float* pi = P + ((b * H + h) * L + i) * L;
          const float* gi = Gb + i * C;
          const float* qi = Qb + i * S;
          float rowsum = 0.0f;
          for (std::int64_t j = 0; j < L; ++j) {
            const float* vj = Vb + j * S;
            float* dvj = DVb + j * S;
            const float pij = pi[j];
            float d = 0.0f;
            for (std::int64_t e = 0; e < dh; ++e) {
              d += gi[e] * vj[e];
              dvj[e] += pij * gi[e];
            }
            dp[j] = d;
            rowsum += pij * d;
          }
          float* dqi = DQb + i * S;
          for (std::int64_t j = 0; j < L; ++j) {
            const float ds = pi[j] * (dp[j] - rowsum) * scale;
            const float* kj = Kb + j * S;
            float* dkj = DKb + j * S;
            for (std::int64_t e = 0; e < dh; ++e) {
              dqi[e] += ds * kj[e];
              dkj[e] += ds * qi[e];
            }
          }
        }
      }
    }
  }
};

struct AttentionFn : public torch::autograd::Function<AttentionFn> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& qkv_in,
                               const torch::Tensor& mask_in, std::int64_t heads) {
    const auto qkv = qkv_in.contiguous();
    const auto B = qkv.size(0), L = qkv.size(1), C = qkv.size(2) / 3, dh = C / heads;
    auto o = torch::empty({B, L, C}, qkv.options());
    auto p = torch::empty({B, heads, L, L}, qkv.options());
    const torch::Tensor mask = mask_in.defined() ? mask_in.contiguous() : mask_in;
    const float* M = mask.defined() ? mask.data_ptr<float>() : nullptr;
    if (dh == 8) {
      AttentionKernel<8>::forward(qkv.data_ptr<float>(), M, o.data_ptr<float>(), p.data_ptr<float>(), B, L, C, heads, dh);
    } else {
      CAERL_CHECK(dh <= 64, "attention: head size ", dh, " > 64 not supported");
      AttentionKernel<0>::forward(qkv.data_ptr<float>(), M, o.data_ptr<float>(), p.data_ptr<float>(), B, L, C, heads, dh);
    }
    ctx->save_for_backward({qkv, p});
    ctx->saved_data["heads"] = heads;
    return o;
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &qkv = saved[0], &p = saved[1];
    const auto go = grads[0].contiguous();
    const std::int64_t H = ctx->saved_data["heads"].toInt();
    const auto B = qkv.size(0), L = qkv.size(1), C = qkv.size(2) / 3, dh = C / H;
    auto d = torch::zeros_like(qkv);
    std::vector<float> dp(static_cast<std::size_t>(L));
    if (dh == 8) {
      AttentionKernel<8>::backward(qkv.data_ptr<float>(), p.data_ptr<float>(), go.data_ptr<float>(),
                                   d.data_ptr<float>(), B, L, C, H, dh, dp.data());
    } else {
      AttentionKernel<0>::backward(qkv.data_ptr<float>(), p.data_ptr<float>(), go.data_ptr<float>(),
                                   d.data_ptr<float>(), B, L, C, H, dh, dp.data());
    }
    return {d, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor packed_attention(const torch::Tensor& qkv, const torch::Tensor& key_mask, std::int64_t heads) {
  return AttentionFn::apply(qkv, key_mask, heads);
}

torch::Tensor SelfAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& key_mask) {
  // one matmul for q, k, v side by side: [B, L, 3C]
  const auto qkv = at::linear(x, in_proj_weight, in_proj_bias);
  const auto o = packed_attention(qkv, key_mask, heads_);  // [B, L, C]
  return at::linear(o, out_proj_weight, out_proj_bias);
}

// ---------------------------------------------------------------------------------------------
// encoder

namespace {
std::int64_t tokens_of(const CaeEncoderOptions& o) { return o.grid_tokens ? o.steps * o.features : o.steps; }

torch::Tensor uniform_param(torch::nn::Module& m, const std::string& name, at::IntArrayRef shape,
                            double fan_in) {
  const double bound = 1.0 / std::sqrt(fan_in);
  return m.register_parameter(name, torch::empty(shape).uniform_(-bound, bound));
}
}  // namespace

CaeEncoderImpl::CaeEncoderImpl(const CaeEncoderOptions& o) : o_(o) {
  CAERL_CHECK(o.kernel_time >= 1 && o.kernel_feature >= 1, "CAE encoder: kernels must be >= 1");
  const auto C = o.channels;
  // Conv2d's default init: U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases
  time_weight_ = uniform_param(*this, "time_weight", {C, o.kernel_time}, static_cast<double>(o.kernel_time));
  time_bias_ = uniform_param(*this, "time_bias", {C}, static_cast<double>(o.kernel_time));
  feature_weight_ = uniform_param(*this, "feature_weight", {o.kernel_feature, C}, static_cast<double>(o.kernel_feature));
  feature_bias_ = uniform_param(*this, "feature_bias", {C}, static_cast<double>(o.kernel_feature));
  pointwise_ = register_module("pointwise", torch::nn::Linear(C, C));
  // inside_[d][k] = 1 when feature position d + k - pf lies in the grid (zero padding elsewhere)
  std::vector<float> inside(static_cast<std::size_t>(o.features * o.kernel_feature), 0.0f);
  const auto pf = (o.kernel_feature - 1) / 2;
  for (std::int64_t d = 0; d < o.features; ++d) {
    for (std::int64_t k = 0; k < o.kernel_feature; ++k) {
      const auto e = d + k - pf;
      if (e >= 0 && e < o.features) inside[static_cast<std::size_t>(d * o.kernel_feature + k)] = 1.0f;
    }
  }
  inside_ = register_buffer("inside", torch::tensor(inside).view({o.features, o.kernel_feature}));
  if (o.positional) {
    positional_ = register_parameter("positional", torch::empty({tokens_of(o), C}).normal_(0.0, 0.02));
  }
  for (std::int64_t i = 0; i < o.attention_layers; ++i) {
    attention_.push_back(register_module("attention" + std::to_string(i), SelfAttention(C, o.heads)));
    attention_norm_.push_back(register_module(
        "attention_norm" + std::to_string(i), torch::nn::LayerNorm(torch::nn::LayerNormOptions({C}))));
  }
  project_ = register_module("project", torch::nn::Linear(C, o.out));
  out_norm_ = register_module("out_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.out})));
}

torch::Tensor CaeEncoderImpl::conv_features(const torch::Tensor& x) {
  const auto T = x.size(1), D = x.size(2), C = o_.channels;
  CAERL_CHECK(T == o_.steps && D == o_.features, "CAE encoder: expected [B, ", o_.steps, ", ",
              o_.features, "], got [B, ", T, ", ", D, "]");
  const auto kt = o_.kernel_time, kf = o_.kernel_feature;
  const auto pt = (kt - 1) / 2, pf = (kf - 1) / 2;

  // 1. depthwise-separable convolution on the T x D grid, "same" zero padding:
  //      h = depthwise conv along time, 1 -> C channels (kernel kt x 1: each filter sees one column)
  //      y = depthwise conv along the features, per channel (kernel 1 x kf: one row), of h
  //      z = ReLU(pointwise 1 x 1 conv mixing channels, of y)
  //    The three are linear before the ReLU, so they are evaluated exactly as one matmul of the
  //    kt x kf input patches with the composed kernel Wp diag(wf_k * wt_j) (same parameters, same
  //    function, one kernel instead of a dozen; checked against the layer-by-layer form in tests).
  std::vector<torch::Tensor> patches;  // [B, T, D] each, input data (no gradient)
  {
    const auto xp = at::constant_pad_nd(x, {pf, kf - 1 - pf, pt, kt - 1 - pt});  // [B, T+kt-1, D+kf-1]
    for (std::int64_t j = 0; j < kt; ++j) {
      for (std::int64_t k = 0; k < kf; ++k) patches.push_back(xp.slice(1, j, j + T).slice(2, k, k + D));
    }
  }
  const auto P = at::stack(patches, -1);  // [B, T, D, kt * kf], index j * kf + k
  // composed kernel: A[c', j*kf+k] = sum_c Wp[c', c] wf[k, c] wt[c, j]
  const auto K = (time_weight_.unsqueeze(2) * feature_weight_.t().unsqueeze(1)).reshape({C, kt * kf});
  const auto A = pointwise_->weight.matmul(K);  // [C, kt * kf]
  // bias: h's bias reaches y only where the feature-shifted position is inside the grid
  const auto y_bias = inside_.matmul(feature_weight_ * time_bias_) + feature_bias_;  // [D, C]
  const auto z_bias = at::linear(y_bias, pointwise_->weight, pointwise_->bias);     // [D, C]
  return (at::linear(P, A) + z_bias).relu();  // [B, T, D, C]
}

torch::Tensor CaeEncoderImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  const auto B = x.size(0), T = x.size(1), D = x.size(2), C = o_.channels;
  const auto z = conv_features(x);  // [B, T, D, C]

  // tokens: every grid cell (both axes) or one per time step. [B, L, C]
  torch::Tensor tokens, valid;  // valid [B, L]
  if (o_.grid_tokens) {
    tokens = z.reshape({B, T * D, C});
    valid = mask.unsqueeze(2).expand({B, T, D}).reshape({B, T * D});
  } else {
    tokens = z.mean(2);
    valid = mask;
  }
  if (o_.positional) tokens = tokens + positional_;

  // 2. multi-head self-attention across all tokens, residual + LayerNorm; padded steps are
  //    masked out as keys
  const auto key_mask = (1.0 - valid) * -1e9;  // [B, L]
  for (std::size_t i = 0; i < attention_.size(); ++i) {
    tokens = attention_norm_[i]->forward(tokens + attention_[i]->forward(tokens, key_mask));
  }

  // 3. pooling over the valid tokens, then Linear + LayerNorm: the compact history feature
  torch::Tensor pooled;
  const auto w = valid.unsqueeze(2);  // [B, L, 1]
  if (o_.max_pooling) {
    pooled = std::get<0>((tokens + (1.0 - w) * -1e9).max(1));
  } else {
    pooled = (tokens * w).sum(1) / w.sum(1).clamp_min(1.0);
  }
  return out_norm_->forward(project_->forward(pooled));  // [B, F]
}

// ---------------------------------------------------------------------------------------------
// actor and critics

namespace {
CaeEncoderOptions stream(CaeEncoderOptions e, std::int64_t steps, std::int64_t features) {
  e.steps = steps;
  e.features = features;
  return e;
}
torch::nn::LayerNorm layer_norm(std::int64_t n) { return torch::nn::LayerNorm(torch::nn::LayerNormOptions({n})); }
}  // namespace

CaeActor::CaeActor(const CaeNetOptions& o) : o_(o) {
  const auto W = o.history + 1, F = o.encoder.out;
  const auto enc_features = o.variant == 1 ? o.obs_dim + o.act_dim : o.obs_dim;
  encoder_ = register_module("encoder", CaeEncoder(stream(o.encoder, W, enc_features)));
  norm_ = register_module("norm", layer_norm(F + o.obs_dim));
  const auto out = o.variant == 2 ? W * o.act_dim : o.act_dim;
  mlp_ = register_module("mlp", Mlp(MlpOptions{F + o.obs_dim, o.hidden, out}));
}

torch::Tensor CaeActor::all_actions(const torch::Tensor& obs, const torch::Tensor& past_act,
                                    const torch::Tensor& mask) {
  const auto B = obs.size(0), W = obs.size(1);
  torch::Tensor x = obs;  // [B, W, D]
  if (o_.variant == 1) {
    // observation-action history; the current action is unknown: zeros at position W - 1
    x = at::cat({obs, at::cat({past_act, at::zeros({B, 1, o_.act_dim}, obs.options())}, 1)}, 2);
  }
  const auto feat = encoder_->forward(x, mask);                          // [B, F]
  const auto current = obs.select(1, W - 1);                             // o_t [B, D]
  const auto out = mlp_->forward(norm_->forward(at::cat({feat, current}, 1))).tanh();
  return o_.variant == 2 ? out.view({B, W, o_.act_dim}) : out.unsqueeze(1);  // [B, W or 1, A]
}

torch::Tensor CaeActor::forward(const torch::Tensor& obs, const torch::Tensor& past_act,
                                const torch::Tensor& mask) {
  const auto all = all_actions(obs, past_act, mask);
  return all.select(1, all.size(1) - 1);  // a_t [B, A]
}

torch::Tensor CaeActor::policy_window(const torch::Tensor& obs, const torch::Tensor& past_act,
                                      const torch::Tensor& mask, const torch::Tensor& last_noise) {
  if (o_.variant != 2) return ActorBase::policy_window(obs, past_act, mask, last_noise);
  // variant 2: the actor generates the whole window; noise on the action it takes
  auto all = all_actions(obs, past_act, mask);  // [B, W, A]
  if (!last_noise.defined()) return all;
  const auto W = all.size(1);
  const auto last = (all.select(1, W - 1) + last_noise).clamp(-1.0, 1.0);
  return at::cat({all.slice(1, 0, W - 1), last.unsqueeze(1)}, 1);
}

torch::Tensor CaeActor::replay_window(const torch::Tensor& obs, const torch::Tensor& act,
                                      const torch::Tensor& mask) {
  if (o_.variant != 2) return act;
  // variant 2: history actions generated by the actor, the stored a_t last
  const auto W = act.size(1);
  const auto all = all_actions(obs, act.slice(1, 0, W - 1), mask);
  return at::cat({all.slice(1, 0, W - 1), act.slice(1, W - 1, W)}, 1);
}

std::int64_t CaeActor::encoder_params() const { return count_params(*encoder_); }

CaeCriticImpl::CaeCriticImpl(const CaeNetOptions& o) : o_(o) {
  const auto W = o.history + 1, F = o.encoder.out;
  std::int64_t in = F;
  if (o.variant == 1) {
    obs_encoder_ = register_module("encoder", CaeEncoder(stream(o.encoder, W, o.obs_dim + o.act_dim)));
    in += o.act_dim;  // a_t
  } else {
    obs_encoder_ = register_module("obs_encoder", CaeEncoder(stream(o.encoder, W, o.obs_dim)));
    if (o.variant == 0 && o.action_history) {
      act_encoder_ = register_module("act_encoder", CaeEncoder(stream(o.encoder, W, o.act_dim)));
      in += F + o.act_dim;  // CAE_act(ā_t), a_t
    } else if (o.variant == 2) {
      in += W * o.act_dim;  // the whole action window, no action encoder
    } else {
      in += o.act_dim;  // a_t only (CAE-TD3-FO, variant 3)
    }
  }
  norm_ = register_module("norm", layer_norm(in));
  mlp_ = register_module("mlp", Mlp(MlpOptions{in, o.hidden, 1}));
}

torch::Tensor CaeCriticImpl::forward(const torch::Tensor& obs, const torch::Tensor& act,
                                     const torch::Tensor& mask) {
  const auto B = obs.size(0), W = obs.size(1);
  const auto a_t = act.select(1, W - 1);  // [B, A]
  std::vector<torch::Tensor> parts;
  if (o_.variant == 1) {
    parts = {obs_encoder_->forward(at::cat({obs, act}, 2), mask), a_t};
  } else {
    parts.push_back(obs_encoder_->forward(obs, mask));
    if (act_encoder_) {
      parts.push_back(act_encoder_->forward(act, mask));
      parts.push_back(a_t);
    } else if (o_.variant == 2) {
      parts.push_back(act.reshape({B, W * o_.act_dim}));
    } else {
      parts.push_back(a_t);
    }
  }
  return mlp_->forward(norm_->forward(at::cat(parts, 1)));  // [B, 1]
}

CaeTwinCritic::CaeTwinCritic(const CaeNetOptions& o) {
  q1_ = register_module("q1", CaeCritic(o));
  q2_ = register_module("q2", CaeCritic(o));
}

std::pair<torch::Tensor, torch::Tensor> CaeTwinCritic::forward(const torch::Tensor& obs,
                                                               const torch::Tensor& act,
                                                               const torch::Tensor& mask) {
  return {q1_->forward(obs, act, mask), q2_->forward(obs, act, mask)};
}

torch::Tensor CaeTwinCritic::q1(const torch::Tensor& obs, const torch::Tensor& act,
                                const torch::Tensor& mask) {
  return q1_->forward(obs, act, mask);
}

std::int64_t CaeTwinCritic::single_critic_params() const { return count_params(*q1_); }

}  // namespace caerl::nets
