// The stock LibTorch modules the hand-written ones replace, built with the same weights: what
// the tests compare against and `caerl bench modules` times against.
#pragma once

#include <type_traits>

#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/rnn.h>

#include "nets/cae.h"
#include "nets/lstm_td3.h"
#include "nets/rmf.h"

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

// torch::nn::LSTM computing what network k of the stacked `fast` computes (all its layers)
inline torch::nn::LSTM stock_lstm(const FastLstm& fast, std::int64_t k) {
  const auto& o = fast->options();
  torch::nn::LSTM stock(torch::nn::LSTMOptions(o.input, o.hidden).num_layers(o.layers));
  torch::NoGradGuard g;
  const auto src = fast->named_parameters();
  for (auto& p : stock->named_parameters()) p.value().copy_(src[p.key()][k]);
  return stock;
}

// torch::nn::GRU or LSTM (as `fast`'s cell) computing what `fast` computes
template <class Stock>
Stock stock_rnn(const FastRnn& fast) {
  const auto& o = fast->options();
  using Options =
      std::conditional_t<std::is_same_v<Stock, torch::nn::GRU>, torch::nn::GRUOptions, torch::nn::LSTMOptions>;
  Stock stock(Options(o.input, o.hidden));
  torch::NoGradGuard g;
  auto p = stock->named_parameters();
  p["weight_ih_l0"].copy_(fast->weight_ih);
  p["weight_hh_l0"].copy_(fast->weight_hh);
  p["bias_ih_l0"].copy_(fast->bias_ih);
  p["bias_hh_l0"].copy_(fast->bias_hh);
  return stock;
}

}  // namespace caerl::nets
