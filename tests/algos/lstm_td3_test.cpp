// LSTM-TD3 networks and agent: shapes, masking, the fast LSTM against torch::nn::LSTM, the
// networks against the reference code's layout (an independent re-implementation here from
// torch::nn modules: right-padded histories, output gathered at length - 1), save/load through
// the Algorithm interface, parameter counts.
#include "nets/lstm_td3.h"

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <ATen/ops/abs.h>
#include <ATen/ops/arange.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/gather.h>
#include <ATen/ops/ones.h>
#include <ATen/ops/rand.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/relu.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/zeros.h>
#include <catch2/catch.hpp>
#include <torch/autograd.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/rnn.h>
#include <torch/utils.h>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"
#include "core/rng.h"
#include "nets/stock_twins.h"

using namespace caerl;

namespace {

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) { return at::abs(a - b).max().item<double>(); }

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
  o.lstm_hidden = 10;  // not a multiple of the kernels' 16 lanes
  o.lstm_layers = 1;
  o.after_lstm = {};
  o.current = {9, 9};
  o.post = {11};
  o.past_actions = past_actions;
  return o;
}

std::map<std::string, torch::Tensor> params_by_name(const torch::nn::Module& m) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : m.named_parameters()) out[p.key()] = p.value();
  return out;
}

// largest gradient difference between torch::nn::LSTM `stock` and network k of `fast`
double lstm_grad_diff(const torch::nn::LSTM& stock, const nets::FastLstm& fast, std::int64_t k) {
  const auto src = params_by_name(*fast);
  double worst = 0.0;
  for (const auto& p : stock->named_parameters()) {
    worst = std::max(worst, max_abs_diff(p.value().grad(), src.at(p.key()).grad()[k]));
  }
  return worst;
}

// Network k of a stacked LstmTd3Net (parameters under `prefix`) rebuilt from torch::nn modules
// and evaluated as the reference code does: the history right-padded (its k real steps first),
// the LSTM run over the whole padded length, its output read at index length - 1 (length 0:
// index 0, the response to an all-zero step).
class ReferenceNet {
 public:
  ReferenceNet(const torch::nn::Module& stacked, const std::string& prefix, std::int64_t k,
               const nets::LstmTd3NetOptions& o, std::int64_t current_dim, std::int64_t out_dim)
      : k_(k) {
    const std::int64_t hist_dim = o.obs_dim + (o.past_actions ? o.act_dim : 0);
    std::int64_t d = linears("pre", hist_dim, o.pre_lstm, pre_);
    lstm_ = torch::nn::LSTM(torch::nn::LSTMOptions(d, o.lstm_hidden).num_layers(o.lstm_layers).batch_first(true));
    for (auto& p : lstm_->named_parameters()) pairs_.push_back({p.value(), "lstm." + p.key()});
    const std::int64_t m = linears("after", o.lstm_hidden, o.after_lstm, after_);
    const std::int64_t c = linears("current", current_dim, o.current, current_);
    d = linears("post", m + c, o.post, post_);
    out_ = torch::nn::Linear(d, out_dim);
    pairs_.push_back({out_->weight, "out.weight"});
    pairs_.push_back({out_->bias, "out.bias"});
    // copy network k's weights
    torch::NoGradGuard g;
    const auto src = params_by_name(stacked);
    for (auto& [ref, name] : pairs_) ref.copy_(src.at(prefix + name)[k]);
  }

  // obs [B, W, D], history [B, W-1, F] (zeros where masked), mask [B, W], current [B, C]
  torch::Tensor forward(const torch::Tensor& hist, const torch::Tensor& mask, const torch::Tensor& current) {
    const std::int64_t B = hist.size(0), T = hist.size(1);
    const auto len = mask.slice(1, 0, T).sum(1).to(at::kLong);  // [B]
    // right padding: position j < len holds the window's step T - len + j; j >= len wraps onto a
    // zero (masked) position
    const auto pos = (at::arange(T, at::kLong).unsqueeze(0) + (T - len).unsqueeze(1)).remainder(T);
    auto x = at::gather(hist, 1, pos.unsqueeze(2).expand({B, T, hist.size(2)}));
    for (auto& l : pre_) x = at::relu(l->forward(x));
    x = std::get<0>(lstm_->forward(x));
    for (auto& l : after_) x = at::relu(l->forward(x));
    const auto last = (len - 1).clamp_min(0).view({B, 1, 1}).expand({B, 1, x.size(2)});
    const auto mem = at::gather(x, 1, last).squeeze(1);
    auto cur = current;
    for (auto& l : current_) cur = at::relu(l->forward(cur));
    auto z = at::cat({mem, cur}, 1);
    for (auto& l : post_) z = at::relu(l->forward(z));
    return out_->forward(z);
  }

  // largest difference between this network's gradients and slice k of the stacked ones
  double grad_diff(const torch::nn::Module& stacked, const std::string& prefix) const {
    const auto src = params_by_name(stacked);
    double worst = 0.0;
    for (const auto& [ref, name] : pairs_) {
      worst = std::max(worst, max_abs_diff(ref.grad(), src.at(prefix + name).grad()[k_]));
    }
    return worst;
  }

 private:
  std::int64_t linears(const std::string& name, std::int64_t in, const std::vector<std::int64_t>& sizes,
                       std::vector<torch::nn::Linear>& out) {
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      out.emplace_back(in, sizes[i]);
      const std::string key = name + ".fc" + std::to_string(i) + ".";
      pairs_.push_back({out.back()->weight, key + "weight"});
      pairs_.push_back({out.back()->bias, key + "bias"});
      in = sizes[i];
    }
    return in;
  }

  std::int64_t k_;
  std::vector<torch::nn::Linear> pre_, after_, current_, post_;
  torch::nn::LSTM lstm_{nullptr};
  torch::nn::Linear out_{nullptr};
  std::vector<std::pair<torch::Tensor, std::string>> pairs_;  // reference parameter, stacked name
};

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
      const auto a1 = actor.forward(obs.slice(0, 0, 1), act.slice(0, 0, 1).slice(1, 0, W - 1), mask.slice(0, 0, 1));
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
    // a row with k real steps gives what the same k steps give in a shorter window (less
    // padding in front): row 2 (k = 2) cut to W = 3
    const auto short_obs = obs.slice(0, 2, 3).slice(1, W - 3, W);
    const auto short_act = act.slice(0, 2, 3).slice(1, W - 3, W);
    const auto short_mask = mask.slice(0, 2, 3).slice(1, W - 3, W);
    const auto a_short = actor.forward(short_obs, short_act.slice(1, 0, 2), short_mask);
    CHECK(max_abs_diff(a_short, a.slice(0, 2, 3)) < 1e-6);
  }
}

TEST_CASE("the fast LSTM equals torch::nn::LSTM: outputs and gradients", "[unit][algos][lstm_td3]") {
  torch::manual_seed(2);
  for (const std::int64_t layers : {1, 2}) {
    for (const std::int64_t H : {16, 21}) {  // whole 16-lane blocks; blocks plus a tail
      const std::int64_t K = 2, T = 5, B = 7, I = 6;
      nets::FastLstm fast(nets::FastLstmOptions{I, H, layers, K});
      const auto x0 = at::randn({K, T, B, I});
      const auto w = at::randn({K, B, H});  // loss = sum(w * h_T)
      auto xf = x0.clone().set_requires_grad(true);
      const auto yf = fast->forward(xf, at::ones({B, T}));  // [K, B, H]
      (yf * w).sum().backward();
      for (std::int64_t k = 0; k < K; ++k) {
        auto stock = nets::stock_lstm(fast, k);
        auto xs = x0[k].clone().set_requires_grad(true);         // seq-first [T, B, I]
        const auto ys = std::get<0>(stock->forward(xs))[T - 1];  // [B, H]
        CHECK(max_abs_diff(yf[k], ys) < 1e-5);
        (ys * w[k]).sum().backward();
        CHECK(max_abs_diff(xf.grad()[k], xs.grad()) < 1e-5);
        CHECK(lstm_grad_diff(stock, fast, k) < 1e-5);
      }
    }
  }
}

TEST_CASE("the masked fast LSTM equals torch::nn::LSTM started at the first real step", "[unit][algos][lstm_td3]") {
  torch::manual_seed(3);
  for (const bool force_last : {false, true}) {
    for (const std::int64_t layers : {1, 2}) {
      const std::int64_t T = 5, I = 3, H = 6;
      const std::vector<int> k = {5, 1, 3, 0, 2, 4, 5, 0};  // real (last) steps per row
      const auto B = static_cast<std::int64_t>(k.size());
      nets::FastLstm fast(nets::FastLstmOptions{I, H, layers, 1});
      auto stock = nets::stock_lstm(fast, 0);
      // [B, W] -> the history part [B, T], a strided view as the networks pass it
      const auto mask = left_padded_mask(k, static_cast<int>(T) + 1).slice(1, 0, T);
      const auto x = at::randn({T, B, I});  // garbage in the padded steps too
      const auto w = at::randn({B, H});
      const auto last = fast->forward(x, mask, force_last)[0];  // [B, H]
      (last * w).sum().backward();
      torch::Tensor loss_s = at::zeros({});
      for (std::int64_t b = 0; b < B; ++b) {
        // force_last: a row without history takes the last step alone
        const auto kb = std::max<std::int64_t>(k[static_cast<std::size_t>(b)], force_last ? 1 : 0);
        if (kb == 0) {
          CHECK(last[b].abs().max().item<double>() == 0.0);  // no step taken: the zero state
          continue;
        }
        const auto xb = x.slice(0, T - kb, T).slice(1, b, b + 1);           // [kb, 1, I]
        const auto yb = std::get<0>(stock->forward(xb)).select(0, kb - 1);  // [1, H]
        CHECK(max_abs_diff(yb, last.slice(0, b, b + 1)) < 1e-5);
        loss_s = loss_s + (yb * w.slice(0, b, b + 1)).sum();
      }
      loss_s.backward();
      CHECK(lstm_grad_diff(stock, fast, 0) < 1e-5);
    }
  }
}

TEST_CASE("lstm_td3 networks equal the reference layout (right padding, gather at length - 1)",
          "[unit][algos][lstm_td3]") {
  torch::manual_seed(4);
  for (const bool past : {false, true}) {
    for (const std::int64_t layers : {1, 2}) {
      auto o = small_options(past);
      o.lstm_layers = layers;
      o.after_lstm = {5};
      if (layers == 2) o.pre_lstm = {};  // the LSTM reads the history itself (shared input)
      const int W = 6;
      const auto mask = left_padded_mask({0, 5, 1, 2, 3, 4, 0, 5, 2}, W);
      const auto obs = zero_masked(at::randn({9, W, 4}), mask);
      const auto act = zero_masked(at::rand({9, W, 2}) * 2.0 - 1.0, mask);
      const auto hist_obs = obs.slice(1, 0, W - 1);
      const auto hist = past ? at::cat({hist_obs, act.slice(1, 0, W - 1)}, 2) : hist_obs;
      const auto o_t = obs.select(1, W - 1);
      const auto oa_t = at::cat({o_t, act.select(1, W - 1)}, 1);

      nets::LstmTd3Actor actor(o);
      ReferenceNet actor_ref(actor, "net.", 0, o, 4, 2);
      const auto a = actor.forward(obs, act.slice(1, 0, W - 1), mask);
      const auto a_ref = at::tanh(actor_ref.forward(hist, mask, o_t));
      CHECK(max_abs_diff(a, a_ref) < 1e-5);
      a.sum().backward();
      a_ref.sum().backward();
      CHECK(actor_ref.grad_diff(actor, "net.") < 1e-5);

      nets::LstmTd3TwinCritic critic(o);
      ReferenceNet q1_ref(critic, "net.", 0, o, 6, 1), q2_ref(critic, "net.", 1, o, 6, 1);
      const auto [q1, q2] = critic.forward(obs, act, mask);
      const auto r1 = q1_ref.forward(hist, mask, oa_t);
      const auto r2 = q2_ref.forward(hist, mask, oa_t);
      CHECK(max_abs_diff(q1, r1) < 1e-5);
      CHECK(max_abs_diff(q2, r2) < 1e-5);
      CHECK(max_abs_diff(q1, q2) > 1e-3);  // two different networks
      (q1 + 2.0 * q2).sum().backward();
      (r1 + 2.0 * r2).sum().backward();
      CHECK(q1_ref.grad_diff(critic, "net.") < 1e-5);
      CHECK(q2_ref.grad_diff(critic, "net.") < 1e-5);
    }
  }
}

TEST_CASE("lstm_td3 q1 (the actor-loss path) gives Q1 and its exact action gradient", "[unit][algos][lstm_td3]") {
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
  CHECK(max_abs_diff(qa, qb) < 1e-6);
  qa.sum().backward();
  qb.sum().backward();
  CHECK(max_abs_diff(act_a.grad(), act_b.grad()) < 1e-6);
}

namespace {

config::RunConfig small_lstm_config() {
  return config::parse_run_config_string("", "test",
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

TEST_CASE("lstm_td3 save/load through the Algorithm interface continues identically", "[unit][algos][lstm_td3]") {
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
  const auto cfg_oa =
      config::parse_run_config_string("", "test", {"algo.name=lstm_td3", "algo.lstm.critic_past_actions=true"});
  CHECK(algos::make_algorithm(cfg_oa, {5, 3})->params().total == 183'811 + 2 * 183'937);
  // history 0 has no memory to read: the config refuses it (tests/config), and so does the agent
  // when a program builds the config itself
  auto cfg0 = cfg;
  cfg0.algo.history = 0;
  CHECK_THROWS_WITH(algos::make_algorithm(cfg0, {5, 3}),
                    Catch::Contains("lstm_td3 needs a history of at least 1 step"));
}
