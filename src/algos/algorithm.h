// The algorithm interface seen by the trainer: torch-free (each algorithm keeps its modules
// behind a pimpl), plain float arrays in and out.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "buffer/batch.h"

namespace caerl::config {
struct RunConfig;
}

namespace caerl::algos {

// what the agent sees when acting: the window s̄_t and the past actions, as in a Batch row
struct ActInput {
  const float* obs = nullptr;       // [W, obs_dim], oldest first, zeros where mask is 0
  const float* past_act = nullptr;  // [W - 1, act_dim]: a_{t-N..t-1}
  const float* mask = nullptr;      // [W]
  const float* prev_act = nullptr;  // [act_dim]: a_{t-1}, zeros at the episode's first step
  float prev_reward = 0.0f;         // r_{t-1}, 0 at the episode's first step
};

// training and evaluation episodes interleave (an evaluation runs in the middle of a training
// episode): recurrent algorithms keep one acting state per context
enum class ActContext { kTrain = 0, kEval = 1 };

struct UpdateStats {
  double critic_loss = 0.0;
  double actor_loss = 0.0;  // NaN on steps without an actor update
  double q_mean = 0.0;
  bool actor_updated = false;
};

struct ParamCount {
  std::int64_t paper_rule = 0;  // CAE-TD3 Table 3 rule: actor + one critic (+ their encoders)
  std::int64_t total = 0;       // actor + both critics (targets not counted)
};

// The self-attention of the actor's observation encoder (CAE-TD3 and its variants): L tokens,
// one per history step and feature (grid tokens: token t * features + d, t = 0 the oldest of the
// window's `steps`) or one per step (time tokens)
struct AttentionLayout {
  int tokens = 0;
  int steps = 0;     // N + 1
  int features = 0;  // the encoded stream's features (variant 1: observation and action)
  bool grid = true;
  int heads = 0;
};

struct AlgoSpec {
  int obs_dim = 0;
  int act_dim = 0;
};

class Algorithm {
 public:
  virtual ~Algorithm() = default;
  virtual std::string name() const = 0;
  // history length N: windows hold N + 1 observations
  virtual int history() const = 0;
  virtual int obs_dim() const = 0;
  virtual int act_dim() const = 0;
  // an episode starts in this context (recurrent algorithms reset their hidden state)
  virtual void begin_episode(ActContext /*ctx*/) {}
  // deterministic action in [-1, 1]^act_dim
  virtual void act(const ActInput& in, float* action, ActContext ctx = ActContext::kTrain) = 0;
  // a step taken without asking the policy (warm-up, random prefix): recurrent algorithms
  // advance their acting state as if they had acted; the default does nothing
  virtual void observe(const ActInput& /*in*/, const float* /*action_taken*/, ActContext /*ctx*/ = ActContext::kTrain) {
  }
  // one update on a batch of the kind sequence_length() asks for (an algorithm given the other
  // kind throws, naming what it trains on)
  virtual UpdateStats update(const buffer::TrainingBatch& batch) = 0;
  // > 0: the algorithm trains on subsequences of this length instead of windows of history() + 1
  virtual int sequence_length() const { return 0; }
  virtual std::int64_t updates() const = 0;
  // networks, targets, optimiser states, RNG state, counters
  virtual void save(std::ostream& os) const = 0;
  virtual void load(std::istream& is) = 0;
  virtual ParamCount params() const = 0;
  // the actor's observation-encoder attention: its layout (tokens 0: the algorithm has none),
  // and, while `sink` is set, each act() appends the first attention layer's weights averaged
  // over the heads, [L, L] row-major (row q: query q's weights over the keys, summing to 1)
  virtual AttentionLayout attention_layout() const { return {}; }
  virtual void record_attention(std::vector<float>* /*sink*/);
};

// the registry (algos/registry.cpp, algos/descriptor.h): an unknown name lists the known ones
std::unique_ptr<Algorithm> make_algorithm(const config::RunConfig& cfg, const AlgoSpec& spec);
// the history length an algorithm uses under this config (without building it)
int history_length(const config::RunConfig& cfg);

}  // namespace caerl::algos
