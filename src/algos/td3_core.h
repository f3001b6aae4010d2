// The one TD3 update (Fujimoto et al. 2018), parameterised by the networks it is given.
// Internal to src/algos (includes torch); the trainer sees only algos/algorithm.h.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "algos/algorithm.h"
#include "nets/policy.h"

namespace caerl::algos {

struct Td3Options {
  double gamma = 0.99;
  double tau = 0.005;
  double actor_lr = 3e-4;
  double critic_lr = 3e-4;
  double policy_noise = 0.2;  // target smoothing noise std (actions in [-1, 1])
  double noise_clip = 0.5;
  int policy_delay = 2;                       // critic updates per actor + target update
  bool actor_loss_min_q = false;              // RMF only (its own update): -min(Q1, Q2) instead of -Q1
  int critic_threads = 1;                     // 2: Q1 and Q2 (forward and backward) on two threads
  double policy_pre_activation_weight = 0.0;  // nets::ActorBase::set_pre_activation_weight
};

Td3Options td3_options(const config::RunConfig& cfg);

using ActorFactory = std::function<std::shared_ptr<nets::ActorBase>()>;
using CriticFactory = std::function<std::shared_ptr<nets::TwinCriticBase>()>;

// builds online and target networks from the factories (targets hard-copied from the online
// ones), seeded from `seed`
std::unique_ptr<Algorithm> make_td3_agent(std::string name, int history, AlgoSpec spec, ActorFactory make_actor,
                                          CriticFactory make_critic, const Td3Options& options, std::uint64_t seed);

}  // namespace caerl::algos
