// What an agent talks to: an Env seen through an observation model, with actions in [-1, 1]
// mapped to the actuator bounds by one adapter (clipped to the box first, so ctrl_cost never
// sees out-of-range values; ENV_SPEC section 8).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "envs/env.h"
#include "envs/observation.h"

namespace caerl::envs {

class AgentEnv {
 public:
  // seeds the reset noise and the observation model from `seed` (independent streams)
  AgentEnv(std::unique_ptr<Env> env, ObsModel model, std::uint64_t seed);

  // re-seeds the reset noise and the observation model (independent streams derived from seed)
  void seed(std::uint64_t seed);
  const std::vector<double>& reset();
  // action in [-1, 1]^act_dim (clipped); throws caerl::Error for a wrong size or non-finite entry
  StepResult step(const double* action, std::size_t size);
  StepResult step(const std::vector<double>& action) { return step(action.data(), action.size()); }

  const std::vector<double>& observation() const { return obs_; }
  int obs_dim() const { return model_.dim(); }
  int act_dim() const { return env_->spec().act_dim; }
  const ObsModel& obs_model() const { return model_; }
  Env& env() { return *env_; }
  const Env& env() const { return *env_; }
  // the last action passed to the env, in its own units
  const std::vector<double>& env_action() const { return env_action_; }

  Rng& obs_rng() { return obs_rng_; }

  // env state, observation-model RNG and the current observation (checkpoints)
  std::string save_state() const;
  void load_state(const std::string& bytes);

 private:
  std::unique_ptr<Env> env_;
  ObsModel model_;
  Rng obs_rng_;
  std::vector<double> obs_;
  std::vector<double> env_action_;
  std::vector<double> center_, half_range_;
};

// [-1, 1] -> [low, high]: center + a * half_range (exact for symmetric bounds: a * high)
void scale_action(const EnvSpec& spec, const double* unit, double* out);

}  // namespace caerl::envs
