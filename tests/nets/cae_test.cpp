// The CAE encoder and the CAE-TD3 networks: shapes, order sensitivity, the fused convolution and
// the hand-written attention against LibTorch's stock modules, parameter budget, variants.
#include "nets/cae.h"

#include <ATen/ops/allclose.h>
#include <ATen/ops/flip.h>
#include <ATen/ops/ones.h>
#include <ATen/ops/rand.h>
#include <ATen/ops/randn.h>
#include <torch/autograd.h>
#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/conv.h>

#include <catch2/catch.hpp>
#include <sstream>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"

using namespace caerl;

namespace {
nets::CaeNetOptions hopper_p(int variant = 0, bool action_history = true) {
  nets::CaeNetOptions o;
  o.obs_dim = 5;
  o.act_dim = 3;
  o.history = 3;
  o.variant = variant;
  o.action_history = action_history;
  return o;
}
double max_abs(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }
}  // namespace

TEST_CASE("CAE encoder shapes: [B, T, D] -> [B, F], tokens grid or time", "[unit][nets][cae]") {
  torch::manual_seed(0);
  for (bool grid : {true, false}) {
    nets::CaeEncoderOptions o;
    o.steps = 4;
    o.features = 5;
    o.grid_tokens = grid;
    nets::CaeEncoder enc(o);
    const auto x = at::randn({7, 4, 5});
    auto m = at::ones({7, 4});
    m.slice(1, 0, 2).fill_(0);  // first two steps padded
    const auto y = enc->forward(x * m.unsqueeze(2), m);
    REQUIRE(y.sizes() == at::IntArrayRef({7, 64}));
    CHECK(y.isfinite().all().item<bool>());
  }
  nets::CaeEncoderOptions bad;
  bad.channels = 30;
  bad.heads = 4;
  CHECK_THROWS_WITH(nets::CaeEncoder(bad), Catch::Contains("divisible by heads"));
}

TEST_CASE("the CAE encoder can tell the order of the history", "[unit][nets][cae]") {
  torch::manual_seed(1);
  nets::CaeEncoderOptions o;
  o.steps = 4;
  o.features = 5;
  nets::CaeEncoder enc(o);
  const auto x = at::randn({16, 4, 5});
  const auto m = at::ones({16, 4});
  const auto y = enc->forward(x, m);
  const auto y_rev = enc->forward(at::flip(x, {1}), m);
  // reversing time changes every output (not a bag of steps)
  CHECK(((y - y_rev).abs().sum(1) > 1e-3).all().item<bool>());
  // swapping two steps changes the output too
  auto swapped = x.clone();
  swapped.select(1, 1).copy_(x.select(1, 2));
  swapped.select(1, 2).copy_(x.select(1, 1));
  CHECK(((y - enc->forward(swapped, m)).abs().sum(1) > 1e-3).all().item<bool>());
}

TEST_CASE("the fused convolution equals the layer-by-layer depthwise-separable convolution",
          "[unit][nets][cae]") {
  torch::manual_seed(2);
  nets::CaeEncoderOptions o;
  o.steps = 6;
  o.features = 7;
  o.channels = 8;
  o.heads = 2;
  o.kernel_time = 3;
  o.kernel_feature = 3;
  nets::CaeEncoder enc(o);
  auto params = enc->named_parameters();
  namespace F = torch::nn;
  F::Conv2d time(F::Conv2dOptions(1, 8, {3, 1}).padding({1, 0}));
  F::Conv2d feature(F::Conv2dOptions(8, 8, {1, 3}).padding({0, 1}).groups(8));
  F::Conv2d point(F::Conv2dOptions(8, 8, 1));
  {
    torch::NoGradGuard g;
    time->weight.copy_(params["time_weight"].view({8, 1, 3, 1}));
    time->bias.copy_(params["time_bias"]);
    feature->weight.copy_(params["feature_weight"].t().reshape({8, 1, 1, 3}));
    feature->bias.copy_(params["feature_bias"]);
    point->weight.copy_(params["pointwise.weight"].view({8, 8, 1, 1}));
    point->bias.copy_(params["pointwise.bias"]);
  }
  const auto x = at::randn({4, 6, 7});
  // reference: NCHW with H = time, W = features
  const auto ref = point->forward(feature->forward(time->forward(x.unsqueeze(1)))).relu();  // [B, C, T, D]
  const auto ours = enc->conv_features(x).permute({0, 3, 1, 2});
  CHECK(max_abs(ref, ours) < 1e-5);
}

TEST_CASE("the hand-written attention equals torch::nn::MultiheadAttention, gradients too",
          "[unit][nets][cae]") {
  torch::manual_seed(3);
  const int64_t B = 5, L = 9, C = 16, H = 4;
  nets::SelfAttention ours(C, H);
  torch::nn::MultiheadAttention stock(torch::nn::MultiheadAttentionOptions(C, H));
  {
    torch::NoGradGuard g;
    stock->in_proj_weight.copy_(ours->in_proj_weight);
    stock->in_proj_bias.copy_(ours->in_proj_bias);
    stock->out_proj->weight.copy_(ours->out_proj_weight);
    stock->out_proj->bias.copy_(ours->out_proj_bias);
  }
  auto x1 = at::randn({B, L, C}).set_requires_grad(true);
  auto x2 = x1.detach().clone().set_requires_grad(true);
  auto pad = at::zeros({B, L}, at::kBool);
  pad.slice(1, 0, 3).fill_(true);  // 3 padded keys
  const auto additive = pad.to(at::kFloat) * -1e9;
  const auto y1 = ours->forward(x1, additive);
  // stock: sequence-first [L, B, C], key_padding_mask [B, L] true = ignore
  const auto xs = x2.transpose(0, 1);
  const auto y2 = std::get<0>(stock->forward(xs, xs, xs, pad, false)).transpose(0, 1);
  CHECK(max_abs(y1, y2) < 1e-5);
  const auto w = at::randn({B, L, C});
  (y1 * w).sum().backward();
  (y2 * w).sum().backward();
  CHECK(max_abs(x1.grad(), x2.grad()) < 1e-5);
  CHECK(max_abs(ours->in_proj_weight.grad(), stock->in_proj_weight.grad()) < 1e-4);
}

TEST_CASE("CAE-TD3 networks: shapes at every boundary and for every variant", "[unit][nets][cae]") {
  torch::manual_seed(4);
  const int64_t B = 6, W = 4, D = 5, A = 3;
  const auto obs = at::randn({B, W, D});
  const auto act = at::rand({B, W, A}) * 2 - 1;
  const auto mask = at::ones({B, W});
  for (int variant = 0; variant <= 3; ++variant) {
    INFO("variant " << variant);
    nets::CaeActor actor(hopper_p(variant));
    nets::CaeTwinCritic critic(hopper_p(variant));
    const auto a = actor.forward(obs, act.slice(1, 0, W - 1), mask);
    REQUIRE(a.sizes() == at::IntArrayRef({B, A}));
    CHECK((a.abs() <= 1).all().item<bool>());
    const auto window = actor.policy_window(obs, act.slice(1, 0, W - 1), mask, at::randn({B, A}));
    REQUIRE(window.sizes() == at::IntArrayRef({B, W, A}));
    CHECK((window.abs() <= 1).all().item<bool>());
    const auto [q1, q2] = critic.forward(obs, actor.replay_window(obs, act, mask), mask);
    CHECK(q1.sizes() == at::IntArrayRef({B, 1}));
    CHECK(q2.sizes() == at::IntArrayRef({B, 1}));
    if (variant != 2) CHECK(max_abs(actor.replay_window(obs, act, mask), act) == 0.0);
  }
  // variant 2 keeps the stored current action and replaces the history by the actor's outputs
  nets::CaeActor v2(hopper_p(2));
  const auto rw = v2.replay_window(obs, act, mask);
  CHECK(max_abs(rw.select(1, W - 1), act.select(1, W - 1)) == 0.0);
  CHECK(max_abs(rw.slice(1, 0, W - 1), act.slice(1, 0, W - 1)) > 0.0);
}

TEST_CASE("CAE-TD3 on Hopper-v4 position-only is within 10% of the paper's 200,231 parameters",
          "[unit][nets][cae]") {
  const auto cfg = config::parse_run_config_string("", "t", {"algo.name=cae_td3", "env.id=Hopper-v4", "env.obs=position"});
  auto algo = algos::make_algorithm(cfg, {5, 3});
  const auto p = algo->params();
  INFO("paper rule " << p.paper_rule << ", total " << p.total);
  CHECK(std::abs(static_cast<double>(p.paper_rule) - 200231.0) / 200231.0 < 0.10);
}

TEST_CASE("cae_td3 and cae_td3_fo save and load through the Algorithm interface", "[unit][algos][cae]") {
  for (const std::string name : {"cae_td3", "cae_td3_fo"}) {
    INFO(name);
    const auto cfg = config::parse_run_config_string("", "t", {"algo.name=" + name, "env.id=Hopper-v4",
                                                               "env.obs=position", "train.batch_size=8"});
    auto a = algos::make_algorithm(cfg, {5, 3});
    auto b = algos::make_algorithm(cfg, {5, 3});
    CHECK(a->history() == 3);
    buffer::Batch batch;
    batch.resize(8, 4, 5, 3);
    torch::manual_seed(5);
    const auto o = at::randn({8 * 4 * 5}), ac = at::rand({8 * 4 * 3}) * 2 - 1;
    std::copy(o.data_ptr<float>(), o.data_ptr<float>() + o.numel(), batch.obs.begin());
    std::copy(o.data_ptr<float>(), o.data_ptr<float>() + o.numel(), batch.next_obs.begin());
    std::copy(ac.data_ptr<float>(), ac.data_ptr<float>() + ac.numel(), batch.act.begin());
    std::fill(batch.mask.begin(), batch.mask.end(), 1.0f);
    std::fill(batch.next_mask.begin(), batch.next_mask.end(), 1.0f);
    for (int i = 0; i < 3; ++i) a->update(batch);
    std::stringstream ss;
    a->save(ss);
    b->load(ss);
    for (int i = 0; i < 2; ++i) CHECK(a->update(batch).critic_loss == b->update(batch).critic_loss);
    std::vector<float> x(3), y(3);
    a->act({batch.obs.data(), batch.act.data(), batch.mask.data()}, x.data());
    b->act({batch.obs.data(), batch.act.data(), batch.mask.data()}, y.data());
    CHECK(x == y);
  }
}
