// TD3's and FW-TD3's flat networks: which window positions they read, and in which order.
#include "nets/flat.h"

#include <string>
#include <vector>

#include <ATen/ops/allclose.h>
#include <ATen/ops/atanh.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/ones.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/zeros.h>
#include <catch2/catch.hpp>
#include <torch/utils.h>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"

using namespace caerl;

namespace {
nets::MlpImpl& child_mlp(torch::nn::Module& m, const std::string& name) {
  auto* mlp = dynamic_cast<nets::MlpImpl*>(m.named_children()[name].get());
  REQUIRE(mlp != nullptr);
  return *mlp;
}
}  // namespace

TEST_CASE("flat networks read the last K observations oldest first and the current action only", "[unit][nets][flat]") {
  torch::manual_seed(1);
  nets::FlatOptions o;
  o.obs_dim = 2;
  o.act_dim = 3;
  o.window = 3;
  o.hidden = {16, 16};
  nets::FlatActor actor(o);
  nets::FlatTwinCritic critic(o);
  torch::NoGradGuard g;
  // a window of 5 positions: the networks see positions 2..4 (K = 3)
  const std::int64_t B = 4, W = 5;
  const auto obs = at::randn({B, W, 2}), act = at::tanh(at::randn({B, W, 3})), mask = at::ones({B, W});
  const auto past = act.slice(1, 0, W - 1);
  const auto flat = obs.slice(1, 2, W).reshape({B, 6});  // [o_{t-2}, o_{t-1}, o_t]
  const auto a = actor.forward(obs, past, mask);
  CHECK(a.allclose(at::tanh(child_mlp(actor, "mlp").forward(flat)), 1e-6, 1e-7));
  const auto x = at::cat({flat, act.select(1, W - 1)}, 1);  // [flat window, a_t]
  const auto [q1, q2] = critic.forward(obs, act, mask);
  CHECK(q1.allclose(child_mlp(critic, "q1").forward(x), 1e-6, 1e-7));
  CHECK(q2.allclose(child_mlp(critic, "q2").forward(x), 1e-6, 1e-7));
  CHECK(critic.q1(obs, act, mask).equal(q1));
  CHECK(critic.q(1, obs, act, mask).equal(q2));
  CHECK_FALSE(q1.allclose(q2));

  // positions before the last K, the past actions and the mask are not inputs
  auto other = obs.clone(), other_act = act.clone();
  other.slice(1, 0, 2).normal_();
  other_act.slice(1, 0, W - 1).normal_();
  const auto zero_mask = at::zeros({B, W});
  CHECK(actor.forward(other, other_act.slice(1, 0, W - 1), zero_mask).equal(a));
  CHECK(critic.forward(other, other_act, zero_mask).first.equal(q1));
  // each of the last K positions is, and in its place: swapping o_{t-2} and o_t changes the output
  for (std::int64_t k = 2; k < W; ++k) {
    CAPTURE(k);
    auto moved = obs.clone();
    moved.select(1, k).add_(1.0);
    CHECK_FALSE(actor.forward(moved, past, mask).allclose(a, 1e-4, 1e-5));
    CHECK_FALSE(critic.forward(moved, act, mask).first.allclose(q1, 1e-4, 1e-5));
  }
  auto swapped = obs.clone();
  swapped.select(1, 2).copy_(obs.select(1, 4));
  swapped.select(1, 4).copy_(obs.select(1, 2));
  CHECK_FALSE(actor.forward(swapped, past, mask).allclose(a, 1e-4, 1e-5));
  auto moved_act = act.clone();
  moved_act.select(1, W - 1).mul_(-1.0);
  CHECK_FALSE(critic.forward(obs, moved_act, mask).first.allclose(q1, 1e-4, 1e-5));
}

TEST_CASE("fw_td3 acts on its window of 3 observations, td3 on the current one", "[unit][nets][flat]") {
  for (const std::string algo : {"td3", "fw_td3"}) {
    INFO(algo);
    const auto cfg = config::parse_run_config_string("", "t", {"algo.name=" + algo, "env.id=Pendulum-v1"});
    auto agent = algos::make_algorithm(cfg, {3, 1});
    const int W = agent->history() + 1;
    CHECK(W == (algo == "td3" ? 1 : 3));
    std::vector<float> obs(static_cast<std::size_t>(3 * W), 0.3f), past(static_cast<std::size_t>(W - 1), 0.2f),
        mask(static_cast<std::size_t>(W), 1.0f), prev(1, 0.2f);
    const auto act = [&] {
      float a = 0.0f;
      agent->act({obs.data(), past.data(), mask.data(), prev.data(), 0.0f}, &a);
      return a;
    };
    const float a = act();
    for (std::size_t i = 0; i < obs.size(); ++i) {  // every component of every position is an input
      CAPTURE(i);
      obs[i] = -2.0f;
      CHECK(act() != a);
      obs[i] = 0.3f;
    }
    if (W > 1) {  // past actions and the mask are not
      past[0] = -0.9f;
      mask[0] = 0.0f;
      CHECK(act() == a);
    }
  }
}

TEST_CASE("the pre-activation penalty is w mean_b sum_k u^2 of the recorded forwards, its gradient added to the loss's",
          "[unit][nets][flat]") {
  torch::manual_seed(2);
  nets::FlatOptions o;
  o.obs_dim = 3;
  o.act_dim = 2;
  o.hidden = {8, 8};
  nets::FlatActor actor(o);
  const std::int64_t B = 6;
  const auto obs = at::randn({B, 1, 3}), past = at::zeros({B, 0, 2}), mask = at::ones({B, 1});
  const auto grads = [&] {
    std::vector<torch::Tensor> g;
    for (auto& p : actor.parameters()) g.push_back(p.grad().clone());
    for (auto& p : actor.parameters()) p.mutable_grad().zero_();
    return g;
  };
  const double w = 0.01;
  // without a weight, or without recording, there is no term
  actor.record_pre_activations(true);
  (void)actor.forward(obs, past, mask);
  CHECK_FALSE(actor.take_pre_activation_penalty().defined());
  actor.set_pre_activation_weight(w);
  actor.record_pre_activations(false);
  (void)actor.forward(obs, past, mask);
  CHECK_FALSE(actor.take_pre_activation_penalty().defined());
  {
    torch::NoGradGuard no_grad;  // nor for a forward without autograd
    actor.record_pre_activations(true);
    (void)actor.forward(obs, past, mask);
    actor.record_pre_activations(false);
    CHECK_FALSE(actor.take_pre_activation_penalty().defined());
  }

  // the loss's gradient alone, then the penalty's alone, then both
  actor.forward(obs, past, mask).sum().backward();
  const auto g_loss = grads();
  actor.record_pre_activations(true);
  const auto y = actor.forward(obs, past, mask);
  actor.record_pre_activations(false);
  const auto penalty = actor.take_pre_activation_penalty();
  REQUIRE(penalty.defined());
  CHECK_FALSE(actor.take_pre_activation_penalty().defined());  // taken once
  torch::NoGradGuard no_grad_check;
  {
    const auto u = at::atanh(y.detach());  // the pre-activations
    const double expected = w * (u * u).sum(1).mean().item<double>();
    CHECK(penalty.item<double>() == Approx(expected).epsilon(1e-4));
  }
  {
    at::AutoGradMode on(true);
    penalty.backward();
  }
  const auto g_pen = grads();
  {
    at::AutoGradMode on(true);
    actor.record_pre_activations(true);
    const auto y2 = actor.forward(obs, past, mask);
    actor.record_pre_activations(false);
    (y2.sum() + actor.take_pre_activation_penalty()).backward();
  }
  const auto g_both = grads();
  REQUIRE(g_both.size() == g_loss.size());
  bool penalty_moves_something = false;
  for (std::size_t i = 0; i < g_both.size(); ++i) {
    CHECK(at::allclose(g_both[i], g_loss[i] + g_pen[i], 1e-5, 1e-7));
    penalty_moves_something = penalty_moves_something || g_pen[i].abs().max().item<float>() > 0.0f;
  }
  CHECK(penalty_moves_something);
}
