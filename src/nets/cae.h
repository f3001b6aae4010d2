// The CAE history encoder of CAE-TD3 (paper Sec. III.B, IV.A-B, Fig. 3) and the CAE-TD3 actor and
// twin critic (Fig. 1; eqs. (1)-(4)), with the appendix variants. docs/algorithms/cae_td3.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/normalization.h>

#include "nets/mlp.h"
#include "nets/policy.h"

namespace caerl::nets {

struct CaeEncoderOptions {
  std::int64_t steps = 4;      // T = N + 1
  std::int64_t features = 5;   // D: feature size of the stream
  std::int64_t channels = 32;  // C
  std::int64_t kernel_time = 3;
  std::int64_t kernel_feature = 3;
  std::int64_t heads = 4;
  std::int64_t attention_layers = 1;
  bool grid_tokens = true;   // T*D tokens; false: T tokens (features averaged)
  bool positional = true;    // learned positional embedding
  bool max_pooling = false;  // mean (default) or max over valid tokens
  std::int64_t out = 64;     // F
};

// Multi-head self-attention, batch-first, with a key mask. Parameters are laid out like
// torch::nn::MultiheadAttention's (in_proj_weight [3C, C], in_proj_bias, out_proj) so that a test
// can compare it with the stock module, which LibTorch 1.13 runs slowly at these shapes.
class SelfAttentionImpl : public torch::nn::Module {
 public:
  SelfAttentionImpl(std::int64_t channels, std::int64_t heads);
  // x [B, L, C], additive key mask [B, L] (0 or -1e9; undefined: none) -> [B, L, C]
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& key_mask);
  torch::Tensor in_proj_weight, in_proj_bias, out_proj_weight, out_proj_bias;
  // while set, every forward appends its attention weights [B, heads, L, L] (no gradient)
  void record_weights(std::vector<torch::Tensor>* sink) { sink_ = sink; }
  std::int64_t heads() const { return heads_; }

 private:
  std::int64_t channels_, heads_;
  std::vector<torch::Tensor>* sink_ = nullptr;
};

// per head h (channels h*dh .. h*dh+dh-1): softmax(q k^T / sqrt(dh) + mask) v, for the packed
// projection qkv [B, L, 3C] and an additive key mask [B, L] (or undefined) -> [B, L, C];
// hand-written forward and backward (cae.cpp)
torch::Tensor packed_attention(const torch::Tensor& qkv, const torch::Tensor& key_mask, std::int64_t heads);
TORCH_MODULE(SelfAttention);

// LayerNorm(x + a) over the last dimension, for x, a [B, L, C] and the LayerNorm's weight and
// bias [C]: the residual connection and the normalisation in one hand-written forward and backward
// (cae.cpp)
torch::Tensor residual_layer_norm(const torch::Tensor& x, const torch::Tensor& a, const torch::Tensor& weight,
                                  const torch::Tensor& bias, double eps);

class CaeEncoderImpl : public torch::nn::Module {
 public:
  explicit CaeEncoderImpl(const CaeEncoderOptions& o);
  // x [B, T, D] (oldest first, zeros where mask is 0), mask [B, T] -> feature [B, F]
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);
  // step 1 alone: the depthwise-separable convolution + ReLU, x [B, T, D] -> [B, T, D, C]
  torch::Tensor conv_features(const torch::Tensor& x);
  const CaeEncoderOptions& options() const { return o_; }
  // the first attention layer's weights [B, heads, L, L] of every forward while set (null: off)
  void record_attention(std::vector<torch::Tensor>* sink);

 private:
  CaeEncoderOptions o_;
  // depthwise-separable convolution on the T x D grid (channels last)
  torch::Tensor time_weight_, time_bias_;        // [C, kt], [C]: 1 -> C, kernel kt x 1
  torch::Tensor feature_weight_, feature_bias_;  // [kf, C], [C]: depthwise, kernel 1 x kf
  torch::nn::Linear pointwise_{nullptr};         // C -> C (1 x 1)
  torch::Tensor inside_;                         // [D, kf] zero-padding indicator (buffer)
  torch::Tensor patch_index_;                    // [T * D * kt * kf] gather index of the patches (not a buffer)
  torch::Tensor positional_;                     // [L, C]
  std::vector<SelfAttention> attention_;
  std::vector<torch::nn::LayerNorm> attention_norm_;
  torch::nn::Linear project_{nullptr};  // C -> F after pooling
  torch::nn::LayerNorm out_norm_{nullptr};
};
TORCH_MODULE(CaeEncoder);

struct CaeNetOptions {
  std::int64_t obs_dim = 0;
  std::int64_t act_dim = 0;
  std::int64_t history = 3;  // N
  std::vector<std::int64_t> hidden = {256, 256};
  CaeEncoderOptions encoder;   // steps/features are set per stream
  bool action_history = true;  // critics encode ā_t (false: CAE-TD3-FO and variant 3)
  int variant = 0;
};

// a_t = MLP(LayerNorm([CAE_obs(s̄_t), o_t])), eq. (1). Variant 1 encodes the concatenated
// observation-action history; variant 2 emits all N + 1 actions.
class CaeActor : public ActorBase {
 public:
  explicit CaeActor(const CaeNetOptions& o);
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask) override;
  torch::Tensor policy_window(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask,
                              const torch::Tensor& last_noise) override;
  torch::Tensor replay_window(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) override;
  std::int64_t encoder_params() const;
  CaeEncoderImpl* observation_encoder() override { return encoder_.get(); }

 private:
  // variant 2: all N + 1 actions [B, W, A]
  torch::Tensor all_actions(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask);
  CaeNetOptions o_;
  CaeEncoder encoder_{nullptr};
  torch::nn::LayerNorm norm_{nullptr};
  Mlp mlp_{nullptr};
};

// one critic: Q = MLP(LayerNorm([CAE_obs(s̄_t), CAE_act(ā_t), a_t])), eq. (2)
class CaeCriticImpl : public torch::nn::Module {
 public:
  explicit CaeCriticImpl(const CaeNetOptions& o);
  // obs [B, W, D], act [B, W, A], mask [B, W] -> [B, 1]; obs_grad false: the observation
  // encoder's output carries no gradient (the actor loss, which needs d/d act only)
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask,
                        bool obs_grad = true);

 private:
  CaeNetOptions o_;
  CaeEncoder obs_encoder_{nullptr}, act_encoder_{nullptr};
  torch::nn::LayerNorm norm_{nullptr};
  Mlp mlp_{nullptr};
};
TORCH_MODULE(CaeCritic);

// two independent critics (nothing shared, with each other or with the actor)
class CaeTwinCritic : public TwinCriticBase {
 public:
  explicit CaeTwinCritic(const CaeNetOptions& o);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                  const torch::Tensor& mask) override;
  torch::Tensor q1(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) override;
  std::int64_t single_critic_params() const override;
  bool independent() const override { return true; }
  torch::Tensor q(int i, const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) override;

 private:
  CaeCritic q1_{nullptr}, q2_{nullptr};
};

}  // namespace caerl::nets
