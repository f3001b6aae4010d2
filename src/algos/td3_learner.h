// The TD3 learner every TD3-family agent trains with (Fujimoto et al. 2018): the actor, the twin
// critics and their targets, both optimisers (Adam over one parameter block per network,
// algos/param_block.h), the target-smoothing noise's generator, the update counter, the delayed
// policy update, Polyak averaging and the checkpoint archive. An agent supplies the networks and
// its losses (Td3Agent: windows, algos/td3_core.cpp; the RMF agent: subsequences and masked losses,
// algos/rmf.cpp). Internal to src/algos (includes torch).
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>

#include "algos/algorithm.h"
#include "algos/param_block.h"
#include "algos/td3_core.h"
#include "nets/mlp.h"

namespace torch::serialize {
class InputArchive;
class OutputArchive;
}  // namespace torch::serialize

namespace caerl::algos {

// the parts of the learner that do not depend on the network types (td3_learner.cpp)
class Td3LearnerCore {
 public:
  const std::string& algo() const { return algo_; }
  const Td3Options& options() const { return o_; }
  at::Generator& noise_generator() { return gen_; }
  std::int64_t updates() const { return updates_; }

  void zero_critic_grad() { critic_opt_->zero_grad(); }
  void zero_actor_grad() { actor_opt_->zero_grad(); }
  // the critic's optimiser step after its loss's backward, counting the update; false (no step)
  // when the loss is not finite: the networks stay those that gave it (the trainer stops the run
  // and checkpoints them for inspection)
  bool step_critic(double loss);
  // this update also updates the actor and the targets (every policy_delay-th critic update)
  bool actor_due() const { return updates_ % o_.policy_delay == 0; }
  // the actor's step after its loss's backward, then its target's Polyak step; neither when the
  // loss is not finite
  void step_actor(double loss);
  // the critics' targets follow the critics (Polyak, tau)
  void polyak_critic();

  // the four networks, both optimisers, the noise generator and the update counter under fixed
  // keys, and the algorithm's id ("algo"); agents add their own keys beside them
  void save(torch::serialize::OutputArchive& ar) const;
  // throws caerl::Error when the archive is another algorithm's (its "algo"; archives of older
  // formats have none and are not checked for it) or does not fit these networks: a missing
  // tensor, or one whose shape differs (LibTorch's Module::load would silently take the
  // archive's shape). Tensors the archive has and the networks do not are not looked at.
  void load(torch::serialize::InputArchive& ar);

 protected:
  // seeds LibTorch's global generator with `seed`: the networks are built after it
  Td3LearnerCore(std::string algo, const Td3Options& o, std::uint64_t seed);
  // the networks are built: hard-copies the targets, freezes them, and gives each network its
  // parameter block and the online ones their Adam
  void adopt_networks(torch::nn::Module& actor, torch::nn::Module& actor_target, torch::nn::Module& critic,
                      torch::nn::Module& critic_target);

 private:
  std::string algo_;
  Td3Options o_;
  // each network's parameter block (it knows its module)
  std::unique_ptr<ParamBlock> actor_block_, critic_block_, actor_target_block_, critic_target_block_;
  std::unique_ptr<BlockAdam> actor_opt_, critic_opt_;
  at::Generator gen_;
  std::int64_t updates_ = 0;
};

// an agent's load(): reads the archive in `is` and hands it to `read`, turning any LibTorch
// error (bytes that are no archive, a missing tensor, optimiser state of other parameters) into
// a caerl::Error that names the algorithm. After a throw the agent is unusable (tensors may have
// been resized or overwritten): callers discard it.
void read_agent_archive(std::istream& is, const std::string& algo,
                        const std::function<void(torch::serialize::InputArchive&)>& read);

template <class Actor, class Critic>
class Td3Learner : public Td3LearnerCore {
 public:
  // builds the online and target networks, each from the same factory (the targets then get the
  // online networks' values)
  Td3Learner(std::string algo, const Td3Options& o, std::uint64_t seed,
             const std::function<std::shared_ptr<Actor>()>& make_actor,
             const std::function<std::shared_ptr<Critic>()>& make_critic)
      : Td3LearnerCore(std::move(algo), o, seed),
        actor_(make_actor()),
        actor_target_(make_actor()),
        critic_(make_critic()),
        critic_target_(make_critic()) {
    adopt_networks(*actor_, *actor_target_, *critic_, *critic_target_);
  }

  Actor& actor() const { return *actor_; }
  Actor& actor_target() const { return *actor_target_; }
  Critic& critic() const { return *critic_; }
  Critic& critic_target() const { return *critic_target_; }

  ParamCount params() const {
    ParamCount c;
    c.total = nets::count_params(*actor_) + nets::count_params(*critic_);
    c.paper_rule = nets::count_params(*actor_) + critic_->single_critic_params();
    return c;
  }

 private:
  std::shared_ptr<Actor> actor_, actor_target_;
  std::shared_ptr<Critic> critic_, critic_target_;
};

}  // namespace caerl::algos
