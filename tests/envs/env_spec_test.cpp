// The Env base class: time limit, terminated vs truncated, bad input, determinism.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "envs/agent_env.h"
#include "envs/registry.h"

using namespace caerl;

namespace {
// an env that terminates on a chosen step, to pin the base class's flag logic
class FakeEnv final : public envs::Env {
 public:
  explicit FakeEnv(int terminate_at) : Env(spec()), terminate_at_(terminate_at) {}
  static envs::EnvSpec spec() {
    envs::EnvSpec s;
    s.id = "Fake-v0";
    s.obs_dim = 1;
    s.act_dim = 1;
    s.act_low = {-1};
    s.act_high = {1};
    s.max_episode_steps = 5;
    return s;
  }
  std::vector<double> state() const override { return {static_cast<double>(t_)}; }

 protected:
  void reset_model(Rng&, bool) override { t_ = 0; }
  void set_model_state(const std::vector<double>& st) override { t_ = static_cast<int>(st[0]); }
  std::string save_model_state() const override { return std::to_string(t_); }
  void load_model_state(const std::string& b) override { t_ = std::stoi(b); }
  envs::StepResult step_model(const double*) override {
    ++t_;
    obs_[0] = t_;
    return {1.0, t_ == terminate_at_, false};
  }

 private:
  int terminate_at_;
  int t_ = 0;
};
}  // namespace

TEST_CASE("the base class truncates at the time limit; both flags can be set", "[unit][envs]") {
  const double a = 0.0;
  FakeEnv never(-1);
  never.reset();
  for (int t = 1; t <= 5; ++t) {
    const auto r = never.step(&a, 1);
    CHECK_FALSE(r.terminated);
    CHECK(r.truncated == (t == 5));
  }
  CHECK(never.episode_over());
  CHECK_THROWS_WITH(never.step(&a, 1),
                    Catch::Contains("Fake-v0: step 6") && Catch::Contains("after the episode ended"));
  never.reset();
  CHECK(never.elapsed_steps() == 0);
  CHECK_FALSE(never.step(&a, 1).truncated);

  FakeEnv last(5);
  last.reset();
  for (int t = 1; t < 5; ++t) last.step(&a, 1);
  const auto r = last.step(&a, 1);
  CHECK(r.terminated);
  CHECK(r.truncated);

  FakeEnv early(2);
  early.reset();
  early.step(&a, 1);
  const auto e = early.step(&a, 1);
  CHECK(e.terminated);
  CHECK_FALSE(e.truncated);
}

TEST_CASE("bad actions raise errors naming the env and the step", "[unit][envs]") {
  auto env = envs::make_env("Hopper-v4");
  const std::vector<double> ok = {0, 0, 0};
  CHECK_THROWS_WITH(env->step(ok), Catch::Contains("Hopper-v4") && Catch::Contains("before reset"));
  env->reset();
  env->step(ok);
  CHECK_THROWS_WITH(env->step(std::vector<double>{0, 0}),
                    Catch::Contains("Hopper-v4: step 2: action has 2 entries, expected 3"));
  CHECK_THROWS_WITH(env->step(std::vector<double>{0, std::nan(""), 0}),
                    Catch::Contains("Hopper-v4: step 2: action[1] is not finite"));
  CHECK_THROWS_WITH(env->step(std::vector<double>{0, 0, std::numeric_limits<double>::infinity()}),
                    Catch::Contains("step 2") && Catch::Contains("not finite"));
  // the failed calls did not advance the env
  CHECK(env->elapsed_steps() == 1);

  envs::AgentEnv agent(envs::make_env("Walker2d-v4"), envs::ObsModel::parse("position", envs::env_spec("Walker2d-v4")),
                       0);
  agent.reset();
  CHECK_THROWS_WITH(agent.step(std::vector<double>(5, 0.0)),
                    Catch::Contains("Walker2d-v4: step 1: action has 5 entries, expected 6"));
  CHECK_THROWS_WITH(agent.step(std::vector<double>(6, std::nan(""))),
                    Catch::Contains("Walker2d-v4: step 1: action[0] is not finite"));
  // an infinite action is refused too, not clipped to a bound
  std::vector<double> inf_action(6, 0.0);
  inf_action[4] = -std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(agent.step(inf_action), Catch::Contains("Walker2d-v4: step 1: action[4] is not finite (-inf)"));
  CHECK(agent.env().elapsed_steps() == 0);
}

TEST_CASE("same seed, same trajectory; different seed, different start", "[unit][envs]") {
  for (const std::string id : {"Hopper-v4", "Walker2d-v4", "Ant-v4", "InvertedPendulum-v4", "Pendulum-v1"}) {
    auto run = [&](std::uint64_t seed) {
      envs::AgentEnv env(envs::make_env(id), envs::ObsModel::parse("full+noise:0.01", envs::env_spec(id)), seed);
      std::vector<double> trace = env.reset();
      std::vector<double> a(static_cast<std::size_t>(env.act_dim()));
      for (int t = 0; t < 50; ++t) {
        for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::sin(0.3 * t + static_cast<double>(i));
        const auto r = env.step(a);
        trace.push_back(r.reward);
        trace.insert(trace.end(), env.observation().begin(), env.observation().end());
        if (r.terminated || r.truncated) env.reset();
      }
      return trace;
    };
    INFO(id);
    CHECK(run(5) == run(5));
    CHECK(run(5) != run(6));
  }
}
