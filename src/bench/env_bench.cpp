#include "bench/env_bench.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <vector>

#include <mujoco/mujoco.h>

#include "core/error.h"
#include "envs/agent_env.h"
#include "envs/mujoco_env.h"
#include "envs/registry.h"

namespace caerl::bench {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// episode start states and lengths of one pass, for the raw replay
struct Episodes {
  std::vector<std::vector<double>> starts;
  std::vector<long> lengths;
  std::vector<double> final_state;  // state after the last step
};

// one timed pass of Env::step over the action sequence; optionally records the episodes
double run_env(envs::Env& env, const std::vector<double>& actions, long steps, std::uint64_t seed, Episodes* record) {
  const auto na = static_cast<std::size_t>(env.spec().act_dim);
  env.seed(seed);
  const auto t0 = Clock::now();
  env.reset();
  if (record) record->starts.push_back(env.state());
  long len = 0;
  for (long t = 0; t < steps; ++t) {
    const envs::StepResult r = env.step(&actions[static_cast<std::size_t>(t) * na], na);
    ++len;
    if (r.terminated || r.truncated) {
      env.reset();
      if (record) {
        record->lengths.push_back(len);
        record->starts.push_back(env.state());
      }
      len = 0;
    }
  }
  const double s = seconds_since(t0);
  if (record) {
    record->lengths.push_back(len);
    record->final_state = env.state();
  }
  return s;
}

// the same trajectory with nothing but MuJoCo calls: per episode mj_resetData + state + mj_forward,
// per step ctrl + frame_skip x mj_step; episode ends at the recorded step counts
double run_raw(const mjModel* m, int frame_skip, const std::vector<double>& actions, const Episodes& episodes,
               std::vector<double>* final_state) {
  mjData* d = mj_makeData(m);
  const auto nu = static_cast<std::size_t>(m->nu);
  const auto nq = static_cast<std::size_t>(m->nq);
  const auto t0 = Clock::now();
  std::size_t k = 0;
  for (std::size_t e = 0; e < episodes.lengths.size(); ++e) {
    const std::vector<double>& start = episodes.starts[e];
    mj_resetData(m, d);
    std::copy(start.begin(), start.begin() + static_cast<long>(nq), d->qpos);
    std::copy(start.begin() + static_cast<long>(nq), start.end(), d->qvel);
    mj_forward(m, d);
    for (long t = 0; t < episodes.lengths[e]; ++t, ++k) {
      std::copy(&actions[k * nu], &actions[k * nu] + nu, d->ctrl);
      for (int i = 0; i < frame_skip; ++i) mj_step(m, d);
    }
  }
  const double s = seconds_since(t0);
  final_state->assign(d->qpos, d->qpos + m->nq);
  final_state->insert(final_state->end(), d->qvel, d->qvel + m->nv);
  mj_deleteData(d);
  return s;
}

}  // namespace

EnvBenchResult bench_env(const std::string& id, long steps, int rounds, std::uint64_t seed) {
  CAERL_CHECK(steps > 0, "bench env: --steps must be positive");
  CAERL_CHECK(rounds > 0, "bench env: --rounds must be positive");
  auto env = envs::make_env(id);
  const envs::EnvSpec& spec = env->spec();
  const auto na = static_cast<std::size_t>(spec.act_dim);

  // uniform random actions over the whole box, drawn once
  Rng rng(derive_seed(seed, "bench-actions"));
  std::vector<double> actions(static_cast<std::size_t>(steps) * na);
  for (std::size_t i = 0; i < actions.size(); ++i) {
    actions[i] = rng.uniform(spec.act_low[i % na], spec.act_high[i % na]);
  }
  std::vector<double> unit(actions.size());
  for (std::size_t i = 0; i < unit.size(); ++i) unit[i] = rng.uniform(-1.0, 1.0);

  EnvBenchResult res;
  res.id = id;
  res.steps = steps;

  // a recording pass (also the warm-up): episode starts and lengths for the raw replay
  Episodes episodes;
  run_env(*env, actions, steps, seed, &episodes);
  res.episodes = static_cast<int>(episodes.lengths.size());

  const auto* menv = dynamic_cast<const envs::MujocoEnv*>(env.get());
  envs::AgentEnv agent(envs::make_env(id), envs::ObsModel::parse("position", spec), seed);

  double best_env = std::numeric_limits<double>::infinity();
  double best_raw = best_env;
  double best_agent = best_env;
  std::vector<double> raw_final;
  for (int r = 0; r < rounds; ++r) {
    best_env = std::min(best_env, run_env(*env, actions, steps, seed, nullptr));
    if (menv) {
      best_raw = std::min(best_raw, run_raw(menv->model(), menv->frame_skip(), actions, episodes, &raw_final));
      // the comparison is only fair on the very same trajectory
      CAERL_CHECK(raw_final == episodes.final_state, "bench env: the raw replay of ", id,
                  " diverged from the env's trajectory");
    }
    const auto t0 = Clock::now();
    agent.reset();
    for (long t = 0; t < steps; ++t) {
      const auto s = agent.step(&unit[static_cast<std::size_t>(t) * na], na);
      if (s.terminated || s.truncated) agent.reset();
    }
    best_agent = std::min(best_agent, seconds_since(t0));
  }

  const auto n = static_cast<double>(steps);
  res.env_steps_per_s = n / best_env;
  res.agent_steps_per_s = n / best_agent;
  if (menv) {
    res.frame_skip = menv->frame_skip();
    res.raw_env_steps_per_s = n / best_raw;
    res.mj_steps_per_s = n * res.frame_skip / best_raw;
    res.overhead = best_env / best_raw;
  }
  return res;
}

}  // namespace caerl::bench
