#include "config/presets.h"

namespace caerl::config {

std::string algo_preset(const std::string& name) {
  // the CAE-TD3 paper: N = 3 by default, the first N steps of an episode random (Algorithm 1);
  // TD3 hyperparameters otherwise, plus rlkit's actor pre-activation penalty 1e-3: without it
  // the actor's tanh saturates for good (zero gradient) on most Pendulum-v1 seeds within ~1,500
  // actor updates at TD3's rates (docs/algorithms/cae_td3.md, "A saturated actor")
  if (name == "cae_td3") {
    return "algo: {history: 3, policy_pre_activation_weight: 0.001}\n"
           "buffer: {episode_start: random_prefix}\n";
  }
  if (name == "cae_td3_fo") {
    return "algo: {history: 3, policy_pre_activation_weight: 0.001, cae: {action_history: false}}\n"
           "buffer: {episode_start: random_prefix}\n";
  }
  // LSTM-TD3 reference code (BASELINES.md 2.2): memory length 5, lr 1e-3, batch 100, 10,000
  // random start steps; TD3 noise settings as ours
  if (name == "lstm_td3") {
    return "algo: {history: 5, actor_lr: 0.001, critic_lr: 0.001}\n"
           "train: {batch_size: 100, start_steps: 10000}\n"
           "buffer: {episode_start: zero_pad}\n";
  }
  // pomdp-baselines' recurrent TD3 (BASELINES.md 3): no delayed policy update, batch of 64
  // subsequences of 64 steps
  if (name == "rmf") return "algo: {policy_delay: 1}\ntrain: {batch_size: 64}\n";
  return "";
}

}  // namespace caerl::config
