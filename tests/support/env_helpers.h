// Shared helpers for the env tests: the ENV_SPEC section 7 regression protocol and noise stats.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "envs/env.h"
#include "envs/registry.h"

namespace caerl::testing {

// ENV_SPEC 7: action at step t (t = 0, 1, ...) for actuator i is 0.5 sin(0.1 t + i) * high_i
inline std::vector<double> spec_action(const envs::EnvSpec& s, int t) {
  std::vector<double> a(static_cast<std::size_t>(s.act_dim));
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = 0.5 * std::sin(0.1 * t + static_cast<double>(i)) * s.act_high[i];
  }
  return a;
}

struct Rollout {
  std::vector<double> rewards;
  std::vector<std::vector<double>> obs;  // after each step
  bool terminated = false;
  bool truncated = false;
  int steps = 0;
  double ret = 0.0;
};

// steps until the episode ends or max_steps, from the env's current state
inline Rollout roll(envs::Env& env, int max_steps) {
  Rollout r;
  for (int t = 0; t < max_steps; ++t) {
    const auto res = env.step(spec_action(env.spec(), t));
    r.rewards.push_back(res.reward);
    r.obs.push_back(env.observation());
    r.ret += res.reward;
    r.steps = t + 1;
    if (res.terminated || res.truncated) {
      r.terminated = res.terminated;
      r.truncated = res.truncated;
      break;
    }
  }
  return r;
}

// a noise-free reset from qpos0 / qvel0, then the ENV_SPEC action sequence
inline Rollout spec_rollout(const std::string& id, int max_steps = 1000) {
  auto env = envs::make_env(id);
  env->set_reset_noise(false);
  env->reset();
  return roll(*env, max_steps);
}

inline double sum_first(const std::vector<double>& v, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = 0; i < n && i < v.size(); ++i) s += v[i];
  return s;
}

struct Moments {
  double mean = 0, var = 0, min = 1e300, max = -1e300;
};
inline Moments moments(const std::vector<double>& x) {
  Moments m;
  for (double v : x) {
    m.mean += v;
    m.min = std::min(m.min, v);
    m.max = std::max(m.max, v);
  }
  m.mean /= static_cast<double>(x.size());
  for (double v : x) m.var += (v - m.mean) * (v - m.mean);
  m.var /= static_cast<double>(x.size() - 1);
  return m;
}

// the reset noise of many resets: per state entry, (state - noise-free state)
inline std::vector<std::vector<double>> reset_noise_samples(const std::string& id, int n) {
  auto env = envs::make_env(id);
  env->set_reset_noise(false);
  env->reset();
  const std::vector<double> base = env->state();
  env->set_reset_noise(true);
  env->seed(123);
  std::vector<std::vector<double>> per_entry(base.size());
  for (int k = 0; k < n; ++k) {
    env->reset();
    const auto s = env->state();
    for (std::size_t i = 0; i < s.size(); ++i) per_entry[i].push_back(s[i] - base[i]);
  }
  return per_entry;
}

}  // namespace caerl::testing
