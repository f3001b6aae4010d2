// LSTM-TD3 networks and agent: shapes, masking, the fast LSTM against torch::nn::LSTM, the fast
// network against the reference code's right-padded layout, save/load, parameter counts.
#include "nets/lstm_td3.h"

#include <ATen/ops/abs.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/ones.h>
#include <ATen/ops/rand.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/zeros.h>
#include <torch/autograd.h>
#include <torch/nn/modules/rnn.h>
#include <torch/utils.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"
#include "core/rng.h"

using namespace caerl;

namespace {

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
  return at::abs(a - b).max().item<double>();
}

// a left-padded window mask [B, W]: row b has k_b real history steps, the current step is real
torch::Tensor left_padded_mask(const std::vector<int>& k, int W) {
  auto m = at::zeros({static_cast<std::int64_t>(k.size()), W});
  for (std::size_t b = 0; b < k.size(); ++b) {
    for (int w = W - 1 - k[b]; w < W; ++w) m[static_cast<std::int64_t>(b)][w] = 1.0;
  }
  return m;
}

// zeros where mask is 0, as the replay buffer stores windows: x [B, W', F], mask [B, >= W']
torch::Tensor zero_masked(const torch::Tensor& x, const torch::Tensor& mask) {
  return x * mask.slice(1, 0, x.size(1)).unsqueeze(2);
}

// garbage where mask is 0
torch::Tensor garbage_masked(const torch::Tensor& x, const torch::Tensor& mask) {
  const auto m = mask.slice(1, 0, x.size(1)).unsqueeze(2);
  return x * m + (1.0 - m) * (at::randn(x.sizes()) * 50.0);
}

nets::LstmTd3NetOptions small_options(bool past_actions) {
  nets::LstmTd3NetOptions o;
  o.obs_dim = 4;
  o.act_dim = 2;
  o.pre_lstm = {12};
  o.lstm_hidden = 10;
  o.lstm_layers = 1;
  o.after_lstm = {};
  o.current = {9, 9};
  o.post = {11};
  o.past_actions = past_actions;
  return o;
}

// copies every parameter of `from` into `to` by name (the fast and stock networks share names)
void copy_params(torch::nn::Module& to, const torch::nn::Module& from) {
  torch::NoGradGuard g;
  const auto src = from.named_parameters();
  auto dst = to.named_parameters();
  REQUIRE(src.size() == dst.size());
  for (auto& p : dst) p.value().copy_(src[p.key()]);
}

// largest difference of the gradients of two modules with the same parameter names
double max_grad_diff(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.named_parameters();
  const auto pb = b.named_parameters();
  double worst = 0.0;
  for (const auto& p : pa) {
    const auto& ga = p.value().grad();
    const auto& gb = pb[p.key()].grad();
    REQUIRE(ga.defined() == gb.defined());
    if (ga.defined()) worst = std::max(worst, max_abs_diff(ga, gb));
  }
  return worst;
}

}  // namespace

TEST_CASE("lstm_td3 networks: output shapes", "[unit][algos][lstm_td3]") {
  torch::manual_seed(0);
  for (const bool past : {false, true}) {
    for (const std::int64_t layers : {1, 2}) {
      auto o = small_options(past);
      o.lstm_layers = layers;
      o.after_lstm = layers == 2 ? std::vector<std::int64_t>{7} : std::vector<std::int64_t>{};
      const int B = 6, W = 4;
      nets::LstmTd3Actor actor(o);
      nets::LstmTd3TwinCritic critic(o);
      const auto mask = left_padded_mask({0, 1, 2, 3, 3, 1}, W);
      const auto obs = zero_masked(at::randn({B, W, 4}), mask);
      const auto act = zero_masked(at::rand({B, W, 2}) * 2.0 - 1.0, mask);
      const auto a = actor.forward(obs, act.slice(1, 0, W - 1), mask);
      CHECK(a.sizes() == at::IntArrayRef({B, 2}));
      CHECK(a.abs().max().item<float>() <= 1.0f);
      const auto [q1, q2] = critic.forward(obs, act, mask);
      CHECK(q1.sizes() == at::IntArrayRef({B, 1}));
      CHECK(q2.sizes() == at::IntArrayRef({B, 1}));
      CHECK(critic.q1(obs, act, mask).sizes() == at::IntArrayRef({B, 1}));
      // acting: one window
      const auto a1 = actor.forward(obs.slice(0, 0, 1), act.slice(0, 0, 1).slice(1, 0, W - 1),
                                    mask.slice(0, 0, 1));
      CHECK(a1.sizes() == at::IntArrayRef({1, 2}));
    }
  }
}

TEST_CASE("lstm_td3 networks: masked window positions are ignored", "[unit][algos][lstm_td3]") {
  torch::manual_seed(1);
  for (const std::int64_t layers : {1, 2}) {
    auto o = small_options(true);  // past actions in the history of both
    o.lstm_layers = layers;
    const int W = 6;
    nets::LstmTd3Actor actor(o);
    nets::LstmTd3TwinCritic critic(o);
    const auto mask = left_padded_mask({0, 1, 2, 3, 4, 5, 0, 2}, W);
    const auto obs = zero_masked(at::randn({8, W, 4}), mask);
    const auto act = zero_masked(at::rand({8, W, 2}) * 2.0 - 1.0, mask);
    const auto obs_g = garbage_masked(obs, mask);
    const auto act_g = garbage_masked(act, mask);
    torch::NoGradGuard g;
    const auto a = actor.forward(obs, act.slice(1, 0, W - 1), mask);
    const auto a_g = actor.forward(obs_g, act_g.slice(1, 0, W - 1), mask);
    CHECK(at::equal(a, a_g));
    const auto [q1, q2] = critic.forward(obs, act, mask);
    const auto [q1g, q2g] = critic.forward(obs_g, act_g, mask);
    CHECK(at::equal(q1, q1g));
    CHECK(at::equal(q2, q2g));
    // and a row with k real steps gives what the same k steps give in a longer window with
    // more (masked) padding in front: here, the window of row 2 (k = 2) cut to W = 3
    const auto short_obs = obs.slice(0, 2, 3).slice(1, W - 3, W);
    const auto short_act = act.slice(0, 2, 3).slice(1, W - 3, W);
    const auto short_mask = mask.slice(0, 2, 3).slice(1, W - 3, W);
    const auto a_short = actor.forward(short_obs, short_act.slice(1, 0, 2), short_mask);
    CHECK(max_abs_diff(a_short, a.slice(0, 2, 3)) < 1e-6);
  }
}

TEST_CASE("the fast LSTM equals torch::nn::LSTM: outputs and gradients",
          "[unit][algos][lstm_td3]") {
  torch::manual_seed(2);
  for (const std::int64_t layers : {1, 2}) {
    const std::int64_t T = 5, B = 7, I = 6, H = 8;
    nets::FastLstm fast(nets::FastLstmOptions{I, H, layers});
    torch::nn::LSTM stock(torch::nn::LSTMOptions(I, H).num_layers(layers));
    copy_params(*fast, *stock);
    const auto x0 = at::randn({T, B, I});
    const auto weights = at::randn({T, B, H});  // loss = sum(w * y): a gradient at every step
    auto xf = x0.clone().set_requires_grad(true);
    auto xs = x0.clone().set_requires_grad(true);
    const auto yf = fast->forward(xf, at::ones({T, B}));
    const auto ys = std::get<0>(stock->forward(xs));  // seq-first [T, B, H]
    CHECK(max_abs_diff(yf, ys) < 1e-5);
    (yf * weights).sum().backward();
    (ys * weights).sum().backward();
    CHECK(max_abs_diff(xf.grad(), xs.grad()) < 1e-5);
    CHECK(max_grad_diff(*fast, *stock) < 1e-5);
  }
}

TEST_CASE("the masked fast LSTM equals torch::nn::LSTM started at the first real step",
          "[unit][algos][lstm_td3]") {
  torch::manual_seed(3);
  for (const std::int64_t layers : {1, 2}) {
    const std::int64_t T = 5, I = 3, H = 6;
    const std::vector<int> k = {5, 1, 3, 0, 2, 4, 5};  // real (last) steps per row
    const auto B = static_cast<std::int64_t>(k.size());
    nets::FastLstm fast(nets::FastLstmOptions{I, H, layers});
    torch::nn::LSTM stock(torch::nn::LSTMOptions(I, H).num_layers(layers));
    copy_params(*fast, *stock);
    const auto mask = left_padded_mask(k, static_cast<int>(T) + 1).slice(1, 0, T);  // [B, T]
    const auto x = at::randn({T, B, I});  // garbage in the padded steps too
    const auto w = at::randn({B, H});
    auto yf = fast->forward(x, mask.t().contiguous());  // [T, B, H]
    auto last = yf.select(0, T - 1);                    // [B, H]
    (last * w).sum().backward();
    torch::Tensor loss_s = at::zeros({});
    for (std::int64_t b = 0; b < B; ++b) {
      const auto kb = k[static_cast<std::size_t>(b)];
      if (kb == 0) {
        CHECK(last[b].abs().max().item<double>() == 0.0);  // no step taken: the zero state
        continue;
      }
      const auto xb = x.slice(0, T - kb, T).slice(1, b, b + 1);  // [kb, 1, I]
      const auto yb = std::get<0>(stock->forward(xb)).select(0, kb - 1);  // [1, H]
      CHECK(max_abs_diff(yb, last.slice(0, b, b + 1)) < 1e-5);
      loss_s = loss_s + (yb * w.slice(0, b, b + 1)).sum();
    }
    loss_s.backward();
    CHECK(max_grad_diff(*fast, *stock) < 1e-5);
  }
}

TEST_CASE("lstm_td3 networks equal the reference layout (right padding, gather at length - 1)",
          "[unit][algos][lstm_td3]") {
  torch::manual_seed(4);
  for (const bool past : {false, true}) {
    auto o = small_options(past);
    o.after_lstm = {5};
    auto s = o;
    s.stock_lstm = true;
    nets::LstmTd3Actor actor(o), actor_ref(s);
    nets::LstmTd3TwinCritic critic(o), critic_ref(s);
    copy_params(actor_ref, actor);
    copy_params(critic_ref, critic);
    const int W = 6;
    const auto mask = left_padded_mask({0, 5, 1, 2, 3, 4, 0, 5, 2}, W);
    const auto obs = zero_masked(at::randn({9, W, 4}), mask);
    const auto act = zero_masked(at::rand({9, W, 2}) * 2.0 - 1.0, mask);
    const auto a = actor.forward(obs, act.slice(1, 0, W - 1), mask);
    const auto a_ref = actor_ref.forward(obs, act.slice(1, 0, W - 1), mask);
    CHECK(max_abs_diff(a, a_ref) < 1e-5);
    a.sum().backward();
    a_ref.sum().backward();
    CHECK(max_grad_diff(actor, actor_ref) < 1e-5);
    const auto [q1, q2] = critic.forward(obs, act, mask);
    const auto [r1, r2] = critic_ref.forward(obs, act, mask);
    CHECK(max_abs_diff(q1, r1) < 1e-5);
    CHECK(max_abs_diff(q2, r2) < 1e-5);
    (q1 + 2.0 * q2).sum().backward();
    (r1 + 2.0 * r2).sum().backward();
    CHECK(max_grad_diff(critic, critic_ref) < 1e-5);
  }
}

TEST_CASE("lstm_td3 q1 (the actor-loss path) gives the exact action gradient",
          "[unit][algos][lstm_td3]") {
  torch::manual_seed(5);
  nets::LstmTd3TwinCritic critic(small_options(false));
  const int W = 4;
  const auto mask = left_padded_mask({3, 0, 1, 2}, W);
  const auto obs = zero_masked(at::randn({4, W, 4}), mask);
  const auto act0 = zero_masked(at::rand({4, W, 2}) * 2.0 - 1.0, mask);
  auto act_a = act0.clone().set_requires_grad(true);
  auto act_b = act0.clone().set_requires_grad(true);
  const auto qa = critic.q1(obs, act_a, mask);
  const auto qb = critic.forward(obs, act_b, mask).first;
  CHECK(at::equal(qa, qb));
  qa.sum().backward();
  qb.sum().backward();
  CHECK(max_abs_diff(act_a.grad(), act_b.grad()) < 1e-7);
}

namespace {

config::RunConfig small_lstm_config() {
  return config::parse_run_config_string(
      "", "test",
      {"algo.name=lstm_td3", "seed=3", "algo.history=3", "algo.lstm.pre_lstm=[8]",
       "algo.lstm.lstm_hidden=8", "algo.lstm.current=[8]", "algo.lstm.post=[8]"});
}

// a batch with left-padded windows and a window mask consistent with it
buffer::Batch random_batch(int B, int W, int D, int A, Rng& rng) {
  buffer::Batch b;
  b.resize(B, W, D, A);
  for (int i = 0; i < B; ++i) {
    const int k = static_cast<int>(rng.uniform(0.0, W - 0.001));  // real history steps: 0..W-1
    for (int w = 0; w < W; ++w) {
      const bool real = w >= W - 1 - k;
      const bool next_real = w >= W - 2 - k;  // the next window has one more real step
      const auto mi = static_cast<std::size_t>(i * W + w);
      b.mask[mi] = real ? 1.0f : 0.0f;
      b.next_mask[mi] = next_real ? 1.0f : 0.0f;
      for (int d = 0; d < D; ++d) {
        const auto oi = mi * static_cast<std::size_t>(D) + static_cast<std::size_t>(d);
        b.obs[oi] = real ? static_cast<float>(rng.uniform(-1.0, 1.0)) : 0.0f;
        b.next_obs[oi] = next_real ? static_cast<float>(rng.uniform(-1.0, 1.0)) : 0.0f;
      }
      for (int a = 0; a < A; ++a) {
        b.act[mi * static_cast<std::size_t>(A) + static_cast<std::size_t>(a)] =
            real ? static_cast<float>(rng.uniform(-1.0, 1.0)) : 0.0f;
      }
    }
    b.reward[static_cast<std::size_t>(i)] = static_cast<float>(rng.uniform(-1.0, 1.0));
    b.done[static_cast<std::size_t>(i)] = rng.uniform(0.0, 1.0) < 0.1 ? 1.0f : 0.0f;
  }
  return b;
}

}  // namespace

TEST_CASE("lstm_td3 save/load through the Algorithm interface continues identically",
          "[unit][algos][lstm_td3]") {
  const auto cfg = small_lstm_config();
  const algos::AlgoSpec spec{3, 2};
  auto a = algos::make_algorithm(cfg, spec);
  REQUIRE(a->name() == "lstm_td3");
  REQUIRE(a->history() == 3);
  Rng rng(11);
  std::vector<buffer::Batch> batches;
  for (int i = 0; i < 7; ++i) batches.push_back(random_batch(16, 4, 3, 2, rng));
  for (int i = 0; i < 3; ++i) a->update(batches[static_cast<std::size_t>(i)]);
  std::stringstream ss;
  a->save(ss);
  auto b = algos::make_algorithm(cfg, spec);
  b->load(ss);
  CHECK(b->updates() == 3);
  for (int i = 3; i < 7; ++i) {
    const auto sa = a->update(batches[static_cast<std::size_t>(i)]);
    const auto sb = b->update(batches[static_cast<std::size_t>(i)]);
    CHECK(sa.critic_loss == sb.critic_loss);
    CHECK(sa.actor_updated == sb.actor_updated);
    if (sa.actor_updated) CHECK(sa.actor_loss == sb.actor_loss);
    CHECK(std::isfinite(sa.critic_loss));
  }
  // acting on a window with two real steps of history
  const float obs[12] = {0, 0, 0, 0.1f, 0.2f, 0.3f, -0.4f, 0.5f, 0.6f, 0.7f, -0.8f, 0.9f};
  const float past[6] = {0, 0, 0.5f, -0.5f, 0.25f, 0.75f};
  const float mask[4] = {0, 1, 1, 1};
  float xa[2], xb[2];
  a->act({obs, past, mask}, xa);
  b->act({obs, past, mask}, xb);
  CHECK(xa[0] == xb[0]);
  CHECK(xa[1] == xb[1]);
}

TEST_CASE("lstm_td3 with the reference sizes: history 5 and the parameter counts of BASELINES 6",
          "[unit][algos][lstm_td3]") {
  // Hopper-v4 position-only: obs 5, act 3; actor history (o, a), critic history o only
  const auto cfg = config::parse_run_config_string("", "test", {"algo.name=lstm_td3"});
  CHECK(algos::history_length(cfg) == 5);
  const auto agent = algos::make_algorithm(cfg, {5, 3});
  const auto p = agent->params();
  CHECK(p.paper_rule == 183'811 + 183'553);  // actor + one critic
  CHECK(p.total == 183'811 + 2 * 183'553);   // actor + both critics
  // with (o, a) critic histories (the paper's intent): each Q has 3 * 128 more weights
  const auto cfg_oa = config::parse_run_config_string(
      "", "test", {"algo.name=lstm_td3", "algo.lstm.critic_past_actions=true"});
  CHECK(algos::make_algorithm(cfg_oa, {5, 3})->params().total == 183'811 + 2 * 183'937);
  // history 0 has no memory to read
  const auto cfg0 = config::parse_run_config_string("", "test", {"algo.name=lstm_td3", "algo.history=0"});
  CHECK_THROWS_WITH(algos::make_algorithm(cfg0, {5, 3}),
                    Catch::Contains("lstm_td3 needs a history of at least 1 step"));
}
