// The algorithm registry, for every id it lists (so an algorithm added to algos/ids.cpp and
// algos/registry.cpp is covered without touching this file; docs/extending.md): it builds, it
// trains on what the buffer samples for it, and its checkpoint restores it exactly.
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>
#include <vector>

#include "algos/algorithm.h"
#include "algos/ids.h"
#include "buffer/replay_buffer.h"
#include "config/yaml_reader.h"
#include "core/rng.h"

using namespace caerl;

namespace {

constexpr int kObs = 5, kAct = 3;  // Hopper-v4 position-only

config::RunConfig small_config(const std::string& algo) {
  return config::parse_run_config_string(
      "", "registry_test",
      {"algo.name=" + algo, "env.id=Hopper-v4", "env.obs=position", "seed=3", "algo.hidden=[32, 32]",
       "algo.cae.channels=8", "algo.cae.heads=2", "algo.cae.feature_dim=16", "algo.lstm.pre_lstm=[16]",
       "algo.lstm.lstm_hidden=16", "algo.lstm.current=[16]", "algo.lstm.post=[16]", "algo.rmf.hidden=16",
       "algo.rmf.heads=[32, 32]", "algo.rmf.seq_len=8"});
}

// three finished episodes of 30 random steps and one in progress
buffer::ReplayBuffer random_buffer() {
  buffer::ReplayBuffer buf(kObs, kAct, 1000);
  Rng rng(11);
  std::vector<float> o(kObs), a(kAct);
  const auto fill = [&](std::vector<float>& v) {
    for (auto& x : v) x = static_cast<float>(rng.uniform(-1.0, 1.0));
  };
  for (int ep = 0; ep < 4; ++ep) {
    fill(o);
    buf.start_episode(o.data());
    for (int t = 0; t < (ep < 3 ? 30 : 10); ++t) {
      fill(a);
      fill(o);
      buf.add_step(a.data(), static_cast<float>(rng.uniform(-1.0, 0.0)), false, ep < 3 && t == 29, o.data());
    }
  }
  return buf;
}

// one update on a batch sampled with `rng` the way the trainer samples for this algorithm
algos::UpdateStats update_once(algos::Algorithm& agent, const config::RunConfig& cfg,
                               const buffer::ReplayBuffer& buf, Rng& rng) {
  const int batch = 8;
  if (agent.sequence_length() > 0) {
    buffer::SequenceBatch b;
    buf.sample_sequences(batch, agent.sequence_length(), rng, b);
    return agent.update_sequences(b);
  }
  buffer::Batch b;
  buf.sample(batch, agent.history(), buffer::parse_episode_start(cfg.buffer.episode_start), rng, b);
  return agent.update(b);
}

// the actions of a short episode, acting from a fixed made-up history
std::vector<float> act_episode(algos::Algorithm& agent) {
  const int W = agent.history() + 1;
  std::vector<float> obs(static_cast<std::size_t>(W * kObs)), past(static_cast<std::size_t>((W - 1) * kAct)),
      mask(static_cast<std::size_t>(W), 1.0f), prev(kAct, 0.0f), out;
  agent.begin_episode(algos::ActContext::kEval);
  for (int t = 0; t < 5; ++t) {
    for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = std::sin(0.37f * static_cast<float>(i) + 2.59f * static_cast<float>(t));
    float a[kAct];
    agent.act({obs.data(), past.data(), mask.data(), prev.data(), -0.5f}, a, algos::ActContext::kEval);
    out.insert(out.end(), a, a + kAct);
    std::copy(a, a + kAct, prev.begin());
  }
  return out;
}

}  // namespace

TEST_CASE("every registered algorithm builds, updates, and restores from its checkpoint exactly",
          "[unit][algos][registry]") {
  const auto buf = random_buffer();
  for (const auto& id : algos::algo_ids()) {
    INFO(id);
    const auto cfg = small_config(id);
    auto a = algos::make_algorithm(cfg, {kObs, kAct});
    REQUIRE(a->name() == id);
    CHECK(a->obs_dim() == kObs);
    CHECK(a->act_dim() == kAct);
    CHECK(a->history() == algos::history_length(cfg));
    CHECK(a->params().total > 0);
    CHECK(a->params().paper_rule > 0);
    CHECK(a->params().paper_rule <= a->params().total);

    Rng rng(5);
    for (int i = 0; i < 3; ++i) {
      const auto s = update_once(*a, cfg, buf, rng);
      CHECK(std::isfinite(s.critic_loss));
    }
    CHECK(a->updates() == 3);
    act_episode(*a);  // leaves recurrent acting state mid-episode: the checkpoint must hold it

    std::stringstream ckpt;
    a->save(ckpt);
    auto b = algos::make_algorithm(cfg, {kObs, kAct});
    b->load(ckpt);
    CHECK(b->updates() == 3);

    Rng rng_a(9), rng_b(9);
    for (int i = 0; i < 3; ++i) {  // TD3-core agents update the actor on every 2nd of these
      const auto sa = update_once(*a, cfg, buf, rng_a);
      const auto sb = update_once(*b, cfg, buf, rng_b);
      CHECK(sa.critic_loss == sb.critic_loss);
      CHECK(sa.q_mean == sb.q_mean);
      CHECK(sa.actor_updated == sb.actor_updated);
      if (sa.actor_updated) CHECK(sa.actor_loss == sb.actor_loss);
    }
    CHECK(act_episode(*a) == act_episode(*b));
  }
}

TEST_CASE("an algorithm refuses another algorithm's checkpoint, or one of other network shapes", "[unit][algos][registry]") {
  const auto& ids = algos::algo_ids();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto& from = ids[i];
    const auto& to = ids[(i + 1) % ids.size()];
    INFO(from << " -> " << to);
    std::stringstream ckpt;
    algos::make_algorithm(small_config(from), {kObs, kAct})->save(ckpt);
    auto b = algos::make_algorithm(small_config(to), {kObs, kAct});
    CHECK_THROWS_WITH(b->load(ckpt), Catch::Contains("does not fit this " + to + " agent"));
  }
  // the same algorithm with other layer sizes: LibTorch alone would take the checkpoint's shapes
  std::stringstream ckpt;
  algos::make_algorithm(small_config("td3"), {kObs, kAct})->save(ckpt);
  auto wider = small_config("td3");
  wider.algo.hidden = {48, 32};
  CHECK_THROWS_WITH(algos::make_algorithm(wider, {kObs, kAct})->load(ckpt),
                    Catch::Contains("checkpoint does not fit this td3 agent: actor.mlp.") &&
                        Catch::Contains(" is [32, 5] in the checkpoint, [48, 5] here"));
}
