// LSTM-TD3 networks (Meng, Gorbet, Kulić 2021; docs/algorithms/lstm_td3.md). The actor and each
// of the two critics is a separate network with its own LSTM:
//   memory   history h_t -> pre-LSTM Linear+ReLU -> LSTM -> after-LSTM Linear+ReLU -> the output
//            at the last history step
//   current  Linear+ReLU on o_t (actor) or on (o_t, a_t) (critic)
//   post     (memory, current) -> Linear+ReLU -> output (actor: tanh; critic: linear, size 1)
// The history of step t is the N steps before it: o_{t-N..t-1} (with a_{t-N..t-1} when
// past_actions), i.e. window positions 0..W-2 of the policy.h tensors; o_t is position W-1.
//
// Speed: the two Q networks are independent (own parameters, own LSTM) but stored stacked, each
// parameter with a leading dimension K = 2 (slice 0 is Q1, slice 1 is Q2), and evaluated as one
// batched computation: every op serves both networks. The actor is the same code with K = 1.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include "nets/policy.h"

namespace caerl::nets {

// K independent Linear layers: weight [K, out, in], bias [K, out]; each slice is initialised like
// torch::nn::Linear(in, out) (U(-1/sqrt(in), 1/sqrt(in)) for weight and bias)
class StackedLinearImpl : public torch::nn::Module {
 public:
  StackedLinearImpl(std::int64_t k, std::int64_t in, std::int64_t out);
  // x [K, N, in] -> [K, N, out]; with `only` >= 0: network `only` alone, x [1, N, in] -> [1, N, out]
  torch::Tensor forward(const torch::Tensor& x, std::int64_t only = -1);
  std::int64_t count() const { return k_; }

  torch::Tensor weight, bias;

 private:
  std::int64_t k_;
};
TORCH_MODULE(StackedLinear);

// K stacks of Linear+ReLU layers (none: the identity)
class StackedReluLayersImpl : public torch::nn::Module {
 public:
  StackedReluLayersImpl(std::int64_t k, std::int64_t in, const std::vector<std::int64_t>& sizes);
  torch::Tensor forward(torch::Tensor x, std::int64_t only = -1);  // as StackedLinear
  std::int64_t out_dim() const { return out_; }
  bool empty() const { return layers_.empty(); }

 private:
  std::vector<StackedLinear> layers_;
  std::int64_t out_;
};
TORCH_MODULE(StackedReluLayers);

// K independent stacks of LSTM layers over the same time-major input, whose steps can be masked
// out: at a step with mask 0 a row keeps its state (h, c) unchanged, so a left-padded sequence
// gives exactly the result of starting the LSTM at its first real step. Parameters have
// torch::nn::LSTM's names, its shapes with a leading K, and its initialisation (weight_ih_l0
// [K, 4H, in], weight_hh_l0 [K, 4H, H], bias_ih_l0, bias_hh_l0 [K, 4H]; gates i, f, g, o).
// Each layer is one autograd node: the input projection of all steps is one product, each step
// one [B, H] x [H, 4H] product plus one fused pass over the gates, and the backward pass is
// written out (each weight gradient is one product over all steps).
struct FastLstmOptions {
  std::int64_t input = 0;
  std::int64_t hidden = 128;
  std::int64_t layers = 1;
  std::int64_t count = 1;  // K networks
};

class FastLstmImpl : public torch::nn::Module {
 public:
  explicit FastLstmImpl(const FastLstmOptions& o);
  // x [K, T, B, input] (time-major per network) or [T, B, input] (the same input for all K);
  // mask [B, T] of 0/1 floats, any strides (1: the row takes the step); force_last: every row
  // takes the last step (LSTM-TD3's length-0 history, read as one step of zero input)
  // -> [K, B, hidden]: the last layer's h after the last step. only >= 0: network `only` alone.
  // The mask is read again by the backward pass: keep its memory unchanged until then.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask, bool force_last = false,
                        std::int64_t only = -1);
  const FastLstmOptions& options() const { return o_; }

 private:
  FastLstmOptions o_;
  std::vector<torch::Tensor> w_ih_, w_hh_, b_ih_, b_hh_;
};
TORCH_MODULE(FastLstm);

struct LstmTd3NetOptions {
  std::int64_t obs_dim = 0;
  std::int64_t act_dim = 0;
  std::vector<std::int64_t> pre_lstm = {128};
  std::int64_t lstm_hidden = 128;
  std::int64_t lstm_layers = 1;
  std::vector<std::int64_t> after_lstm = {};
  std::vector<std::int64_t> current = {128, 128};
  std::vector<std::int64_t> post = {128};
  bool past_actions = false;  // the history holds (o, a) pairs
};

// the history of a window, built once per forward and shared by the K networks
struct LstmHistory {
  torch::Tensor x;     // [T, B, in], time-major, zeros where the mask is 0
  torch::Tensor mask;  // [B, T] (a view of the window mask)
};
// obs [B, W, D], past_act [B, W-1, A] (undefined: observations only), mask [B, W]
LstmHistory make_lstm_history(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask);

// K networks of the LSTM-TD3 shape: memory, current feature, post-combination, output
class LstmTd3NetImpl : public torch::nn::Module {
 public:
  // current_dim: obs_dim (actor) or obs_dim + act_dim (critic)
  LstmTd3NetImpl(std::int64_t k, const LstmTd3NetOptions& o, std::int64_t current_dim, std::int64_t out_dim);
  // history, current input [B, current_dim] -> [K, B, out_dim] (only >= 0: [1, B, out_dim]);
  // detach_memory: the memory branch runs without autograd
  torch::Tensor forward(const LstmHistory& h, const torch::Tensor& current, std::int64_t only = -1,
                        bool detach_memory = false);

 private:
  std::int64_t k_;
  StackedReluLayers pre_{nullptr};
  FastLstm lstm_{nullptr};
  StackedReluLayers after_{nullptr}, current_{nullptr}, post_{nullptr};
  StackedLinear out_{nullptr};
};
TORCH_MODULE(LstmTd3Net);

class LstmTd3Actor : public ActorBase {
 public:
  explicit LstmTd3Actor(const LstmTd3NetOptions& o);
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask) override;

 private:
  LstmTd3NetOptions o_;
  LstmTd3Net net_{nullptr};  // K = 1
};

// two independent Q networks (each with its own LSTM, as in the reference), stacked (K = 2)
class LstmTd3TwinCritic : public TwinCriticBase {
 public:
  explicit LstmTd3TwinCritic(const LstmTd3NetOptions& o);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                  const torch::Tensor& mask) override;
  // the actor-loss path (the one caller of q1 in the TD3 core): Q1 alone, and its memory branch,
  // which does not depend on a_t, runs without autograd. The gradient with respect to a_t (and
  // so the actor's) is exact; Q1's memory branch gets no gradient from this loss, which matches
  // the reference (it freezes the Q parameters for the policy step) and the core (it discards
  // the critic gradients of the actor loss).
  torch::Tensor q1(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) override;
  // one Q network: half of the stacked parameters
  std::int64_t single_critic_params() const override;

 private:
  LstmHistory history(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) const;
  LstmTd3NetOptions o_;
  LstmTd3Net net_{nullptr};  // K = 2
};

}  // namespace caerl::nets
