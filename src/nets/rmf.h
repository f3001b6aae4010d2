// RMF networks (Ni, Eysenbach, Salakhutdinov 2022, pomdp-baselines "separate" recurrent TD3;
// docs/algorithms/rmf.md): a recurrent actor and a
// recurrent critic, each with its own embedders and RNN; the critic's one RNN feeds both Q heads.
//
// Sequences are batch-first at the module boundary and start from a zero hidden state:
//   obs         [B, L, obs_dim]  o_k
//   prev_act    [B, L, act_dim]  a_{k-1} (zeros at an episode's first step)
//   prev_reward [B, L, 1]        r_{k-1} (zero at an episode's first step)
// RNN input at step k: concat(emb(a_{k-1}), emb(r_{k-1}), emb(o_k)); internally time-major.
//
// The recurrence is a fused loop (FastRnn): the input-to-hidden projection of all B * L steps in
// one matmul, then per step one [B, H] x [H, G * H] matmul and the gate math in place, with a
// hand-written backward pass through time (one matmul per step; the weight gradients as single
// matmuls over all steps). It computes exactly what torch::nn::GRU / LSTM compute.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

namespace caerl::nets {

// ---- the recurrence ------------------------------------------------------------------------

enum class RnnCell { kGru, kLstm };
RnnCell parse_rnn_cell(const std::string& name);  // "gru" | "lstm"

struct FastRnnOptions {
  RnnCell cell = RnnCell::kGru;
  std::int64_t input = 0;
  std::int64_t hidden = 128;
};

// the recurrent state between calls: h [B, H]; c [B, H] for the LSTM (undefined for the GRU)
struct RnnState {
  torch::Tensor h, c;
};

// One layer, PyTorch's gate layout and parameter names (weight_ih_l0 [G*H, I], weight_hh_l0
// [G*H, H], bias_ih_l0, bias_hh_l0; G = 3 for GRU gates r, z, n and 4 for LSTM gates i, f, g, o),
// so weights copy one to one from torch::nn::GRU / LSTM. Orthogonal weights, zero biases
// (pomdp-baselines' init).
class FastRnnImpl : public torch::nn::Module {
 public:
  explicit FastRnnImpl(const FastRnnOptions& o);
  // x [L, B, I] (time-major) -> hidden states [L, B, H]. `state` (optional): the initial state
  // (undefined tensors = zeros) on entry, the final state on exit.
  torch::Tensor forward(const torch::Tensor& x, RnnState* state = nullptr);
  const FastRnnOptions& options() const { return o_; }
  std::int64_t gates() const { return o_.cell == RnnCell::kGru ? 3 : 4; }

  torch::Tensor weight_ih, weight_hh, bias_ih, bias_hh;

 private:
  FastRnnOptions o_;
};
TORCH_MODULE(FastRnn);

// ---- actor and critic ----------------------------------------------------------------------

struct RmfOptions {
  std::int64_t obs_dim = 0;
  std::int64_t act_dim = 0;
  RnnCell cell = RnnCell::kGru;
  std::int64_t hidden = 128;  // RNN hidden size
  std::int64_t obs_embed = 32;
  std::int64_t action_embed = 16;  // 0: the previous action is not an RNN input
  std::int64_t reward_embed = 16;  // 0: the previous reward is not an RNN input
  std::int64_t shortcut = 32;      // actor's current-observation shortcut
  std::vector<std::int64_t> heads = {256, 256};
  std::int64_t rnn_input() const { return obs_embed + action_embed + reward_embed; }
};

// the MLP of pomdp-baselines (torchkit Mlp): Linear + ReLU hidden layers ("fanin_init" weights,
// bias 0.1), a linear output layer uniform in +-last_init; layers fc0, fc1, ...
class RmfHeadImpl : public torch::nn::Module {
 public:
  RmfHeadImpl(std::int64_t in, const std::vector<std::int64_t>& hidden, std::int64_t out, double last_init);
  torch::Tensor forward(torch::Tensor x);  // [..., in] -> [..., out]
  std::vector<torch::nn::Linear> layers;
};
TORCH_MODULE(RmfHead);

// the embedders and the RNN, shared in structure by the actor and the critic
class RmfMemoryImpl : public torch::nn::Module {
 public:
  explicit RmfMemoryImpl(const RmfOptions& o);
  // time-major [L, B, *] -> hidden states [L, B, H]
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& prev_act, const torch::Tensor& prev_reward,
                        RnnState* state = nullptr);
  FastRnn rnn{nullptr};

 private:
  torch::nn::Linear obs_emb_{nullptr}, act_emb_{nullptr}, rew_emb_{nullptr};
};
TORCH_MODULE(RmfMemory);

class RmfActorImpl : public torch::nn::Module {
 public:
  explicit RmfActorImpl(const RmfOptions& o);
  // [B, L, ...] -> actions [B, L - from, act_dim] in [-1, 1] at positions from..L-1 (the RNN
  // still runs over all L steps)
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& prev_act, const torch::Tensor& prev_reward,
                        std::int64_t from = 0);
  // one acting step from `state` (updated): obs [B, obs_dim], prev_act [B, act_dim],
  // prev_reward [B, 1] -> [B, act_dim]
  torch::Tensor step(const torch::Tensor& obs, const torch::Tensor& prev_act, const torch::Tensor& prev_reward,
                     RnnState& state);
  // the same step without the policy head (a step taken without asking the policy)
  void advance(const torch::Tensor& obs, const torch::Tensor& prev_act, const torch::Tensor& prev_reward,
               RnnState& state);
  RnnState initial_state(std::int64_t batch) const;
  const RmfOptions& options() const { return o_; }

 private:
  torch::Tensor head(const torch::Tensor& h, const torch::Tensor& obs);  // [.., H], [.., D]
  RmfOptions o_;
  RmfMemory memory_{nullptr};
  torch::nn::Linear shortcut_{nullptr};
  RmfHead policy_{nullptr};
};
TORCH_MODULE(RmfActor);

class RmfCriticImpl : public torch::nn::Module {
 public:
  explicit RmfCriticImpl(const RmfOptions& o);
  // [B, L, ...] and act [B, L - from, act_dim] (the actions evaluated at positions from..L-1)
  // -> (Q1, Q2), each [B, L - from, 1]
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs, const torch::Tensor& prev_act,
                                                  const torch::Tensor& prev_reward, const torch::Tensor& act,
                                                  std::int64_t from = 0);
  // min(Q1, Q2) (both = false: Q1) [B, L, 1] as a function of `act` [B, L, act_dim] only, for
  // the actor loss: the critic's parameters get no gradient, and its hidden states are constants
  // (the RNN input holds the stored previous actions, never `act`). The gradient w.r.t. `act`
  // equals the one autograd computes through forward(); the backward pass runs only through the
  // head that is the minimum at each position.
  torch::Tensor frozen_q(const torch::Tensor& obs, const torch::Tensor& prev_act, const torch::Tensor& prev_reward,
                         const torch::Tensor& act, bool min_of_both = true);
  // one critic as the CAE-TD3 paper's Table 3 counts it: memory, shortcut and one Q head
  std::int64_t single_critic_params() const;
  const RmfOptions& options() const { return o_; }

 private:
  RmfOptions o_;
  RmfMemory memory_{nullptr};
  torch::nn::Linear shortcut_{nullptr};
  RmfHead q1_{nullptr}, q2_{nullptr};
};
TORCH_MODULE(RmfCritic);

}  // namespace caerl::nets
