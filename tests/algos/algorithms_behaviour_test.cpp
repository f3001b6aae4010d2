// Every algorithm on the toy memory POMDP (td3 stays near chance, the history algorithms learn),
// and a 500-step training smoke run of every algorithm on a MuJoCo env.
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "config/algo_traits.h"
#include "config/yaml_reader.h"
#include "support/toy_envs.h"
#include "train/trainer.h"

using namespace caerl;
namespace fs = std::filesystem;

namespace {

train::TrainOptions quiet_dir(const std::string& dir) {
  fs::remove_all(dir);
  train::TrainOptions o;
  o.run_dir = dir;
  o.quiet = true;
  return o;
}

// small networks for speed; every algorithm keeps its own structure
std::vector<std::string> small(const std::string& algo) {
  return {"algo.name=" + algo,       "algo.hidden=[64, 64]",     "algo.cae.channels=16",   "algo.cae.feature_dim=32",
          "algo.lstm.pre_lstm=[32]", "algo.lstm.lstm_hidden=32", "algo.lstm.current=[32]", "algo.lstm.post=[32]",
          "algo.rmf.hidden=32",      "algo.rmf.heads=[64, 64]",  "algo.rmf.seq_len=8",     "algo.actor_lr=0.001",
          "algo.critic_lr=0.001"};
}

}  // namespace

TEST_CASE("on a memory POMDP td3 stays near chance while cae_td3, lstm_td3 and rmf learn", "[behaviour][slow][algos]") {
  testing::register_toy_envs();
  for (const std::string algo : {"td3", "cae_td3", "lstm_td3", "rmf"}) {
    auto sets = small(algo);
    for (const char* s :
         {"env.id=ToyCue-v0", "train.total_steps=6000", "train.start_steps=1000", "train.batch_size=64",
          "train.checkpoint_every=100000", "train.log_every=100000", "eval.every=2000", "eval.episodes=40", "seed=1"}) {
      sets.emplace_back(s);
    }
    const auto cfg = config::parse_run_config_string("", "toy_pomdp", sets);
    const auto r = train::train(cfg, quiet_dir("test_runs/cue_" + algo));
    INFO(algo << ": final evaluation return " << r.last_eval_return << " (chance 0, best 1)");
    if (algo == "td3") {
      CHECK(std::abs(r.last_eval_return) < 0.35);
    } else {
      CHECK(r.last_eval_return > 0.7);
    }
  }
}

TEST_CASE("500-step training smoke run of every algorithm (and cae_td3 variant) on Hopper-v4 position-only",
          "[smoke][algos]") {
  std::vector<std::string> algos_and_variants = config::algo_ids();  // and "cae_td3_v<K>", variant K
  for (const char* k : {"1", "2", "3"}) algos_and_variants.push_back(std::string("cae_td3_v") + k);
  for (const auto& algo : algos_and_variants) {
    const std::string prefix = "cae_td3_v";
    const bool variant = algo.rfind(prefix, 0) == 0;
    auto sets = small(variant ? "cae_td3" : algo);
    if (variant) sets.push_back("algo.cae.variant=" + algo.substr(prefix.size()));
    for (const char* s : {"env.id=Hopper-v4", "env.obs=position", "train.total_steps=500", "train.start_steps=200",
                          "train.batch_size=16", "train.checkpoint_every=250", "eval.every=250", "eval.episodes=2"}) {
      sets.emplace_back(s);
    }
    const auto cfg = config::parse_run_config_string("", "smoke", sets);
    const auto r = train::train(cfg, quiet_dir("test_runs/smoke_" + algo));
    INFO(algo);
    CHECK(r.completed);
    CHECK(r.steps == 500);
    CHECK(std::isfinite(r.last_eval_return));
    CHECK(fs::exists("test_runs/smoke_" + algo + "/checkpoints/latest.ckpt"));
  }
}
