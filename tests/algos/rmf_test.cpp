// RMF networks and agent: shapes, the fused GRU/LSTM against torch::nn::GRU/LSTM (forward and
// gradients), the frozen critic's gradient, masking, acting = the network over the sequence,
// independent acting contexts, exact save/load, parameter counts.
#include "nets/rmf.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <ATen/ops/abs.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/from_blob.h>
#include <ATen/ops/min.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/stack.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/zeros.h>
#include <catch2/catch.hpp>
#include <torch/autograd.h>
#include <torch/nn/modules/rnn.h>
#include <torch/serialize/input-archive.h>
#include <torch/utils.h>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"
#include "core/rng.h"
#include "nets/stock_twins.h"

using namespace caerl;

namespace {

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) { return at::abs(a - b).max().item<double>(); }

nets::RmfOptions small_options(nets::RnnCell cell) {
  nets::RmfOptions o;
  o.obs_dim = 4;
  o.act_dim = 2;
  o.cell = cell;
  o.hidden = 12;
  o.obs_embed = 6;
  o.action_embed = 4;
  o.reward_embed = 3;
  o.shortcut = 5;
  o.heads = {16, 8};
  return o;
}

config::RunConfig rmf_config(const std::string& rnn = "gru", std::int64_t seed = 3,
                             const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {
      "algo.name=rmf",      "env.id=Hopper-v4",        "env.obs=position",   "algo.rmf.rnn=" + rnn,
      "algo.rmf.hidden=16", "algo.rmf.heads=[32, 32]", "algo.rmf.seq_len=6", "seed=" + std::to_string(seed)};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return config::parse_run_config_string("", "test", sets);
}

// B subsequences of L steps; sequence b is valid for its first valid[b] positions (then zeros
// and mask 0, as the replay buffer writes them); the first real position has prev_act 0 if
// `starts` says the sequence begins an episode
buffer::SequenceBatch make_batch(int B, int L, int D, int A, const std::vector<int>& valid, std::uint64_t seed) {
  Rng rng(seed);
  buffer::SequenceBatch s;
  s.batch = B;
  s.length = L;
  s.obs_dim = D;
  s.act_dim = A;
  const auto n = static_cast<std::size_t>(B * L);
  s.obs.assign(n * static_cast<std::size_t>(D), 0.0f);
  s.next_obs.assign(s.obs.size(), 0.0f);
  s.act.assign(n * static_cast<std::size_t>(A), 0.0f);
  s.prev_act.assign(s.act.size(), 0.0f);
  s.reward.assign(n, 0.0f);
  s.prev_reward.assign(n, 0.0f);
  s.done.assign(n, 0.0f);
  s.mask.assign(n, 0.0f);
  auto u = [&] { return static_cast<float>(rng.uniform(-1.0, 1.0)); };
  for (int b = 0; b < B; ++b) {
    // one episode segment: o_0..o_valid, a_-1..a_valid-1
    std::vector<float> o(static_cast<std::size_t>((L + 1) * D)), a(static_cast<std::size_t>((L + 1) * A));
    std::vector<float> r(static_cast<std::size_t>(L + 1));
    for (auto& x : o) x = u();
    for (auto& x : a) x = u();
    for (auto& x : r) x = u();
    for (int k = 0; k < valid[static_cast<std::size_t>(b)]; ++k) {
      const auto row = static_cast<std::size_t>(b * L + k);
      for (int d = 0; d < D; ++d) {
        s.obs[row * static_cast<std::size_t>(D) + static_cast<std::size_t>(d)] = o[static_cast<std::size_t>(k * D + d)];
        s.next_obs[row * static_cast<std::size_t>(D) + static_cast<std::size_t>(d)] =
            o[static_cast<std::size_t>((k + 1) * D + d)];
      }
      for (int j = 0; j < A; ++j) {
        s.act[row * static_cast<std::size_t>(A) + static_cast<std::size_t>(j)] =
            a[static_cast<std::size_t>((k + 1) * A + j)];
        s.prev_act[row * static_cast<std::size_t>(A) + static_cast<std::size_t>(j)] =
            b % 2 == 0 && k == 0 ? 0.0f : a[static_cast<std::size_t>(k * A + j)];
      }
      s.reward[row] = r[static_cast<std::size_t>(k + 1)];
      s.prev_reward[row] = b % 2 == 0 && k == 0 ? 0.0f : r[static_cast<std::size_t>(k)];
      s.mask[row] = 1.0f;
      s.done[row] = (k == valid[static_cast<std::size_t>(b)] - 1 && b % 3 == 0) ? 1.0f : 0.0f;
    }
  }
  return s;
}

// garbage at every masked position of every field
buffer::SequenceBatch scramble_masked(buffer::SequenceBatch s, std::uint64_t seed) {
  Rng rng(seed);
  const auto D = static_cast<std::size_t>(s.obs_dim), A = static_cast<std::size_t>(s.act_dim);
  for (std::size_t row = 0; row < s.mask.size(); ++row) {
    if (s.mask[row] != 0.0f) continue;
    auto g = [&] { return static_cast<float>(rng.uniform(-5.0, 5.0)); };
    for (std::size_t d = 0; d < D; ++d) {
      s.obs[row * D + d] = g();
      s.next_obs[row * D + d] = g();
    }
    for (std::size_t j = 0; j < A; ++j) {
      s.act[row * A + j] = g();
      s.prev_act[row * A + j] = g();
    }
    s.reward[row] = g();
    s.prev_reward[row] = g();
    s.done[row] = rng.uniform() < 0.5 ? 1.0f : 0.0f;
  }
  return s;
}

torch::Tensor rand_seq(std::int64_t B, std::int64_t L, std::int64_t F) { return at::randn({B, L, F}); }

// one network ("actor", "critic_target", ...) of an agent's checkpoint
template <class Net>
Net net_of(const algos::Algorithm& agent, const std::string& key, const nets::RmfOptions& o) {
  std::stringstream ss;
  agent.save(ss);
  torch::serialize::InputArchive ar, sub;
  ar.load_from(ss);
  ar.read(key, sub);
  Net net(o);
  net->load(sub);
  return net;
}
nets::RmfActor actor_of(const algos::Algorithm& agent, const nets::RmfOptions& o) {
  return net_of<nets::RmfActor>(agent, "actor", o);
}

nets::RmfOptions hopper_agent_options(const std::string& rnn) {
  nets::RmfOptions o;
  o.obs_dim = 5;
  o.act_dim = 3;
  o.cell = nets::parse_rnn_cell(rnn);
  o.hidden = 16;
  o.heads = {32, 32};
  return o;
}

}  // namespace

TEST_CASE("rmf networks: shapes at the module boundaries", "[unit][algos][rmf]") {
  torch::manual_seed(0);
  for (auto cell : {nets::RnnCell::kGru, nets::RnnCell::kLstm}) {
    for (std::int64_t act_embed : {0, 4}) {
      auto o = small_options(cell);
      o.action_embed = act_embed;
      o.reward_embed = act_embed == 0 ? 0 : 3;
      nets::RmfActor actor(o);
      nets::RmfCritic critic(o);
      const std::int64_t B = 3, L = 7;
      const auto obs = rand_seq(B, L, 4), pa = rand_seq(B, L, 2), pr = rand_seq(B, L, 1);
      const auto a = actor->forward(obs, pa, pr);
      CHECK(a.sizes() == at::IntArrayRef({B, L, 2}));
      CHECK(at::abs(a).max().item<float>() <= 1.0f);
      CHECK(actor->forward(obs, pa, pr, 1).sizes() == at::IntArrayRef({B, L - 1, 2}));
      const auto [q1, q2] = critic->forward(obs, pa, pr, a);
      CHECK(q1.sizes() == at::IntArrayRef({B, L, 1}));
      CHECK(q2.sizes() == at::IntArrayRef({B, L, 1}));
      const auto [t1, t2] = critic->forward(obs, pa, pr, a.slice(1, 1, L), 1);
      CHECK(t1.sizes() == at::IntArrayRef({B, L - 1, 1}));
      // the RNN is causal: the heads at positions >= 1 are those of the full pass
      CHECK(max_abs_diff(t1, q1.slice(1, 1, L)) < 1e-6);
      CHECK(critic->frozen_q(obs, pa, pr, a).sizes() == at::IntArrayRef({B, L, 1}));
      auto s = actor->initial_state(B);
      CHECK(actor->step(obs.select(1, 0), pa.select(1, 0), pr.select(1, 0), s).sizes() == at::IntArrayRef({B, 2}));
      CHECK(s.h.sizes() == at::IntArrayRef({B, 12}));
      CHECK(s.c.defined() == (cell == nets::RnnCell::kLstm));
    }
  }
}

TEST_CASE("the fused GRU and LSTM equal torch::nn::GRU / LSTM, forward and gradients", "[unit][algos][rmf]") {
  torch::manual_seed(1);
  const std::int64_t L = 9, B = 4, I = 7, H = 16;
  for (auto cell : {nets::RnnCell::kGru, nets::RnnCell::kLstm}) {
    INFO((cell == nets::RnnCell::kGru ? "gru" : "lstm"));
    nets::FastRnn fast(nets::FastRnnOptions{cell, I, H});
    {
      // biases are zero at init: give them values so their paths are tested
      torch::NoGradGuard g;
      fast->bias_ih.copy_(at::randn({fast->bias_ih.size(0)}) * 0.3);
      fast->bias_hh.copy_(at::randn({fast->bias_hh.size(0)}) * 0.3);
    }
    const auto x = at::randn({L, B, I}).set_requires_grad(true);
    const auto h0 = (at::randn({B, H}) * 0.5).set_requires_grad(true);
    const auto c0 = (at::randn({B, H}) * 0.5).set_requires_grad(true);
    const auto w_out = at::randn({L, B, H});  // a random linear functional of the outputs
    const auto w_last = at::randn({B, H});

    nets::RnnState st;
    st.h = h0;
    if (cell == nets::RnnCell::kLstm) st.c = c0;
    const auto y_fast = fast->forward(x, &st);
    auto loss_fast = (y_fast * w_out).sum();
    if (cell == nets::RnnCell::kLstm) loss_fast = loss_fast + (st.c * w_last).sum();
    std::vector<torch::Tensor> wrt = {x, h0, fast->weight_ih, fast->weight_hh, fast->bias_ih, fast->bias_hh};
    if (cell == nets::RnnCell::kLstm) wrt.push_back(c0);
    const auto gf = torch::autograd::grad({loss_fast}, wrt, {}, false, false, true);

    torch::Tensor y_ref, loss_ref;
    std::vector<torch::Tensor> ref_params;
    if (cell == nets::RnnCell::kGru) {
      auto ref = nets::stock_rnn<torch::nn::GRU>(fast);
      auto [out, hn] = ref->forward(x, h0.unsqueeze(0));
      y_ref = out;
      loss_ref = (out * w_out).sum();
      ref_params = {ref->named_parameters()["weight_ih_l0"], ref->named_parameters()["weight_hh_l0"],
                    ref->named_parameters()["bias_ih_l0"], ref->named_parameters()["bias_hh_l0"]};
      CHECK(max_abs_diff(hn.squeeze(0), st.h) < 1e-6);
    } else {
      auto ref = nets::stock_rnn<torch::nn::LSTM>(fast);
      auto [out, hc] = ref->forward(x, std::make_tuple(h0.unsqueeze(0), c0.unsqueeze(0)));
      y_ref = out;
      loss_ref = (out * w_out).sum() + (std::get<1>(hc).squeeze(0) * w_last).sum();
      ref_params = {ref->named_parameters()["weight_ih_l0"], ref->named_parameters()["weight_hh_l0"],
                    ref->named_parameters()["bias_ih_l0"], ref->named_parameters()["bias_hh_l0"]};
      CHECK(max_abs_diff(std::get<0>(hc).squeeze(0), st.h) < 1e-6);
      CHECK(max_abs_diff(std::get<1>(hc).squeeze(0), st.c) < 1e-6);
    }
    CHECK(max_abs_diff(y_fast, y_ref) < 1e-6);
    std::vector<torch::Tensor> wrt_ref = {x, h0, ref_params[0], ref_params[1], ref_params[2], ref_params[3]};
    if (cell == nets::RnnCell::kLstm) wrt_ref.push_back(c0);
    const auto gr = torch::autograd::grad({loss_ref}, wrt_ref, {}, false, false, true);
    const char* names[] = {"x", "h0", "weight_ih", "weight_hh", "bias_ih", "bias_hh", "c0"};
    for (std::size_t i = 0; i < gf.size(); ++i) {
      INFO(names[i]);
      REQUIRE(gf[i].defined());
      CHECK(max_abs_diff(gf[i], gr[i]) < 1e-5);
    }
  }
}

TEST_CASE("the frozen critic gives autograd's actor gradient through min(Q1, Q2)", "[unit][algos][rmf]") {
  torch::manual_seed(2);
  for (auto cell : {nets::RnnCell::kGru, nets::RnnCell::kLstm}) {
    for (bool both : {true, false}) {
      const auto o = small_options(cell);
      nets::RmfCritic critic(o);
      const std::int64_t B = 5, L = 6;
      const auto obs = rand_seq(B, L, 4), pa = rand_seq(B, L, 2), pr = rand_seq(B, L, 1);
      const auto mask = (at::randn({B, L, 1}) > -0.5).to(at::kFloat);
      const auto a = at::tanh(rand_seq(B, L, 2)).set_requires_grad(true);
      const auto [q1, q2] = critic->forward(obs, pa, pr, a);
      const auto ref = both ? at::min(q1, q2) : q1;
      const auto g_ref = torch::autograd::grad({-(ref * mask).sum()}, {a})[0];
      const auto q = critic->frozen_q(obs, pa, pr, a, both);
      CHECK(max_abs_diff(q, ref) < 1e-6);
      for (auto& p : critic->parameters()) p.mutable_grad() = torch::Tensor();
      const auto loss = -(q * mask).sum();
      loss.backward();
      CHECK(max_abs_diff(a.grad(), g_ref) < 1e-6);
      for (const auto& p : critic->parameters()) CHECK_FALSE(p.grad().defined());
    }
  }
}

TEST_CASE("acting step by step equals the actor over the sequence", "[unit][algos][rmf]") {
  torch::manual_seed(4);
  for (auto cell : {nets::RnnCell::kGru, nets::RnnCell::kLstm}) {
    nets::RmfActor actor(small_options(cell));
    torch::NoGradGuard g;
    const std::int64_t B = 2, L = 8;
    const auto obs = rand_seq(B, L, 4), pa = rand_seq(B, L, 2), pr = rand_seq(B, L, 1);
    const auto seq = actor->forward(obs, pa, pr);
    auto s = actor->initial_state(B);
    for (std::int64_t k = 0; k < L; ++k) {
      if (k == 2) {  // a step taken without the policy advances the state the same way
        actor->advance(obs.select(1, k), pa.select(1, k), pr.select(1, k), s);
        continue;
      }
      const auto a = actor->step(obs.select(1, k), pa.select(1, k), pr.select(1, k), s);
      CHECK(max_abs_diff(a, seq.select(1, k)) < 1e-5);
    }
  }
}

TEST_CASE("rmf agent: acting with begin_episode + act equals the actor over the sequence", "[unit][algos][rmf]") {
  for (const std::string rnn : {"gru", "lstm"}) {
    const auto cfg = rmf_config(rnn);
    auto agent = algos::make_algorithm(cfg, {5, 3});
    CHECK(agent->history() == 0);
    CHECK(agent->sequence_length() == 6);
    auto actor = actor_of(*agent, hopper_agent_options(rnn));
    const int K = 7;
    Rng rng(9);
    std::vector<float> obs(static_cast<std::size_t>(K * 5)), act(static_cast<std::size_t>(K * 3)), rew(K);
    for (auto& v : obs) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (auto& v : rew) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    // the sequence the actor sees: o_k, a_{k-1}, r_{k-1} (zeros at k = 0)
    agent->begin_episode(algos::ActContext::kTrain);
    std::vector<float> prev(3, 0.0f), out(3);
    float prev_r = 0.0f;
    const float mask = 1.0f;
    std::vector<torch::Tensor> pa_rows, pr_rows;
    for (int k = 0; k < K; ++k) {
      pa_rows.push_back(torch::tensor(prev));
      pr_rows.push_back(torch::tensor(std::vector<float>{prev_r}));
      const algos::ActInput in{&obs[static_cast<std::size_t>(5 * k)], nullptr, &mask, prev.data(), prev_r};
      if (k == 1) {
        for (int j = 0; j < 3; ++j) out[static_cast<std::size_t>(j)] = static_cast<float>(rng.uniform(-1.0, 1.0));
        agent->observe(in, out.data(), algos::ActContext::kTrain);
      } else {
        agent->act(in, out.data(), algos::ActContext::kTrain);
      }
      for (int j = 0; j < 3; ++j) act[static_cast<std::size_t>(3 * k + j)] = out[static_cast<std::size_t>(j)];
      prev = out;
      prev_r = rew[static_cast<std::size_t>(k)];
    }
    torch::NoGradGuard g;
    const auto seq = actor->forward(torch::tensor(obs).view({1, K, 5}), at::stack(pa_rows).unsqueeze(0),
                                    at::stack(pr_rows).unsqueeze(0));  // [1, K, 3]
    for (int k = 0; k < K; ++k) {
      if (k == 1) continue;
      for (int j = 0; j < 3; ++j) {
        CHECK(std::abs(seq[0][k][j].item<double>() - act[static_cast<std::size_t>(3 * k + j)]) < 1e-5);
      }
    }
  }
}

// one acting episode with a seeded stream of observations and rewards
struct Episode {
  explicit Episode(std::uint64_t seed) : rng(seed) {}
  std::vector<float> step(algos::Algorithm& agent, algos::ActContext ctx) {
    std::vector<float> o(5), out(3);
    for (auto& v : o) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    const float mask = 1.0f;
    agent.act({o.data(), nullptr, &mask, prev.data(), prev_r}, out.data(), ctx);
    prev = out;
    prev_r = static_cast<float>(rng.uniform(-1.0, 1.0));
    return out;
  }
  Rng rng;
  std::vector<float> prev = std::vector<float>(3, 0.0f);
  float prev_r = 0.0f;
};

TEST_CASE("rmf agent: train and eval hidden states are independent", "[unit][algos][rmf]") {
  using algos::ActContext;
  const auto cfg = rmf_config();
  auto a = algos::make_algorithm(cfg, {5, 3});
  auto b = algos::make_algorithm(cfg, {5, 3});
  // a: 3 train steps, a whole evaluation episode, 3 more train steps; b: 6 train steps
  std::vector<std::vector<float>> la, lb;
  a->begin_episode(ActContext::kTrain);
  Episode ta(11), tb(11);
  for (int k = 0; k < 3; ++k) la.push_back(ta.step(*a, ActContext::kTrain));
  a->begin_episode(ActContext::kEval);
  Episode ea(12);
  for (int k = 0; k < 4; ++k) ea.step(*a, ActContext::kEval);
  for (int k = 0; k < 3; ++k) la.push_back(ta.step(*a, ActContext::kTrain));
  b->begin_episode(ActContext::kTrain);
  for (int k = 0; k < 6; ++k) lb.push_back(tb.step(*b, ActContext::kTrain));
  CHECK(la == lb);
  // an evaluation episode does not depend on the train context's state
  std::vector<std::vector<float>> xa, xb;
  a->begin_episode(ActContext::kEval);
  Episode e1(13), e2(13);
  for (int k = 0; k < 4; ++k) xa.push_back(e1.step(*a, ActContext::kEval));
  b->begin_episode(ActContext::kEval);
  for (int k = 0; k < 4; ++k) xb.push_back(e2.step(*b, ActContext::kEval));
  CHECK(xa == xb);
  // begin_episode resets the state
  Episode r1(14), r2(14);
  a->begin_episode(ActContext::kTrain);
  const auto first = r1.step(*a, ActContext::kTrain);
  r1.step(*a, ActContext::kTrain);
  a->begin_episode(ActContext::kTrain);
  CHECK(r2.step(*a, ActContext::kTrain) == first);
}

TEST_CASE("rmf: masked positions do not contribute to the losses", "[unit][algos][rmf]") {
  for (const std::string rnn : {"gru", "lstm"}) {
    const auto cfg = rmf_config(rnn);
    auto a = algos::make_algorithm(cfg, {5, 3});
    auto b = algos::make_algorithm(cfg, {5, 3});
    const auto batch = make_batch(4, 6, 5, 3, {6, 3, 1, 5}, 21);
    const auto scrambled = scramble_masked(batch, 22);
    for (int i = 0; i < 3; ++i) {
      const auto sa = a->update(batch);
      const auto sb = b->update(scrambled);
      CHECK(std::isfinite(sa.critic_loss));
      CHECK(sa.critic_loss == sb.critic_loss);
      CHECK(sa.actor_loss == sb.actor_loss);
      CHECK(sa.q_mean == sb.q_mean);
      CHECK(sa.actor_updated);  // the rmf preset: policy_delay 1
    }
  }
}

TEST_CASE("rmf: the update's losses and target steps equal TD3's, computed position by position",
          "[unit][algos][rmf]") {
  // each valid position k of each subsequence on its own: the networks run over the prefix that
  // ends there (the RNNs are causal, so this is what the one pass over the subsequence must give)
  for (const std::string rnn : {"gru", "lstm"}) {
    INFO(rnn);
    const auto cfg = rmf_config(rnn, 5, {"algo.policy_noise=0"});  // a deterministic target
    const double gamma = cfg.algo.gamma, tau = cfg.algo.tau;
    REQUIRE(cfg.algo.policy_delay == 1);
    REQUIRE(cfg.algo.rmf.actor_loss_min_q);
    auto agent = algos::make_algorithm(cfg, {5, 3});
    const auto o = hopper_agent_options(rnn);
    const std::int64_t B = 4, L = 6, D = 5, A = 3;
    const auto batch = make_batch(B, L, D, A, {6, 3, 1, 5}, 41);
    auto actor0 = net_of<nets::RmfActor>(*agent, "actor", o);
    auto critic0 = net_of<nets::RmfCritic>(*agent, "critic", o);
    auto actor_t0 = net_of<nets::RmfActor>(*agent, "actor_target", o);
    auto critic_t0 = net_of<nets::RmfCritic>(*agent, "critic_target", o);
    const auto s = agent->update(batch);
    REQUIRE(s.actor_updated);
    auto actor1 = net_of<nets::RmfActor>(*agent, "actor", o);
    auto critic1 = net_of<nets::RmfCritic>(*agent, "critic", o);

    torch::NoGradGuard g;
    const auto field = [&](const std::vector<float>& v, std::int64_t F) {
      return at::from_blob(const_cast<float*>(v.data()), {B, L, F}, at::kFloat);
    };
    const auto obs = field(batch.obs, D), next_obs = field(batch.next_obs, D), act = field(batch.act, A),
               prev_act = field(batch.prev_act, A), rew = field(batch.reward, 1),
               prev_rew = field(batch.prev_reward, 1);
    double critic_loss = 0.0, actor_loss = 0.0, q_mean = 0.0;
    int valid = 0;
    for (std::int64_t b = 0; b < B; ++b) {
      for (std::int64_t k = 0; k < L; ++k) {
        const auto row = static_cast<std::size_t>(b * L + k);
        if (batch.mask[row] == 0.0f) continue;
        ++valid;
        const auto upto = [&](const torch::Tensor& t) { return t.slice(0, b, b + 1).slice(1, 0, k + 1); };
        // the target at o_{k+1}: o_0, o_1..o_{k+1} with a_{-1}, a_0..a_k and r_{-1}, r_0..r_k
        const auto first = [&](const torch::Tensor& t) { return t.slice(0, b, b + 1).slice(1, 0, 1); };
        const auto obs_ext = at::cat({first(obs), upto(next_obs)}, 1);
        const auto act_ext = at::cat({first(prev_act), upto(act)}, 1);
        const auto rew_ext = at::cat({first(prev_rew), upto(rew)}, 1);
        const auto a_next = actor_t0->forward(obs_ext, act_ext, rew_ext, k + 1);  // [1, 1, A]
        const auto [q1t, q2t] = critic_t0->forward(obs_ext, act_ext, rew_ext, a_next, k + 1);
        const double y =
            batch.reward[row] + gamma * (1.0 - batch.done[row]) * std::min(q1t.item<double>(), q2t.item<double>());
        const auto [q1, q2] =
            critic0->forward(upto(obs), upto(prev_act), upto(prev_rew), upto(act).slice(1, k, k + 1), k);
        const double e1 = q1.item<double>() - y, e2 = q2.item<double>() - y;
        critic_loss += e1 * e1 + e2 * e2;
        q_mean += q1.item<double>();
        // the actor loss: the actor before its step, the critic after its step
        const auto a_pi = actor0->forward(upto(obs), upto(prev_act), upto(prev_rew), k);
        const auto [p1, p2] = critic1->forward(upto(obs), upto(prev_act), upto(prev_rew), a_pi, k);
        actor_loss -= std::min(p1.item<double>(), p2.item<double>());
      }
    }
    REQUIRE(valid == 6 + 3 + 1 + 5);
    CHECK_THAT(s.critic_loss, Catch::Matchers::WithinAbs(critic_loss / valid, 1e-5));
    CHECK_THAT(s.q_mean, Catch::Matchers::WithinAbs(q_mean / valid, 1e-5));
    CHECK_THAT(s.actor_loss, Catch::Matchers::WithinAbs(actor_loss / valid, 1e-5));

    // both targets one Polyak step from their initial values towards the updated networks
    const auto check_polyak = [&](torch::nn::Module& online, torch::nn::Module& before, torch::nn::Module& after) {
      const auto on = online.parameters(), b0 = before.parameters(), b1 = after.parameters();
      REQUIRE(on.size() == b1.size());
      for (std::size_t i = 0; i < on.size(); ++i) {
        CHECK(b1[i].allclose(on[i] * tau + b0[i] * (1.0 - tau), 1e-6, 1e-7));
      }
    };
    check_polyak(*actor1, *actor_t0, *net_of<nets::RmfActor>(*agent, "actor_target", o));
    check_polyak(*critic1, *critic_t0, *net_of<nets::RmfCritic>(*agent, "critic_target", o));
    CHECK_FALSE(actor1->parameters()[0].equal(actor0->parameters()[0]));
  }
}

TEST_CASE("rmf: windows are refused, sequences are required", "[unit][algos][rmf]") {
  auto a = algos::make_algorithm(rmf_config(), {5, 3});
  buffer::Batch b;
  b.resize(2, 1, 5, 3);
  CHECK_THROWS_WITH(a->update(b), Catch::Contains("subsequences"));
}

TEST_CASE("rmf: save/load restores everything, including mid-episode hidden states", "[unit][algos][rmf]") {
  for (const std::string rnn : {"gru", "lstm"}) {
    const auto batch = make_batch(4, 6, 5, 3, {6, 6, 4, 2}, 31);
    auto a = algos::make_algorithm(rmf_config(rnn, 3), {5, 3});
    for (int i = 0; i < 3; ++i) a->update(batch);
    std::vector<float> o(5, 0.25f), prev(3, 0.1f), x(3), y(3);
    const float mask = 1.0f;
    // mid-episode in both contexts
    a->begin_episode(algos::ActContext::kTrain);
    a->begin_episode(algos::ActContext::kEval);
    for (int k = 0; k < 3; ++k) {
      o[0] = 0.1f * static_cast<float>(k);
      a->act({o.data(), nullptr, &mask, prev.data(), 0.5f}, x.data(), algos::ActContext::kTrain);
      a->act({o.data(), nullptr, &mask, prev.data(), -0.5f}, x.data(), algos::ActContext::kEval);
    }
    std::stringstream ss;
    a->save(ss);
    auto b = algos::make_algorithm(rmf_config(rnn, 99), {5, 3});  // other weights until load
    b->load(ss);
    CHECK(b->updates() == 3);
    for (auto ctx : {algos::ActContext::kTrain, algos::ActContext::kEval, algos::ActContext::kTrain}) {
      a->act({o.data(), nullptr, &mask, prev.data(), 0.5f}, x.data(), ctx);
      b->act({o.data(), nullptr, &mask, prev.data(), 0.5f}, y.data(), ctx);
      CHECK(x == y);
    }
    for (int i = 0; i < 3; ++i) {
      const auto sa = a->update(batch);
      const auto sb = b->update(batch);
      CHECK(sa.critic_loss == sb.critic_loss);
      CHECK(sa.actor_loss == sb.actor_loss);
    }
    a->act({o.data(), nullptr, &mask, prev.data(), 0.5f}, x.data(), algos::ActContext::kTrain);
    b->act({o.data(), nullptr, &mask, prev.data(), 0.5f}, y.data(), algos::ActContext::kTrain);
    CHECK(x == y);
  }
}

TEST_CASE("rmf: parameter counts on Hopper-v4 position-only", "[unit][algos][rmf]") {
  // defaults: GRU 128, embeddings o 32 / a 16 / r 16, heads 256-256 (BASELINES.md section 6)
  const auto cfg = config::parse_run_config_string("", "test", {"algo.name=rmf"});
  auto agent = algos::make_algorithm(cfg, {5, 3});
  const auto p = agent->params();
  CHECK(p.total == 182755 + 306274);       // actor + critic with both Q heads
  CHECK(p.paper_rule == 182755 + 190817);  // actor + critic with one Q head
}
