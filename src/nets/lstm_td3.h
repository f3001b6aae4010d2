// LSTM-TD3 networks (Meng, Gorbet, Kulić 2021; docs/algorithms/lstm_td3.md). The actor and each
// of the two critics is a separate network with its own LSTM:
//   memory   history h_t -> pre-LSTM Linear+ReLU -> LSTM -> after-LSTM Linear+ReLU -> the output
//            at the last history step
//   current  Linear+ReLU on o_t (actor) or on (o_t, a_t) (critic)
//   post     (memory, current) -> Linear+ReLU -> output (actor: tanh; critic: linear, size 1)
// The history of step t is the N steps before it: o_{t-N..t-1} (with a_{t-N..t-1} when
// past_actions), i.e. window positions 0..W-2 of the policy.h tensors; o_t is position W-1.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/rnn.h>
#include <torch/nn/pimpl.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "nets/mlp.h"
#include "nets/policy.h"

namespace caerl::nets {

// a stack of LSTM layers over time-major input whose steps can be masked out: at a step with
// mask 0 the state (h, c) is carried over unchanged, so a left-padded sequence gives exactly the
// result of starting the LSTM at its first real step. Parameters have torch::nn::LSTM's names,
// shapes and initialisation (weight_ih_l0 [4H, in], weight_hh_l0 [4H, H], bias_ih_l0,
// bias_hh_l0, gates in the order i, f, g, o). One autograd node per layer: the input projection
// of all steps is one matrix product, each step one [B, H] x [H, 4H] product, and the backward
// pass is written out (the weight gradients are one product each over all steps).
struct FastLstmOptions {
  std::int64_t input = 0;
  std::int64_t hidden = 128;
  std::int64_t layers = 1;
};

class FastLstmImpl : public torch::nn::Module {
 public:
  explicit FastLstmImpl(const FastLstmOptions& o);
  // x [T, B, input], mask [T, B] of 0/1 (real steps) -> [T, B, hidden]: the last layer's h after
  // each step (at a masked step: the carried state)
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);
  const FastLstmOptions& options() const { return o_; }

 private:
  FastLstmOptions o_;
  std::vector<torch::Tensor> w_ih_, w_hh_, b_ih_, b_hh_;
};
TORCH_MODULE(FastLstm);

// Linear+ReLU layers (none: the identity)
class ReluStackImpl : public torch::nn::Module {
 public:
  ReluStackImpl(std::int64_t in, const std::vector<std::int64_t>& sizes);
  // [..., in] -> [..., out_dim()]
  torch::Tensor forward(torch::Tensor x);
  std::int64_t out_dim() const { return out_; }

 private:
  std::vector<torch::nn::Linear> layers_;
  std::int64_t out_;
};
TORCH_MODULE(ReluStack);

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
  // run torch::nn::LSTM on the reference code's layout instead (history right-padded, output
  // gathered at length - 1): the same function, slower; for tests and `bench update`'s baseline
  bool stock_lstm = false;
};

// the history of a window, prepared once per forward and shared by the twin critics
struct LstmHistory {
  torch::Tensor x;     // fast: [T, B, in], time-major; stock: [B, T, in], right-padded
  torch::Tensor mask;  // fast: [T, B] steps the LSTM takes
  torch::Tensor last;  // stock: [B] (int64) position of the output to read
};
// obs [B, W, D], past_act [B, W-1, A] (undefined: no actions in the history), mask [B, W]
LstmHistory make_lstm_history(const torch::Tensor& obs, const torch::Tensor& past_act,
                              const torch::Tensor& mask, bool stock_layout);

// the memory branch: history -> [B, out_dim()]
class LstmMemoryImpl : public torch::nn::Module {
 public:
  LstmMemoryImpl(std::int64_t in, const LstmTd3NetOptions& o);
  torch::Tensor forward(const LstmHistory& h);
  std::int64_t out_dim() const { return after_->out_dim(); }

 private:
  bool stock_;
  ReluStack pre_{nullptr};
  FastLstm lstm_{nullptr};
  torch::nn::LSTM stock_lstm_{nullptr};
  ReluStack after_{nullptr};
};
TORCH_MODULE(LstmMemory);

class LstmTd3Actor : public ActorBase {
 public:
  explicit LstmTd3Actor(const LstmTd3NetOptions& o);
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& past_act,
                        const torch::Tensor& mask) override;

 private:
  LstmTd3NetOptions o_;
  LstmMemory memory_{nullptr};
  ReluStack current_{nullptr};
  Mlp post_{nullptr};  // post-combination layers + the output layer
};

// one Q network: memory of the history, current feature of (o_t, a_t), post-combination
class LstmTd3QImpl : public torch::nn::Module {
 public:
  explicit LstmTd3QImpl(const LstmTd3NetOptions& o);
  // history, current (o_t, a_t) [B, D + A] -> [B, 1]; detach_memory: the memory branch is
  // computed without autograd
  torch::Tensor forward(const LstmHistory& h, const torch::Tensor& current, bool detach_memory);

 private:
  LstmMemory memory_{nullptr};
  ReluStack current_{nullptr};
  Mlp post_{nullptr};
};
TORCH_MODULE(LstmTd3Q);

// two fully independent Q networks (each with its own LSTM), as in the reference
class LstmTd3TwinCritic : public TwinCriticBase {
 public:
  explicit LstmTd3TwinCritic(const LstmTd3NetOptions& o);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                  const torch::Tensor& mask) override;
  // the actor-loss path (the one caller of q1 in the TD3 core): Q1's memory branch does not
  // depend on a_t, so it runs without autograd. The gradient with respect to a_t (and so the
  // actor's) is exact; Q1's LSTM gets no gradient from this loss, which matches the reference
  // (it freezes the Q parameters for the policy step) and the core (it discards the critic
  // gradients of the actor loss).
  torch::Tensor q1(const torch::Tensor& obs, const torch::Tensor& act,
                   const torch::Tensor& mask) override;
  std::int64_t single_critic_params() const override;

 private:
  LstmHistory history(const torch::Tensor& obs, const torch::Tensor& act,
                      const torch::Tensor& mask) const;
  static torch::Tensor current_input(const torch::Tensor& obs, const torch::Tensor& act);
  LstmTd3NetOptions o_;
  LstmTd3Q q1_{nullptr}, q2_{nullptr};
};

}  // namespace caerl::nets
