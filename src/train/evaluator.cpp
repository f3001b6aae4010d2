#include "train/evaluator.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "buffer/history.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/rng.h"
#include "envs/registry.h"
#include "train/run_dir.h"

namespace caerl::train {

namespace fs = std::filesystem;

namespace {

void uniform_action(Rng& rng, std::vector<float>& a) {
  for (float& v : a) v = static_cast<float>(rng.uniform(-1.0, 1.0));
}

}  // namespace

std::unique_ptr<envs::AgentEnv> make_agent_env(const config::RunConfig& cfg, std::uint64_t seed) {
  envs::EnvOptions eo;
  eo.asset_dir = cfg.env.assets;
  auto env = envs::make_env(cfg.env.id, eo);
  auto model = envs::ObsModel::parse(cfg.env.obs, env->spec());
  return std::make_unique<envs::AgentEnv>(std::move(env), std::move(model), seed);
}

EvalResult run_evaluation(algos::Algorithm& algo, envs::AgentEnv& env, int episodes, std::uint64_t seed,
                          buffer::EpisodeStart mode, std::FILE* trajectory, const EvalObserver& observer) {
  const int N = algo.history();
  const auto ctx = algos::ActContext::kEval;
  env.seed(derive_seed(seed, "eval"));
  Rng prefix_rng(derive_seed(seed, "eval-prefix"));
  buffer::HistoryWindow hist(N, env.obs_dim(), env.act_dim());
  std::vector<float> a(static_cast<std::size_t>(env.act_dim())), prev(a.size());
  std::vector<double> returns, lengths;
  if (trajectory != nullptr) {
    std::fprintf(trajectory, "episode,t");
    for (int i = 0; i < env.obs_dim(); ++i) std::fprintf(trajectory, ",obs_%d", i);
    for (int i = 0; i < env.act_dim(); ++i) std::fprintf(trajectory, ",action_%d", i);
    std::fprintf(trajectory, ",reward\n");
  }
  for (int k = 0; k < episodes; ++k) {
    hist.reset(env.reset().data());
    algo.begin_episode(ctx);
    std::fill(prev.begin(), prev.end(), 0.0f);
    float prev_reward = 0.0f;
    double ret = 0.0;
    int len = 0;
    EvalStep step;
    step.env = &env;
    step.episode = k;
    if (observer) observer(step);
    for (;;) {
      const algos::ActInput in{hist.obs(), hist.past_act(), hist.mask(), prev.data(), prev_reward};
      if (mode == buffer::EpisodeStart::kRandomPrefix && len < N) {
        uniform_action(prefix_rng, a);
        algo.observe(in, a.data(), ctx);
      } else {
        algo.act(in, a.data(), ctx);
      }
      std::vector<double> ad(a.begin(), a.end());
      const auto r = env.step(ad);
      if (trajectory != nullptr) {
        std::fprintf(trajectory, "%d,%d", k, len);
        const float* o = hist.obs() + static_cast<std::ptrdiff_t>(N) * env.obs_dim();  // o_t
        for (int i = 0; i < env.obs_dim(); ++i) std::fprintf(trajectory, ",%.9g", static_cast<double>(o[i]));
        for (float v : a) std::fprintf(trajectory, ",%.9g", static_cast<double>(v));
        std::fprintf(trajectory, ",%.17g\n", r.reward);
      }
      // a NaN return would reach metrics.csv as an empty cell, which no report can score
      CAERL_CHECK(std::isfinite(r.reward), env.env().id(), ": evaluation episode ", k + 1, ", step ", len + 1,
                  ": the environment returned a non-finite reward (", r.reward,
                  "): the simulation diverged under the policy");
      hist.push(a.data(), env.observation().data());
      prev = a;
      prev_reward = static_cast<float>(r.reward);
      ret += r.reward;
      ++len;
      if (observer) {
        step.t = len;
        step.episode_return = ret;
        observer(step);
      }
      if (r.terminated || r.truncated) break;
    }
    returns.push_back(ret);
    lengths.push_back(len);
  }
  EvalResult e;
  e.episodes = episodes;
  for (std::size_t i = 0; i < returns.size(); ++i) {
    e.return_mean += returns[i];
    e.length_mean += lengths[i];
  }
  e.return_mean /= episodes;
  e.length_mean /= episodes;
  for (double r : returns) e.return_std += (r - e.return_mean) * (r - e.return_mean);
  e.return_std = std::sqrt(e.return_std / episodes);  // population std over episodes
  return e;
}

std::string checkpoint_difference(const Checkpoint& c, const config::RunConfig& cfg) {
  if (c.config_hash == config::config_hash(cfg)) return "";
  const auto it = c.sections.find("config");
  if (it != c.sections.end()) {
    try {
      // a checkpoint hashed when more settings counted (in older builds train.checkpoint_every
      // and train.log_every did) fits a config that differs from its own only in those
      return config::first_difference(config::parse_saved_run_config_string(it->second, "<checkpoint>"), cfg,
                                      "checkpoint", "now");
    } catch (const Error&) {
      // an older build's config, no longer readable: the hashes below
    }
  }
  return "hash " + std::to_string(c.config_hash) + ", now " + std::to_string(config::config_hash(cfg));
}

EvalResult evaluate_run(const std::string& run_dir, int episodes, const std::string& checkpoint,
                        const std::string& trajectory, AttentionRecord* attention, const EvalObserver& observer) {
  const std::string cfg_path = run_config_path(run_dir);
  const config::RunConfig cfg = config::load_saved_run_config(cfg_path, {});
  const std::string ckpt_path = checkpoint.empty() ? latest_checkpoint_path(run_dir) : checkpoint;
  std::error_code ec;
  CAERL_CHECK(!checkpoint.empty() || fs::exists(ckpt_path, ec), run_dir,
              ": the run has no checkpoint yet (it writes checkpoints/latest.ckpt every train.checkpoint_every = ",
              cfg.train.checkpoint_every, " steps and when it stops); train it further (caerl train --resume ", run_dir,
              ") or give --checkpoint FILE");
  const Checkpoint c = read_checkpoint(ckpt_path);
  const std::string diff = checkpoint_difference(c, cfg);
  CAERL_CHECK(diff.empty(), "checkpoint ", ckpt_path, " was written by a different config than ", cfg_path, " (", diff,
              ")");
  CAERL_CHECK(c.sections.count("algo"), "checkpoint ", ckpt_path, ": no algorithm state");
  auto env = make_agent_env(cfg, static_cast<std::uint64_t>(cfg.seed));
  auto algo = algos::make_algorithm(cfg, {env->obs_dim(), env->act_dim()});
  std::istringstream is(c.sections.at("algo"));
  algo->load(is);
  if (attention != nullptr) {
    algo->record_attention(&attention->weights);
    attention->layout = algo->attention_layout();
    attention->algo = cfg.algo.name;
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> traj(nullptr, std::fclose);
  if (!trajectory.empty()) {
    // a new file, or one outside the run directory: never the run's own results or checkpoints
    CAERL_CHECK(!fs::equivalent(trajectory, ckpt_path, ec), trajectory,
                ": is the checkpoint being evaluated; give --trajectory a new file");
    if (fs::exists(trajectory, ec)) {
      const fs::path t = fs::weakly_canonical(trajectory, ec), d = fs::weakly_canonical(run_dir, ec);
      const auto rel = t.lexically_relative(d);
      CAERL_CHECK(rel.empty() || *rel.begin() == "..", trajectory, ": an existing file of the run directory ", run_dir,
                  " (--trajectory would overwrite it); give a new file, or one outside the run directory");
    }
    traj.reset(std::fopen(trajectory.c_str(), "w"));
    CAERL_CHECK(traj != nullptr, trajectory, ": cannot write the trajectory file (", std::strerror(errno), ")");
  }
  EvalObserver with_run;
  if (observer) {
    with_run = [&](const EvalStep& s) {
      EvalStep full = s;
      full.algo = cfg.algo.name;
      full.seed = static_cast<std::int64_t>(cfg.seed);
      full.checkpoint_step = c.step;
      observer(full);
    };
  }
  EvalResult e = run_evaluation(*algo, *env, episodes > 0 ? episodes : static_cast<int>(cfg.eval.episodes),
                                static_cast<std::uint64_t>(cfg.seed),
                                buffer::parse_episode_start(cfg.buffer.episode_start), traj.get(), with_run);
  if (traj != nullptr) {
    const bool failed = std::ferror(traj.get()) != 0;
    CAERL_CHECK(std::fclose(traj.release()) == 0 && !failed, trajectory, ": write failed (disk full?)");
  }
  e.checkpoint_step = c.step;
  return e;
}

}  // namespace caerl::train
