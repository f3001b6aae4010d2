// Tiny envs for behaviour tests, registered explicitly (register_toy_envs()):
//   ToyBandit-v0  one-step contextual bandit: obs c ~ U(-1, 1), reward -(a - c)^2
//   ToyNaN-v0     like the bandit but from each instance's 50th step on the reward is NaN: training
//                 (or an evaluation that gets there) must stop at once, storing nothing
//   ToyHuge-v0    like the bandit but the reward is 1e30: the critic's loss overflows (inf)
//   ToyNaNObs-v0  like the bandit but the terminal observation is NaN (a diverged simulation that
//                 ends the episode, as Ant-v4 does): stored as 0, training goes on
//   ToyCue-v0     a memory POMDP (below)
//   ToyDelay-v0   fully observed, but the reward for the first action comes 3 steps later (below)
#pragma once

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "envs/env.h"
#include "envs/registry.h"

namespace caerl::testing {

class BanditEnv : public envs::Env {
 public:
  // a toy's spec: one action in [-1, 1], every observation entry a "position"
  static envs::EnvSpec make_spec(const std::string& id, int obs_dim = 1, int episode_steps = 1) {
    envs::EnvSpec s;
    s.id = id;
    s.replicates = "caerl test toy";
    s.obs_dim = obs_dim;
    s.act_dim = 1;
    s.act_low = {-1.0};
    s.act_high = {1.0};
    s.dt = 1.0;
    s.max_episode_steps = episode_steps;
    s.position = {0, obs_dim};
    s.velocity = {obs_dim, 0};
    return s;
  }
  enum class Mode { kPlain, kNanReward, kHugeReward, kNanFinalObs };
  explicit BanditEnv(const std::string& id, Mode mode) : Env(make_spec(id)), mode_(mode) {}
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
    ++steps_;
    r.reward = mode_ == Mode::kNanReward && steps_ >= 50 ? std::numeric_limits<double>::quiet_NaN()
               : mode_ == Mode::kHugeReward              ? 1e30
                                                         : -(a[0] - c_) * (a[0] - c_);
    r.terminated = true;
    obs_[0] = mode_ == Mode::kNanFinalObs ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    return r;
  }
  std::string save_model_state() const override { return std::string(reinterpret_cast<const char*>(&c_), sizeof c_); }
  void load_model_state(const std::string& b) override { std::memcpy(&c_, b.data(), sizeof c_); }

 private:
  Mode mode_;
  double c_ = 0.0;
  long steps_ = 0;  // this instance's, for ToyNaN-v0 (not saved: the tests never resume it)
};

// ToyCue-v0, a POMDP: a cue c = +-1 is visible only in the first observation; the episode lasts 4
// steps and only the last one pays, a * c. A memoryless policy scores 0 on average (it cannot
// know c at step 3); one that remembers scores up to 1. obs = [cue or 0, t / 4].
class CueEnv : public envs::Env {
 public:
  static envs::EnvSpec make_spec() { return BanditEnv::make_spec("ToyCue-v0", 2, 4); }
  CueEnv() : Env(make_spec()) {}
  std::vector<double> state() const override { return {cue_, static_cast<double>(t_)}; }

 protected:
  void reset_model(Rng& rng, bool noise) override {
    cue_ = (!noise || rng.bernoulli(0.5)) ? 1.0 : -1.0;
    t_ = 0;
    write();
  }
  void set_model_state(const std::vector<double>& s) override {
    cue_ = s[0];
    t_ = static_cast<int>(s[1]);
    write();
  }
  envs::StepResult step_model(const double* a) override {
    envs::StepResult r;
    ++t_;
    r.reward = t_ == 4 ? a[0] * cue_ : 0.0;
    r.terminated = t_ == 4;
    write();
    return r;
  }
  std::string save_model_state() const override {
    std::string s(sizeof cue_ + sizeof t_, '\0');
    std::memcpy(s.data(), &cue_, sizeof cue_);
    std::memcpy(s.data() + sizeof cue_, &t_, sizeof t_);
    return s;
  }
  void load_model_state(const std::string& b) override {
    std::memcpy(&cue_, b.data(), sizeof cue_);
    std::memcpy(&t_, b.data() + sizeof cue_, sizeof t_);
  }

 private:
  void write() {
    obs_[0] = t_ == 0 ? cue_ : 0.0;
    obs_[1] = t_ / 4.0;
  }
  double cue_ = 1.0;
  int t_ = 0;
};

// ToyDelay-v0, a delayed reward: a goal g = +-1 is observed throughout; the first action sets
// x = a_0 (observed from then on), the next three actions do nothing, and only the fourth step
// pays -(x - g)^2. obs = [x (0 before it is set), g, t / 4]. The state is fully observed, but
// the only action that matters is paid 3 steps later: its value reaches Q(s_0, a_0) through
// three bootstrapped targets (with gamma 0 only the critic's generalisation can carry it).
class DelayEnv : public envs::Env {
 public:
  static envs::EnvSpec make_spec() { return BanditEnv::make_spec("ToyDelay-v0", 3, 4); }
  DelayEnv() : Env(make_spec()) {}
  std::vector<double> state() const override { return {x_, goal_, static_cast<double>(t_)}; }

 protected:
  void reset_model(Rng& rng, bool noise) override {
    goal_ = (!noise || rng.bernoulli(0.5)) ? 1.0 : -1.0;
    x_ = 0.0;
    t_ = 0;
    write();
  }
  void set_model_state(const std::vector<double>& s) override {
    x_ = s[0];
    goal_ = s[1];
    t_ = static_cast<int>(s[2]);
    write();
  }
  envs::StepResult step_model(const double* a) override {
    envs::StepResult r;
    if (t_ == 0) x_ = a[0];
    ++t_;
    r.reward = t_ == 4 ? -(x_ - goal_) * (x_ - goal_) : 0.0;
    r.terminated = t_ == 4;
    write();
    return r;
  }
  std::string save_model_state() const override {
    const double v[3] = {x_, goal_, static_cast<double>(t_)};
    return std::string(reinterpret_cast<const char*>(v), sizeof v);
  }
  void load_model_state(const std::string& b) override {
    double v[3];
    std::memcpy(v, b.data(), sizeof v);
    x_ = v[0];
    goal_ = v[1];
    t_ = static_cast<int>(v[2]);
  }

 private:
  void write() {
    obs_[0] = x_;
    obs_[1] = goal_;
    obs_[2] = t_ / 4.0;
  }
  double x_ = 0.0, goal_ = 1.0;
  int t_ = 0;
};

inline void register_toy_envs() {
  static bool done = false;
  if (done) return;
  done = true;
  using Mode = BanditEnv::Mode;
  for (const auto& [id, mode] :
       {std::pair{"ToyBandit-v0", Mode::kPlain}, std::pair{"ToyNaN-v0", Mode::kNanReward},
        std::pair{"ToyHuge-v0", Mode::kHugeReward}, std::pair{"ToyNaNObs-v0", Mode::kNanFinalObs}}) {
    const std::string name = id;
    const Mode m = mode;
    envs::register_env(BanditEnv::make_spec(name),
                       [name, m](const std::string&) { return std::make_unique<BanditEnv>(name, m); });
  }
  envs::register_env(CueEnv::make_spec(), [](const std::string&) { return std::make_unique<CueEnv>(); });
  envs::register_env(DelayEnv::make_spec(), [](const std::string&) { return std::make_unique<DelayEnv>(); });
}

}  // namespace caerl::testing
