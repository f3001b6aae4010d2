#include "envs/agent_env.h"

#include <algorithm>

#include "core/error.h"

namespace caerl::envs {

void scale_action(const EnvSpec& spec, const double* unit, double* out) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(spec.act_dim); ++i) {
    const double center = 0.5 * (spec.act_high[i] + spec.act_low[i]);
    const double half = 0.5 * (spec.act_high[i] - spec.act_low[i]);
    out[i] = center + std::clamp(unit[i], -1.0, 1.0) * half;
  }
}

AgentEnv::AgentEnv(std::unique_ptr<Env> env, ObsModel model, std::uint64_t seed)
    : env_(std::move(env)),
      model_(std::move(model)),
      obs_rng_(derive_seed(seed, "obs")),
      env_action_(static_cast<std::size_t>(env_->spec().act_dim)) {
  env_->seed(derive_seed(seed, "reset"));
}

const std::vector<double>& AgentEnv::reset() {
  model_.apply(env_->reset(), obs_, obs_rng_);
  return obs_;
}

StepResult AgentEnv::step(const double* action, std::size_t size) {
  const EnvSpec& spec = env_->spec();
  const int t = env_->elapsed_steps() + 1;
  CAERL_CHECK(size == static_cast<std::size_t>(spec.act_dim), spec.id, ": step ", t,
              ": action has ", size, " entries, expected ", spec.act_dim);
  scale_action(spec, action, env_action_.data());  // NaN stays NaN: Env::step reports it
  const StepResult r = env_->step(env_action_.data(), env_action_.size());
  model_.apply(env_->observation(), obs_, obs_rng_);
  return r;
}

}  // namespace caerl::envs
