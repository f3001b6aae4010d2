#include "envs/env.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace caerl::envs {

Env::Env(EnvSpec spec) : obs_(static_cast<std::size_t>(spec.obs_dim)), spec_(std::move(spec)) {}

const std::vector<double>& Env::begin_episode() {
  elapsed_ = 0;
  done_ = false;
  ever_reset_ = true;
  return obs_;
}

const std::vector<double>& Env::reset() {
  reset_model(rng_, reset_noise_);
  return begin_episode();
}

const std::vector<double>& Env::reset_to_state(const std::vector<double>& state) {
  const auto expected = this->state().size();
  CAERL_CHECK(state.size() == expected, spec_.id, ": reset_to_state: state has ", state.size(),
              " entries, expected ", expected);
  set_model_state(state);
  return begin_episode();
}

StepResult Env::step(const double* action, std::size_t size) {
  const int t = elapsed_ + 1;
  CAERL_CHECK(ever_reset_, spec_.id, ": step ", t, ": step() called before reset()");
  CAERL_CHECK(!done_, spec_.id, ": step ", t,
              ": step() called after the episode ended (terminated or truncated); call reset()");
  CAERL_CHECK(size == static_cast<std::size_t>(spec_.act_dim), spec_.id, ": step ", t,
              ": action has ", size, " entries, expected ", spec_.act_dim);
  for (std::size_t i = 0; i < size; ++i) {
    CAERL_CHECK(std::isfinite(action[i]), spec_.id, ": step ", t, ": action[", i,
                "] is not finite (", action[i], ")");
  }
  StepResult r = step_model(action);
  elapsed_ = t;
  r.truncated = elapsed_ >= spec_.max_episode_steps;
  done_ = r.terminated || r.truncated;
  return r;
}

}  // namespace caerl::envs
