// The one TD3 update (Fujimoto et al. 2018), parameterised by the networks it is given.
// Internal to src/algos (includes torch); the trainer sees only algos/algorithm.h.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "algos/algorithm.h"
#include "nets/policy.h"

namespace at {
class Generator;
}
namespace torch::optim {
class Optimizer;
}
namespace torch::serialize {
class InputArchive;
class OutputArchive;
}  // namespace torch::serialize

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

// The state every TD3-family agent checkpoints: the four networks, both optimisers, the target
// noise generator and the update counter, under fixed keys of one archive (agents add their own
// keys beside them, e.g. RMF's acting hidden states), and the algorithm's id.
struct Td3State {
  std::string algo;  // written as "algo" (unless empty); a checkpoint of another algorithm is refused
  torch::nn::Module* actor;
  torch::nn::Module* actor_target;
  torch::nn::Module* critic;
  torch::nn::Module* critic_target;
  torch::optim::Optimizer* actor_opt;
  torch::optim::Optimizer* critic_opt;
  at::Generator* noise_gen;
  std::int64_t* updates;
};
void save_td3_state(torch::serialize::OutputArchive& ar, const Td3State& s);
// throws caerl::Error when the archive is another algorithm's (its "algo"; checkpoints of older
// formats have none and are not checked for it) or does not fit these networks: a missing tensor, or one whose shape
// differs (LibTorch's Module::load would silently take the checkpoint's shape). Tensors the
// checkpoint has and the networks do not are not looked at.
void load_td3_state(torch::serialize::InputArchive& ar, const Td3State& s);

// an agent's load(): reads the archive in `is` and hands it to `read`, turning any LibTorch
// error (bytes that are no archive, a missing tensor, optimiser state of other parameters) into
// a caerl::Error that names the algorithm. After a throw the agent is unusable (tensors may have
// been resized or overwritten): callers discard it.
void read_agent_archive(std::istream& is, const std::string& algo,
                        const std::function<void(torch::serialize::InputArchive&)>& read);

}  // namespace caerl::algos
