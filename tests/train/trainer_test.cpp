// The trainer: learning on a toy, determinism, checkpoint round-trip and refusal, NaN stop.
#include "train/trainer.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "config/yaml_reader.h"
#include "support/toy_envs.h"
#include "train/checkpoint.h"

using namespace caerl;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

config::RunConfig toy_config(const std::string& env, std::int64_t steps) {
  testing::register_toy_envs();
  return config::parse_run_config_string(
      "env: {id: " + env +
          "}\n"
          "algo: {name: td3, hidden: [32, 32]}\n"
          "train: {total_steps: " +
          std::to_string(steps) +
          ", start_steps: 200, batch_size: 32, checkpoint_every: 400, log_every: 1000000}\n"
          "eval: {every: 400, episodes: 20}\n",
      "toy.yaml");
}

train::TrainOptions quiet(const std::string& dir) {
  fs::remove_all(dir);
  train::TrainOptions o;
  o.run_dir = dir;
  o.quiet = true;
  return o;
}

// options that resume the run in `dir` (quietly)
train::TrainOptions resume_in(const std::string& dir) {
  train::TrainOptions o;
  o.run_dir = dir;
  o.quiet = true;
  o.resume = true;
  return o;
}

double last_eval(const std::string& metrics) {
  std::istringstream in(slurp(metrics));
  std::string line, last;
  while (std::getline(in, line)) last = line;
  return std::stod(last.substr(last.find(',') + 1));
}

}  // namespace

TEST_CASE("TD3 learns the contextual bandit", "[behaviour][train]") {
  const auto cfg = toy_config("ToyBandit-v0", 2000);
  const auto r = train::train(cfg, quiet("test_runs/bandit"));
  CHECK(r.completed);
  CHECK(r.steps == 2000);
  // a random policy scores -(a - c)^2 ~ -2/3 on average; the learnt one is close to 0
  INFO("final eval return " << r.last_eval_return);
  CHECK(r.last_eval_return > -0.05);
  CHECK(last_eval("test_runs/bandit/metrics.csv") == Approx(r.last_eval_return).margin(1e-8));
  for (const char* f : {"config.yaml", "metrics.csv", "episodes.csv", "log.txt", "status.yaml", "timing.yaml",
                        "checkpoints/latest.ckpt"}) {
    CHECK(fs::exists(fs::path("test_runs/bandit") / f));
  }
  const std::string header = slurp("test_runs/bandit/metrics.csv").substr(0, 30);
  CHECK(header.rfind("step,eval/return_mean", 0) == 0);
}

TEST_CASE("TD3 learns a reward paid 3 steps after the action, by bootstrapping", "[behaviour][train]") {
  // ToyDelay-v0: only the first action matters, paid -(a_0 - g)^2 at the fourth step, so
  // Q(s_0, a_0) learns it through three bootstrapped targets (a random first action scores
  // -(1 + 1/3) on average). Measured with gamma 0 instead (no bootstrapping, the actor gets no
  // signal but the critic's generalisation): seeds 0-3 scored -1.39, -1.16, -1.93 and, once by
  // luck, -0.0001, so the control is not checked; with gamma 0.99 seeds 0-3 scored -0.005,
  // -0.0006, -0.002, -0.015.
  for (const std::int64_t seed : {0, 1}) {
    CAPTURE(seed);
    auto cfg = toy_config("ToyDelay-v0", 4000);
    cfg.seed = seed;
    cfg.eval.every = 1000;
    const auto r = train::train(cfg, quiet("test_runs/delay"));
    CHECK(r.completed);
    INFO("final eval return " << r.last_eval_return);
    CHECK(r.last_eval_return > -0.1);
  }
}

TEST_CASE("same config and seed give a bit-identical metrics.csv", "[behaviour][train]") {
  auto cfg = toy_config("Pendulum-v1", 1200);
  cfg.train.start_steps = 300;
  cfg.eval.every = 300;
  cfg.eval.episodes = 1;
  train::train(cfg, quiet("test_runs/det_a"));
  train::train(cfg, quiet("test_runs/det_b"));
  const auto a = slurp("test_runs/det_a/metrics.csv");
  CHECK(a == slurp("test_runs/det_b/metrics.csv"));
  CHECK(slurp("test_runs/det_a/episodes.csv") == slurp("test_runs/det_b/episodes.csv"));
  cfg.seed = 1;
  train::train(cfg, quiet("test_runs/det_c"));
  CHECK(a != slurp("test_runs/det_c/metrics.csv"));
}

TEST_CASE("a resumed run continues exactly where the checkpoint left off", "[behaviour][train]") {
  // td3 (random actions only before start_steps) and fw_td3 with random_prefix windows (random
  // actions for the first 3 steps of every episode, so the random-action RNG is drawn from
  // after the resume too: episodes start at steps 800 and 1000)
  for (const bool prefix : {false, true}) {
    INFO((prefix ? "fw_td3, random_prefix" : "td3"));
    auto cfg = toy_config("Pendulum-v1", 1200);
    if (prefix) {
      cfg = config::parse_run_config_string(
          "env: {id: Pendulum-v1}\n"
          "algo: {name: fw_td3, hidden: [32, 32], history: 3}\n"
          "buffer: {episode_start: random_prefix}\n"
          "train: {total_steps: 1200, batch_size: 32, log_every: 1000000}\n",
          "toy.yaml");
    }
    cfg.train.start_steps = 300;
    cfg.train.checkpoint_every = 500;  // mid-episode (episodes are 200 steps)
    cfg.eval.every = 300;
    cfg.eval.episodes = 1;
    const std::string full = prefix ? "test_runs/full_prefix" : "test_runs/full";
    const std::string resumed = prefix ? "test_runs/resumed_prefix" : "test_runs/resumed";
    train::train(cfg, quiet(full));

    // a run that stops at step 700 (mid-episode: the final checkpoint is there), then the same
    // run resumed with the full budget, checkpointing and logging at other intervals (none of
    // the three is part of the config hash, and none changes what the run computes)
    auto part = cfg;
    part.train.total_steps = 700;
    train::train(part, quiet(resumed));
    const train::TrainOptions o = resume_in(resumed);
    auto rest = cfg;
    rest.train.checkpoint_every = 300;
    rest.train.log_every = 100;
    const auto r = train::train(rest, o);
    CHECK(r.completed);
    CHECK(r.steps == 1200);
    CHECK(slurp(resumed + "/metrics.csv") == slurp(full + "/metrics.csv"));
    CHECK(slurp(resumed + "/episodes.csv") == slurp(full + "/episodes.csv"));
  }
}

TEST_CASE("checkpoints from another config or truncated files are refused", "[unit][train]") {
  auto cfg = toy_config("ToyBandit-v0", 500);
  train::train(cfg, quiet("test_runs/refuse"));
  const std::string ckpt = train::latest_checkpoint_path("test_runs/refuse");
  const auto c = train::read_checkpoint(ckpt);
  CHECK(c.step == 500);
  CHECK(c.sections.count("algo") == 1);

  auto other = cfg;
  other.algo.tau = 0.01;
  const train::TrainOptions o = resume_in("test_runs/refuse");
  CHECK_THROWS_WITH(train::train(other, o),
                    Catch::Contains("different config (algo.tau: checkpoint 0.005, now 0.01)") &&
                        Catch::Contains("refusing to resume"));

  // a checkpoint hashed under an earlier rule (more settings counted) is judged by the config it
  // carries: it resumes under its own config, and under another it names the difference
  const std::string bytes = slurp(ckpt);
  auto rehashed = c;
  rehashed.config_hash ^= 1;
  train::write_checkpoint(ckpt, rehashed);
  auto longer = cfg;
  longer.train.total_steps = 600;
  longer.train.checkpoint_every = 100;
  CHECK(train::train(longer, o).steps == 600);
  train::write_checkpoint(ckpt, rehashed);
  CHECK_THROWS_WITH(train::train(other, o), Catch::Contains("different config (algo.tau: checkpoint 0.005, now 0.01)"));
  // ... and without its config (the oldest checkpoint format), by the hash alone
  rehashed.sections.erase("config");
  train::write_checkpoint(ckpt, rehashed);
  CHECK_THROWS_WITH(train::train(longer, o), Catch::Contains("different config (hash "));

  { std::ofstream(ckpt, std::ios::binary) << bytes.substr(0, bytes.size() - 100); }
  CHECK_THROWS_WITH(train::read_checkpoint(ckpt), Catch::Contains("truncated or corrupt"));
  { std::ofstream(ckpt, std::ios::binary) << ""; }
  CHECK_THROWS_WITH(train::read_checkpoint(ckpt), Catch::Contains("not a caerl checkpoint"));
  CHECK_THROWS_WITH(train::read_checkpoint("test_runs/refuse"), Catch::Contains("is a directory"));
}

TEST_CASE("non-finite losses stop the run with a clear error and a checkpoint", "[unit][train]") {
  const auto cfg = toy_config("ToyHuge-v0", 1000);  // rewards of 1e30: the squared error overflows
  CHECK_THROWS_WITH(train::train(cfg, quiet("test_runs/nan")), Catch::Contains("non-finite loss at step 200"));
  CHECK(fs::exists("test_runs/nan/checkpoints/failed_step_200.ckpt"));
  CHECK(slurp("test_runs/nan/status.yaml").find("state: failed") != std::string::npos);
  // the checkpoint is a usable one (that no step was taken on the loss: registry_test.cpp)
  CHECK(train::evaluate_run("test_runs/nan", 1, "test_runs/nan/checkpoints/failed_step_200.ckpt").episodes == 1);
  // the message points at the last good checkpoint only when there is one
  auto early = cfg;
  early.train.checkpoint_every = 100;
  CHECK_THROWS_WITH(train::train(early, quiet("test_runs/nan_ckpt")),
                    Catch::Contains("checkpoints/latest.ckpt is the last good one"));
  auto late = cfg;
  late.train.checkpoint_every = 1000;
  CHECK_THROWS_WITH(train::train(late, quiet("test_runs/nan_late")), Catch::Contains("there is no earlier checkpoint"));
}

TEST_CASE("a non-finite reward stops the run before it is stored; a non-finite terminal observation is stored as 0",
          "[unit][train]") {
  // (the step-0 evaluation's 20 one-step episodes run on their own env instance, before its 50th step)
  CHECK_THROWS_WITH(train::train(toy_config("ToyNaN-v0", 1000), quiet("test_runs/nan_reward")),
                    Catch::Contains("ToyNaN-v0: step 50: the environment returned a non-finite reward (nan): the "
                                    "simulation diverged; stopped before storing it"));
  CHECK(slurp("test_runs/nan_reward/status.yaml").find("state: failed") != std::string::npos);
  CHECK_FALSE(fs::exists("test_runs/nan_reward/checkpoints/latest.ckpt"));
  // an evaluation that meets one stops the run too (its return would be an empty cell in metrics.csv)
  auto eval_nan = toy_config("ToyNaN-v0", 1000);
  eval_nan.eval.episodes = 60;
  CHECK_THROWS_WITH(train::train(eval_nan, quiet("test_runs/nan_eval")),
                    Catch::Contains("ToyNaN-v0: evaluation episode 50, step 1: the environment returned a "
                                    "non-finite reward (nan): the simulation diverged under the policy"));
  CHECK(slurp("test_runs/nan_eval/status.yaml").find("state: failed") != std::string::npos);
  // the episode ended on the diverged state: trained on, with finite losses, and logged
  const auto r = train::train(toy_config("ToyNaNObs-v0", 400), quiet("test_runs/nan_obs"));
  CHECK(r.completed);
  CHECK(std::isfinite(r.last_eval_return));
  CHECK_THAT(slurp("test_runs/nan_obs/log.txt"),
             Catch::Contains("step 1: the terminal observation had 1 non-finite entries"));
}

TEST_CASE("resuming refuses a metrics.csv or episodes.csv that is missing or shorter than the checkpoint says",
          "[unit][train]") {
  auto cfg = toy_config("ToyBandit-v0", 400);
  train::train(cfg, quiet("test_runs/csv_gone"));
  auto longer = cfg;
  longer.train.total_steps = 800;
  const train::TrainOptions o = resume_in("test_runs/csv_gone");
  const std::string metrics = slurp("test_runs/csv_gone/metrics.csv");
  fs::remove("test_runs/csv_gone/metrics.csv");
  CHECK_THROWS_WITH(train::train(longer, o), Catch::Contains("test_runs/csv_gone/metrics.csv: missing, but the "
                                                             "checkpoint covers"));
  { std::ofstream("test_runs/csv_gone/metrics.csv", std::ios::binary) << metrics.substr(0, metrics.size() / 2); }
  CHECK_THROWS_WITH(train::train(longer, o),
                    Catch::Contains("the file was truncated or replaced after the checkpoint"));
  { std::ofstream("test_runs/csv_gone/metrics.csv", std::ios::binary) << metrics; }
  CHECK(train::train(longer, o).steps == 800);
}

TEST_CASE("caerl eval evaluates a run's checkpoint", "[unit][train]") {
  const auto cfg = toy_config("ToyBandit-v0", 800);
  train::train(cfg, quiet("test_runs/evalrun"));
  const auto e = train::evaluate_run("test_runs/evalrun", 7, "");
  CHECK(e.episodes == 7);
  CHECK(e.checkpoint_step == 800);
  CHECK(e.return_mean <= 0.0);
  CHECK_THROWS_WITH(train::evaluate_run("test_runs/nonexistent", 1, ""),
                    Catch::Contains("test_runs/nonexistent: does not exist"));
  // --trajectory never overwrites the run's own files
  const std::string metrics = slurp("test_runs/evalrun/metrics.csv"),
                    ckpt = slurp("test_runs/evalrun/checkpoints/latest.ckpt");
  CHECK_THROWS_WITH(train::evaluate_run("test_runs/evalrun", 1, "", "test_runs/evalrun/checkpoints/latest.ckpt"),
                    Catch::Contains("test_runs/evalrun/checkpoints/latest.ckpt: is the checkpoint being evaluated"));
  CHECK_THROWS_WITH(
      train::evaluate_run("test_runs/evalrun", 1, "", "test_runs/evalrun/./metrics.csv"),
      Catch::Contains("test_runs/evalrun/./metrics.csv: an existing file of the run directory test_runs/evalrun"));
  CHECK(slurp("test_runs/evalrun/metrics.csv") == metrics);
  CHECK(slurp("test_runs/evalrun/checkpoints/latest.ckpt") == ckpt);

  SECTION("--trajectory writes every step of the same episodes") {
    const auto t = train::evaluate_run("test_runs/evalrun", 7, "", "test_runs/evalrun_traj.csv");
    CHECK(t.return_mean == e.return_mean);  // the same evaluation episodes
    std::ifstream in("test_runs/evalrun_traj.csv");
    std::string line;
    REQUIRE(std::getline(in, line));
    CHECK(line.rfind("episode,t,obs_0,", 0) == 0);
    CHECK(line.find(",action_0,") != std::string::npos);
    CHECK(line.substr(line.size() - 7) == ",reward");
    int rows = 0;
    double reward_sum = 0.0;
    while (std::getline(in, line)) {
      ++rows;
      reward_sum += std::stod(line.substr(line.rfind(',') + 1));
    }
    CHECK(rows == static_cast<int>(std::lround(t.length_mean * 7)));
    CHECK(reward_sum / 7 == Approx(t.return_mean).margin(1e-6));
    CHECK_THROWS_WITH(train::evaluate_run("test_runs/evalrun", 1, "", "test_runs/no/such/dir/t.csv"),
                      Catch::Contains("cannot write the trajectory file"));
  }
}

TEST_CASE("a run that can never be scored or trained says so in its log", "[unit][train]") {
  auto cfg = toy_config("ToyBandit-v0", 150);  // start_steps 200, eval.every 400
  train::train(cfg, quiet("test_runs/degenerate"));
  const std::string log = slurp("test_runs/degenerate/log.txt");
  CHECK_THAT(log, Catch::Contains("warning: eval.every (400) > train.total_steps (150)"));
  CHECK_THAT(log, Catch::Contains("warning: no update within train.total_steps (150)"));
  auto fine = toy_config("ToyBandit-v0", 400);
  train::train(fine, quiet("test_runs/not_degenerate"));
  CHECK_THAT(slurp("test_runs/not_degenerate/log.txt"), !Catch::Contains("warning:"));
}

TEST_CASE("a run writes meta.yaml with its networks' parameter counts; a malformed one is named", "[unit][train]") {
  const auto cfg = toy_config("ToyBandit-v0", 300);
  train::train(cfg, quiet("test_runs/metarun"));
  train::MetaFile m;
  REQUIRE(train::read_meta("test_runs/metarun", m));
  const auto expect = [&] {
    auto env = train::make_agent_env(cfg, 0);
    return algos::make_algorithm(cfg, {env->obs_dim(), env->act_dim()})->params();
  }();
  CHECK(m.params_paper_rule == expect.paper_rule);
  CHECK(m.params_total == expect.total);
  CHECK(m.params_total > 0);
  train::MetaFile none;
  CHECK_FALSE(train::read_meta("test_runs/nonexistent", none));
  std::ofstream("test_runs/metarun/meta.yaml") << "params_paper_rule: 12\nparams_total: many\n";
  CHECK_THROWS_WITH(train::read_meta("test_runs/metarun", none),
                    Catch::Contains("test_runs/metarun/meta.yaml:2: expected 'params_paper_rule: N'"));
  std::ofstream("test_runs/metarun/meta.yaml") << "params_total: 7\n";
  CHECK_THROWS_WITH(train::read_meta("test_runs/metarun", none), Catch::Contains("expected both"));
}
