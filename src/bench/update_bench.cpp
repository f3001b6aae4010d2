#include "bench/update_bench.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "algos/algorithm.h"
#include "buffer/replay_buffer.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/rng.h"
#include "envs/agent_env.h"
#include "envs/registry.h"

namespace caerl::bench {

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// fills the buffer with random-policy steps of the real env
void fill(buffer::ReplayBuffer& buf, envs::AgentEnv& env, long steps, Rng& rng) {
  std::vector<float> o(static_cast<std::size_t>(env.obs_dim())), a(static_cast<std::size_t>(env.act_dim()));
  std::vector<double> ad(a.size());
  auto to_f = [&](const std::vector<double>& x) {
    for (std::size_t i = 0; i < x.size(); ++i) o[i] = static_cast<float>(x[i]);
  };
  to_f(env.reset());
  buf.start_episode(o.data());
  for (long t = 0; t < steps; ++t) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i] = static_cast<float>(rng.uniform(-1.0, 1.0));
      ad[i] = a[i];
    }
    const auto r = env.step(ad);
    to_f(env.observation());
    buf.add_step(a.data(), static_cast<float>(r.reward), r.terminated, r.truncated, o.data());
    if (r.terminated || r.truncated) {
      to_f(env.reset());
      buf.start_episode(o.data());
    }
  }
}

std::string run_command(const std::string& cmd) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  CAERL_CHECK(p, "bench: cannot run: ", cmd);
  std::string out;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p.get())) out += buf.data();
  return out;
}

}  // namespace

UpdateBenchResult bench_update(const UpdateBenchOptions& o) {
  std::vector<std::string> sets = {"algo.name=" + o.algo, "env.id=" + o.env, "env.obs=" + o.obs};
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  config::RunConfig cfg = config::parse_run_config_string("", "bench", sets);
  if (o.batch > 0) cfg.train.batch_size = o.batch;
  envs::AgentEnv env(envs::make_env(cfg.env.id), envs::ObsModel::parse(cfg.env.obs, envs::env_spec(cfg.env.id)), 0);
  auto algo = algos::make_algorithm(cfg, {env.obs_dim(), env.act_dim()});
  const int N = algo->history();
  const auto mode = buffer::parse_episode_start(cfg.buffer.episode_start);

  buffer::ReplayBuffer buf(env.obs_dim(), env.act_dim(), 100000);
  Rng rng(1);
  fill(buf, env, 20000, rng);

  UpdateBenchResult r;
  r.batch = static_cast<int>(cfg.train.batch_size);
  r.obs_dim = env.obs_dim();
  r.act_dim = env.act_dim();
  r.history = N;
  buffer::Batch batch;
  buffer::SequenceBatch seq;
  const int L = algo->sequence_length();
  auto sample = [&] {
    if (L > 0) {
      buf.sample_sequences(r.batch, L, rng, seq);
    } else {
      buf.sample(r.batch, N, mode, rng, batch);
    }
  };
  auto update = [&] { return L > 0 ? algo->update_sequences(seq) : algo->update(batch); };
  for (int i = 0; i < 20; ++i) {  // warm-up
    sample();
    r.warmup_losses.push_back(update().critic_loss);
  }
  std::vector<double> both, upd, samp;
  for (int k = 0; k < o.rounds; ++k) {
    double ts = 0, tu = 0;
    for (int i = 0; i < o.updates; ++i) {
      auto t0 = Clock::now();
      sample();
      auto t1 = Clock::now();
      update();
      auto t2 = Clock::now();
      ts += std::chrono::duration<double>(t1 - t0).count();
      tu += std::chrono::duration<double>(t2 - t1).count();
    }
    both.push_back(o.updates / (ts + tu));
    upd.push_back(o.updates / tu);
    samp.push_back(1e6 * ts / o.updates);
  }
  r.updates_per_s = median(both);
  r.update_only_per_s = median(upd);
  r.sample_us = median(samp);

  const bool lstm = o.algo == "lstm_td3";  // its own script: histories of N steps, reference sizes
  const bool rmf = o.algo == "rmf";  // pomdp-baselines' recurrent TD3 on subsequences of L steps
  if (!o.python.empty() && (o.algo == "td3" || o.algo == "fw_td3" || lstm || rmf)) {
    const std::string script =
        (std::filesystem::path(o.script_dir) / (lstm ? "lstm_td3_update.py" : rmf ? "rmf_update.py" : "td3_update.py")).string();
    CAERL_CHECK(std::filesystem::exists(script), "bench: Python reference not found at ", script);
    // FW-TD3 is TD3 on the concatenated window: the same update with (N + 1) * obs_dim inputs
    const std::string cmd = o.python + " " + script + " --obs-dim " +
                            std::to_string((lstm ? 1 : N + 1) * r.obs_dim) + " --act-dim " +
                            std::to_string(r.act_dim) + " --batch " + std::to_string(r.batch) +
                            (lstm ? " --history " + std::to_string(N) : std::string()) +
                            (rmf ? " --seq-len " + std::to_string(L) : std::string()) +
                            " --updates " + std::to_string(o.updates) + " --rounds " +
                            std::to_string(o.rounds) + " 2>&1";
    r.python_line = run_command(cmd);
    const auto pos = r.python_line.find(": ");
    if (pos != std::string::npos) r.python_updates_per_s = std::atof(r.python_line.c_str() + pos + 2);
    CAERL_CHECK(r.python_updates_per_s > 0, "bench: Python reference failed:\n", r.python_line);
  }
  return r;
}

}  // namespace caerl::bench
