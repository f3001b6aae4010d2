// Evaluation: the deterministic evaluation episodes of a policy (the trainer's evaluations and
// `caerl eval`), and what they need: the agent env of a config, the config check of a checkpoint.
// Torch-free.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "algos/algorithm.h"
#include "buffer/replay_buffer.h"
#include "config/schema.h"
#include "envs/agent_env.h"
#include "train/checkpoint.h"

namespace caerl::train {

struct EvalResult {
  double return_mean = 0.0;
  double return_std = 0.0;
  double length_mean = 0.0;
  int episodes = 0;
  std::int64_t checkpoint_step = 0;
};

// the env an agent of `cfg` acts in (observation model applied), seeded
std::unique_ptr<envs::AgentEnv> make_agent_env(const config::RunConfig& cfg, std::uint64_t seed);

// what an observer of the evaluation episodes sees: once after each reset (t = 0) and after
// every step (t = the steps taken, episode_return = the return so far)
struct EvalStep {
  const envs::AgentEnv* env = nullptr;
  int episode = 0;
  int t = 0;
  double episode_return = 0.0;
  // filled by evaluate_run: the run's algorithm and seed, the checkpoint's step
  std::string algo;
  std::int64_t seed = 0;
  std::int64_t checkpoint_step = 0;
};
using EvalObserver = std::function<void(const EvalStep&)>;

// deterministic evaluation; the env is re-seeded each time, so every evaluation of a run starts
// from the same initial states (as in the reference TD3's eval_policy)
// trajectory (optional): one CSV row per step, episode,t,obs_*,action_*,reward (the observation
// the action was taken on, the reward it earned)
// observer (optional): called at every reset and step (EvalStep); what it throws ends the evaluation
EvalResult run_evaluation(algos::Algorithm& algo, envs::AgentEnv& env, int episodes, std::uint64_t seed,
                          buffer::EpisodeStart mode, std::FILE* trajectory = nullptr,
                          const EvalObserver& observer = nullptr);

// what differs between the config a checkpoint was written with and `cfg` in a setting
// config_hash counts: "" when nothing does, else the first difference, or the two hashes when the
// checkpoint's config cannot tell (older checkpoints carry only its hash)
std::string checkpoint_difference(const Checkpoint& c, const config::RunConfig& cfg);

// evaluates the policy of a checkpoint (default: run_dir/checkpoints/latest.ckpt), the same
// episodes as the run's own evaluations; trajectory non-empty: every step written there as CSV
// (episode,t,obs_*,action_*,reward)
// attention non-null: the actor's attention at every step of the episodes (algos::Algorithm::
// record_attention; throws, naming the algorithms that have it, for one without)
struct AttentionRecord {
  algos::AttentionLayout layout;
  std::vector<float> weights;  // per step, [L, L]
  std::string algo;
};
// observer (optional): sees every reset and step of the episodes (run_evaluation)
EvalResult evaluate_run(const std::string& run_dir, int episodes, const std::string& checkpoint,
                        const std::string& trajectory = "", AttentionRecord* attention = nullptr,
                        const EvalObserver& observer = nullptr);

}  // namespace caerl::train
