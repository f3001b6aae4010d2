#include "envs/agent_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>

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
  this->seed(seed);
}

void AgentEnv::seed(std::uint64_t seed) {
  env_->seed(derive_seed(seed, "reset"));
  obs_rng_.reseed(derive_seed(seed, "obs"));
}

const std::vector<double>& AgentEnv::reset() {
  model_.apply(env_->reset(), obs_, obs_rng_);
  return obs_;
}

std::string AgentEnv::save_state() const {
  std::string s;
  const Rng::State st = obs_rng_.state();
  s.append(reinterpret_cast<const char*>(&st), sizeof st);
  const auto n = static_cast<std::uint32_t>(obs_.size());
  s.append(reinterpret_cast<const char*>(&n), sizeof n);
  s.append(reinterpret_cast<const char*>(obs_.data()), obs_.size() * sizeof(double));
  s += env_->save_state();
  return s;
}

void AgentEnv::load_state(const std::string& bytes) {
  Rng::State st;
  std::uint32_t n = 0;
  CAERL_CHECK(bytes.size() >= sizeof st + sizeof n, env_->id(), ": saved agent env state is truncated");
  std::memcpy(&st, bytes.data(), sizeof st);
  std::memcpy(&n, bytes.data() + sizeof st, sizeof n);
  const std::size_t off = sizeof st + sizeof n;
  CAERL_CHECK(n == static_cast<std::uint32_t>(model_.dim()) && bytes.size() >= off + n * sizeof(double), env_->id(),
              ": saved agent env state has another observation model");
  obs_rng_.set_state(st);
  obs_.resize(n);
  std::memcpy(obs_.data(), bytes.data() + off, n * sizeof(double));
  env_->load_state(bytes.substr(off + n * sizeof(double)));
}

StepResult AgentEnv::step(const double* action, std::size_t size) {
  const EnvSpec& spec = env_->spec();
  const int t = env_->elapsed_steps() + 1;
  // checked before clipping, which would turn +-inf into a bound
  check_action(spec, t, action, size);
  scale_action(spec, action, env_action_.data());
  const StepResult r = env_->step(env_action_.data(), env_action_.size());
  model_.apply(env_->observation(), obs_, obs_rng_);
  return r;
}

}  // namespace caerl::envs
