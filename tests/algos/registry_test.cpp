// The algorithm registry, for every descriptor it lists (so an algorithm added to
// algos/registry.cpp is covered without touching this file; docs/extending.md): it builds, it
// trains on what the buffer samples for it, and its checkpoint restores it exactly.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "algos/algorithm.h"
#include "algos/descriptor.h"
#include "buffer/replay_buffer.h"
#include "config/algo_traits.h"
#include "config/yaml_reader.h"
#include "core/rng.h"

using namespace caerl;

namespace {

constexpr int kObs = 5, kAct = 3;  // Hopper-v4 position-only

// `algo`: an id, or "cae_td3/K" for the paper's appendix variant K of cae_td3
config::RunConfig small_config(const std::string& algo) {
  const auto slash = algo.find('/');
  std::vector<std::string> sets = {"algo.name=" + algo.substr(0, slash),
                                   "env.id=Hopper-v4",
                                   "env.obs=position",
                                   "seed=3",
                                   "algo.hidden=[32, 32]",
                                   "algo.cae.channels=8",
                                   "algo.cae.heads=2",
                                   "algo.cae.feature_dim=16",
                                   "algo.lstm.pre_lstm=[16]",
                                   "algo.lstm.lstm_hidden=16",
                                   "algo.lstm.current=[16]",
                                   "algo.lstm.post=[16]",
                                   "algo.rmf.hidden=16",
                                   "algo.rmf.heads=[32, 32]",
                                   "algo.rmf.seq_len=8"};
  if (slash != std::string::npos) sets.push_back("algo.cae.variant=" + algo.substr(slash + 1));
  return config::parse_run_config_string("", "registry_test", sets);
}

// every registered id and cae_td3's appendix variants 1-3
std::vector<std::string> every_algorithm() {
  std::vector<std::string> v = config::algo_ids();
  for (const char* k : {"1", "2", "3"}) v.push_back(std::string("cae_td3/") + k);
  return v;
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
algos::UpdateStats update_once(algos::Algorithm& agent, const config::RunConfig& cfg, const buffer::ReplayBuffer& buf,
                               Rng& rng) {
  const int batch = 8;
  if (agent.sequence_length() > 0) {
    buffer::SequenceBatch b;
    buf.sample_sequences(batch, agent.sequence_length(), rng, b);
    return agent.update(b);
  }
  buffer::Batch b;
  buf.sample(batch, agent.history(), buffer::parse_episode_start(cfg.buffer.episode_start), rng, b);
  return agent.update(b);
}

// five steps of acting in `ctx` from a made-up history, continuing whatever episode the agent is in
std::vector<float> act_steps(algos::Algorithm& agent, algos::ActContext ctx, float phase) {
  const int W = agent.history() + 1;
  std::vector<float> obs(static_cast<std::size_t>(W * kObs)), past(static_cast<std::size_t>((W - 1) * kAct)),
      mask(static_cast<std::size_t>(W), 1.0f), prev(kAct, 0.0f), out;
  for (int t = 0; t < 5; ++t) {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      obs[i] = std::sin(0.37f * static_cast<float>(i) + 2.59f * static_cast<float>(t) + phase);
    }
    float a[kAct];
    agent.act({obs.data(), past.data(), mask.data(), prev.data(), -0.5f}, a, ctx);
    out.insert(out.end(), a, a + kAct);
    std::copy(a, a + kAct, prev.begin());
  }
  return out;
}

}  // namespace

TEST_CASE("each descriptor's traits are what its built agent does", "[unit][algos][registry]") {
  // the config layer's list is the registry's, in its order
  REQUIRE(config::algorithm_list().size() == algos::descriptors().size());
  for (std::size_t i = 0; i < algos::descriptors().size(); ++i) {
    const auto& d = algos::descriptors()[i];
    const config::AlgoTraits& t = d.traits;
    CAPTURE(t.id);
    CHECK(config::algorithm_list()[i].id == t.id);
    CHECK(&config::algorithm(t.id) == &config::algorithm_list()[i]);
    CHECK_FALSE(t.summary.empty());
    // the default history, through the preset where it sets one
    const auto cfg = config::parse_run_config_string("", "t", {"algo.name=" + t.id});
    auto agent = algos::make_algorithm(cfg, {kObs, kAct});
    CHECK(agent->name() == t.id);
    CHECK(agent->history() == t.default_history);
    CHECK((agent->sequence_length() > 0) == t.sequences);
    CHECK((agent->attention_layout().tokens > 0) == t.cae_encoder);
    // a preset is YAML of the config's own keys, with valid values
    if (!t.preset.empty())
      CHECK_NOTHROW(config::parse_run_config_string(t.preset, "preset of " + t.id, {"algo.name=" + t.id}));
    CHECK(d.make != nullptr);
    CHECK_FALSE(d.python.script.empty());
  }
  CHECK_THROWS_WITH(algos::descriptor("td4"), Catch::Contains("unknown algorithm 'td4'; did you mean 'td3'?"));
  CHECK(config::algo_ids_with(&config::AlgoTraits::cae_encoder) == "cae_td3, cae_td3_fo");
  CHECK(config::algo_ids_with(&config::AlgoTraits::sequences) == "rmf");
}

TEST_CASE("a config built in code is checked by the registry as the config layer checks files",
          "[unit][algos][registry]") {
  auto cfg = config::parse_run_config_string("", "t", {"algo.name=cae_td3_fo"});
  cfg.algo.cae.action_history = true;  // past the reader, as code can
  CHECK_THROWS_WITH(algos::make_algorithm(cfg, {kObs, kAct}),
                    "algo.cae.action_history: cae_td3_fo encodes the observations only (cae_td3 is the same with the "
                    "action history), got true");
  cfg = config::parse_run_config_string("", "t", {"algo.name=cae_td3"});
  cfg.algo.cae.heads = 5;
  CHECK_THROWS_WITH(algos::make_algorithm(cfg, {kObs, kAct}),
                    Catch::Contains("algo.cae.heads: must divide algo.cae.channels"));
  cfg = config::parse_run_config_string("", "t", {"algo.name=td3"});
  cfg.algo.history = 2;
  CHECK_THROWS_WITH(algos::make_algorithm(cfg, {kObs, kAct}),
                    "algo.history: td3 sees the current observation only (history 0); use fw_td3 for a window, got 2");
}

TEST_CASE("every registered algorithm (and cae_td3 variant) builds, updates, and restores from its checkpoint exactly",
          "[unit][algos][registry]") {
  const auto buf = random_buffer();
  for (const auto& id : every_algorithm()) {
    INFO(id);
    const auto cfg = small_config(id);
    auto a = algos::make_algorithm(cfg, {kObs, kAct});
    REQUIRE(a->name() == cfg.algo.name);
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
    // mid-episode in both contexts (recurrent agents' acting states): the checkpoint must hold them
    for (const auto ctx : {algos::ActContext::kTrain, algos::ActContext::kEval}) {
      a->begin_episode(ctx);
      act_steps(*a, ctx, 0.0f);
    }

    std::stringstream ckpt;
    a->save(ckpt);
    auto other_seed = cfg;
    other_seed.seed = cfg.seed + 1;  // so nothing matches unless the checkpoint restored it
    auto b = algos::make_algorithm(other_seed, {kObs, kAct});
    b->load(ckpt);
    CHECK(b->updates() == 3);
    for (const auto ctx : {algos::ActContext::kTrain, algos::ActContext::kEval}) {
      CHECK(act_steps(*a, ctx, 1.0f) == act_steps(*b, ctx, 1.0f));  // the episodes continue
    }

    Rng rng_a(9), rng_b(9);
    for (int i = 0; i < 3; ++i) {  // TD3-core agents update the actor on every 2nd of these
      const auto sa = update_once(*a, cfg, buf, rng_a);
      const auto sb = update_once(*b, cfg, buf, rng_b);
      CHECK(sa.critic_loss == sb.critic_loss);
      CHECK(sa.q_mean == sb.q_mean);
      CHECK(sa.actor_updated == sb.actor_updated);
      if (sa.actor_updated) CHECK(sa.actor_loss == sb.actor_loss);
    }
    a->begin_episode(algos::ActContext::kEval);
    b->begin_episode(algos::ActContext::kEval);
    CHECK(act_steps(*a, algos::ActContext::kEval, 2.0f) == act_steps(*b, algos::ActContext::kEval, 2.0f));
  }
}

TEST_CASE("an update on a non-finite loss takes no optimiser step", "[unit][algos][registry]") {
  // the trainer stops the run on it and checkpoints the networks for inspection: they must be
  // the ones that gave the loss, not the NaN an optimiser step on NaN gradients makes of them
  const auto buf = random_buffer();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const auto& id : every_algorithm()) {
    INFO(id);
    const auto cfg = small_config(id);
    auto a = algos::make_algorithm(cfg, {kObs, kAct});
    auto b = algos::make_algorithm(cfg, {kObs, kAct});
    Rng rng(5);
    algos::UpdateStats s;
    if (a->sequence_length() > 0) {
      buffer::SequenceBatch batch;
      buf.sample_sequences(8, a->sequence_length(), rng, batch);
      std::fill(batch.reward.begin(), batch.reward.end(), nan);
      s = a->update(batch);
    } else {
      buffer::Batch batch;
      buf.sample(8, a->history(), buffer::parse_episode_start(cfg.buffer.episode_start), rng, batch);
      std::fill(batch.reward.begin(), batch.reward.end(), nan);
      s = a->update(batch);
    }
    CHECK_FALSE(std::isfinite(s.critic_loss));
    CHECK(a->updates() == 0);
    for (const auto ctx : {algos::ActContext::kTrain, algos::ActContext::kEval}) {
      a->begin_episode(ctx);
      b->begin_episode(ctx);
    }
    const auto acts = act_steps(*a, algos::ActContext::kEval, 0.0f);
    CHECK(std::all_of(acts.begin(), acts.end(), [](float x) { return std::isfinite(x); }));
    CHECK(acts == act_steps(*b, algos::ActContext::kEval, 0.0f));
    // the critic too: the next update's Q mean is the online critic on the batch before its step
    // (no target noise in it), so it is b's exactly unless the NaN update moved a's critic
    Rng rng_a(6), rng_b(6);
    const auto sa = update_once(*a, cfg, buf, rng_a);
    const auto sb = update_once(*b, cfg, buf, rng_b);
    CHECK(std::isfinite(sa.q_mean));
    CHECK(sa.q_mean == sb.q_mean);
  }
}

TEST_CASE("an algorithm refuses another algorithm's checkpoint, or one of other network shapes",
          "[unit][algos][registry]") {
  const auto refuses = [](const config::RunConfig& from, const config::RunConfig& to, const std::string& what) {
    std::stringstream ckpt;
    algos::make_algorithm(from, {kObs, kAct})->save(ckpt);
    auto b = algos::make_algorithm(to, {kObs, kAct});
    CHECK_THROWS_WITH(b->load(ckpt), Catch::Contains(what));
  };
  const auto& ids = config::algo_ids();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto& from = ids[i];
    const auto& to = ids[(i + 1) % ids.size()];
    INFO(from << " -> " << to);
    refuses(small_config(from), small_config(to), "does not fit this " + to + " agent");
  }
  // the id alone: networks of the same shapes under two algorithm ids
  auto fw0 = small_config("fw_td3");
  fw0.algo.history = 0;
  refuses(small_config("td3"), fw0, "checkpoint of algorithm 'td3' does not fit this fw_td3 agent");
  auto cae_obs_only = small_config("cae_td3");
  cae_obs_only.algo.cae.action_history = false;
  refuses(cae_obs_only, small_config("cae_td3_fo"),
          "checkpoint of algorithm 'cae_td3' does not fit this cae_td3_fo agent");
  // the same algorithm with other layer sizes: LibTorch alone would take the checkpoint's shapes
  auto wider = small_config("td3");
  wider.algo.hidden = {48, 32};
  refuses(small_config("td3"), wider,
          "checkpoint does not fit this td3 agent: actor.mlp.fc0.weight is [32, 5] in the checkpoint, [48, 5] here");
  // bytes that are no checkpoint at all
  std::stringstream junk("not a checkpoint");
  CHECK_THROWS_WITH(algos::make_algorithm(small_config("rmf"), {kObs, kAct})->load(junk),
                    Catch::Contains("checkpoint does not fit this rmf agent: "));
}

TEST_CASE(
    "the actor's attention: recorded while asked for, each query's weights summing to 1; "
    "algorithms without it say which have it",
    "[unit][algos]") {
  for (const auto& algo : every_algorithm()) {
    CAPTURE(algo);
    const auto cfg = small_config(algo);
    auto agent = algos::make_algorithm(cfg, {kObs, kAct});
    const int W = agent->history() + 1;
    std::vector<float> obs(static_cast<std::size_t>(W * kObs), 0.3f),
        past(static_cast<std::size_t>((W - 1) * kAct), 0.1f), mask(static_cast<std::size_t>(W), 1.0f), prev(kAct, 0.1f),
        action(kAct);
    if (!config::algorithm(cfg.algo.name).cae_encoder) {
      CHECK(agent->attention_layout().tokens == 0);
      std::vector<float> sink;
      CHECK_THROWS_WITH(agent->record_attention(&sink),
                        Catch::Contains("no attention to show") && Catch::Contains("cae_td3, cae_td3_fo"));
      continue;
    }
    const auto l = agent->attention_layout();
    const int features = algo == "cae_td3/1" ? kObs + kAct : kObs;  // variant 1 encodes both
    CHECK(l.steps == W);
    CHECK(l.features == features);
    CHECK(l.tokens == W * features);
    std::vector<float> sink;
    agent->record_attention(&sink);
    mask[0] = 0.0f;  // an episode's first steps: padded positions get no weight
    for (int step = 0; step < 3; ++step) {
      obs[static_cast<std::size_t>(step)] = 0.1f * static_cast<float>(step);
      agent->act({obs.data(), past.data(), mask.data(), prev.data(), 0.0f}, action.data(), algos::ActContext::kEval);
    }
    const auto L = static_cast<std::size_t>(l.tokens);
    REQUIRE(sink.size() == 3 * L * L);
    for (std::size_t row = 0; row < 3 * L; ++row) {
      double sum = 0.0;
      for (std::size_t k = 0; k < L; ++k) sum += sink[row * L + k];
      CHECK(sum == Approx(1.0).margin(1e-5));
      // keys of the padded oldest step (tokens 0 .. features - 1) get nothing
      for (std::size_t k = 0; k < static_cast<std::size_t>(features); ++k) CHECK(sink[row * L + k] < 1e-6f);
    }
    // recording changes nothing the policy does
    agent->record_attention(nullptr);
    std::vector<float> again(kAct);
    agent->act({obs.data(), past.data(), mask.data(), prev.data(), 0.0f}, again.data(), algos::ActContext::kEval);
    CHECK(again == action);
    CHECK(sink.size() == 3 * L * L);
  }
}
