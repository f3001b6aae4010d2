// The network seam of the TD3 family: every algorithm supplies an actor and a twin critic with
// these signatures, and the one TD3 update (algos/td3_core) trains them.
//   obs      [B, W, obs_dim]   o_{t-N..t}, oldest first, zeros where mask is 0
//   past_act [B, W-1, act_dim] a_{t-N..t-1}
//   act      [B, W, act_dim]   a_{t-N..t}; the last entry is the action being evaluated
//   mask     [B, W]            1 for real window positions
#pragma once

#include <utility>
#include <vector>

#include <torch/nn/module.h>

namespace caerl::nets {

class CaeEncoderImpl;

class ActorBase : public torch::nn::Module {
 public:
  // the encoder of the observation history when the actor has one with attention (CAE-TD3), for
  // `caerl eval --attention`; null otherwise
  virtual CaeEncoderImpl* observation_encoder() { return nullptr; }
  // algo.policy_pre_activation_weight w (rlkit's DDPG/TD3 option of that name): the actor loss
  // gains w * mean_b sum_k u_bk^2 over the tanh pre-activations u [B, K] of the actions, which
  // pulls a saturated tanh (whose float32 gradient is exactly 0) back where the critic's gradient
  // reaches it (docs/algorithms/cae_td3.md, "A saturated actor"). 0: no such term.
  void set_pre_activation_weight(double w) { pre_activation_weight_ = w; }
  double pre_activation_weight() const { return pre_activation_weight_; }
  // while on (and w > 0), forwards under autograd keep their pre-activations for the penalty;
  // turning it on forgets those kept before
  void record_pre_activations(bool on) {
    if (on) recorded_.clear();
    recording_ = on;
  }
  // the penalty term sum over the kept forwards of w * mean_b sum_k u_bk^2 (a graph tensor), and
  // forgets them; undefined when none was kept (w = 0, or no forward under autograd)
  torch::Tensor take_pre_activation_penalty();
  void forget_pre_activations() { recorded_.clear(); }

  // -> [B, act_dim] in [-1, 1]
  virtual torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask) = 0;

  // the action window [B, W, act_dim] the critic evaluates for the policy at t: by default the
  // stored past actions followed by pi(s̄_t) (+ clipped noise `last_noise` [B, act_dim] when
  // defined, then clamped to [-1, 1]): [a_{t-N..t-1}, pi(s̄_t)] of eqs. (3)-(4)
  virtual torch::Tensor policy_window(const torch::Tensor& obs, const torch::Tensor& past_act,
                                      const torch::Tensor& mask, const torch::Tensor& last_noise);
  // the action window the critic evaluates for a stored transition; by default the stored
  // a_{t-N..t} (CAE-TD3 variant 2 replaces the history part by the actor's own outputs)
  virtual torch::Tensor replay_window(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) {
    (void)obs;
    (void)mask;
    return act;
  }

 protected:
  // tanh(u), u [B, K]; keeps u for the penalty when recording
  torch::Tensor squash(const torch::Tensor& u);

 private:
  double pre_activation_weight_ = 0.0;
  bool recording_ = false;
  std::vector<torch::Tensor> recorded_;
};

// recording on for its lifetime (ActorBase::record_pre_activations); off, and whatever was kept
// forgotten, at its end, also when an exception leaves the scope
class PreActivationRecording {
 public:
  explicit PreActivationRecording(ActorBase& actor) : actor_(actor) { actor_.record_pre_activations(true); }
  ~PreActivationRecording() {
    actor_.record_pre_activations(false);
    actor_.forget_pre_activations();
  }
  PreActivationRecording(const PreActivationRecording&) = delete;
  PreActivationRecording& operator=(const PreActivationRecording&) = delete;

 private:
  ActorBase& actor_;
};

class TwinCriticBase : public torch::nn::Module {
 public:
  // -> (Q1, Q2), each [B, 1]
  virtual std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                          const torch::Tensor& mask) = 0;
  // Q1 only, for the actor loss: only its gradient with respect to act is used, so parts that do
  // not depend on act may run without an autograd graph (CAE-TD3's observation encoder); default:
  // the first of forward()
  virtual torch::Tensor q1(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) {
    return forward(obs, act, mask).first;
  }
  // parameters counted by the paper's Table 3 rule (one critic: Q1's path)
  virtual std::int64_t single_critic_params() const = 0;
  // true when Q1 and Q2 share no parameter, buffer or computation, so that each can be evaluated
  // (and back-propagated) alone with q(i, ...), and the two concurrently on two threads
  // (train.critic_threads: 2)
  virtual bool independent() const { return false; }
  // critic i alone (0: Q1, 1: Q2) -> [B, 1], the same values as forward()'s; only for
  // independent() critics (the default throws)
  virtual torch::Tensor q(int i, const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask);
};

}  // namespace caerl::nets
