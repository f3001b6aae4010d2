// The stock LibTorch module a hand-written one replaces, with the same weights: what the tests
// compare against and `caerl bench modules` times against.
#pragma once

#include <torch/nn/modules/activation.h>

#include "nets/cae.h"

namespace caerl::nets {

// torch::nn::MultiheadAttention (sequence-first in LibTorch 1.13) computing what `ours` computes
inline torch::nn::MultiheadAttention stock_attention(const SelfAttention& ours, std::int64_t channels,
                                                     std::int64_t heads) {
  torch::nn::MultiheadAttention stock(torch::nn::MultiheadAttentionOptions(channels, heads));
  torch::NoGradGuard g;
  stock->in_proj_weight.copy_(ours->in_proj_weight);
  stock->in_proj_bias.copy_(ours->in_proj_bias);
  stock->out_proj->weight.copy_(ours->out_proj_weight);
  stock->out_proj->bias.copy_(ours->out_proj_bias);
  return stock;
}

}  // namespace caerl::nets
