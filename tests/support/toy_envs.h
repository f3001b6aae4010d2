// Tiny envs for behaviour tests, registered explicitly (register_toy_envs()):
//   ToyBandit-v0  one-step contextual bandit: obs c ~ U(-1, 1), reward -(a - c)^2
//   ToyNaN-v0     like the bandit but the reward is NaN: training must stop with a clear error
#pragma once

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "envs/env.h"
#include "envs/registry.h"

namespace caerl::testing {

class BanditEnv : public envs::Env {
 public:
  static envs::EnvSpec make_spec(const std::string& id) {
    envs::EnvSpec s;
    s.id = id;
    s.replicates = "caerl test toy";
    s.obs_dim = 1;
    s.act_dim = 1;
    s.act_low = {-1.0};
    s.act_high = {1.0};
    s.dt = 1.0;
    s.max_episode_steps = 1;
    s.position = {0, 1};
    s.velocity = {1, 0};
    return s;
  }
  explicit BanditEnv(const std::string& id, bool nan_reward) : Env(make_spec(id)), nan_(nan_reward) {}
  std::vector<double> state() const override { return {c_}; }

 protected:
  void reset_model(Rng& rng, bool noise) override {
    c_ = noise ? rng.uniform(-1.0, 1.0) : 0.5;
    obs_[0] = c_;
  }
  void set_model_state(const std::vector<double>& s) override {
    c_ = s[0];
    obs_[0] = c_;
  }
  envs::StepResult step_model(const double* a) override {
    envs::StepResult r;
    r.reward = nan_ ? std::numeric_limits<double>::quiet_NaN() : -(a[0] - c_) * (a[0] - c_);
    r.terminated = true;
    obs_[0] = 0.0;
    return r;
  }
  std::string save_model_state() const override {
    return std::string(reinterpret_cast<const char*>(&c_), sizeof c_);
  }
  void load_model_state(const std::string& b) override { std::memcpy(&c_, b.data(), sizeof c_); }

 private:
  bool nan_;
  double c_ = 0.0;
};

inline void register_toy_envs() {
  static bool done = false;
  if (done) return;
  done = true;
  envs::register_env(BanditEnv::make_spec("ToyBandit-v0"),
                     [](const std::string&) { return std::make_unique<BanditEnv>("ToyBandit-v0", false); });
  envs::register_env(BanditEnv::make_spec("ToyNaN-v0"),
                     [](const std::string&) { return std::make_unique<BanditEnv>("ToyNaN-v0", true); });
}

}  // namespace caerl::testing
