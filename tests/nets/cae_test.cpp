// The CAE encoder and the CAE-TD3 networks: shapes, order sensitivity, the fused convolution and
// the hand-written attention against LibTorch's stock modules, the hand-written kernels and the
// whole encoder against plain at:: implementations, parameter budget, variants.
#include "nets/cae.h"

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include <ATen/Parallel.h>
#include <ATen/ops/allclose.h>
#include <ATen/ops/constant_pad_nd.h>
#include <ATen/ops/conv2d.h>
#include <ATen/ops/equal.h>
#include <ATen/ops/flip.h>
#include <ATen/ops/layer_norm.h>
#include <ATen/ops/linear.h>
#include <ATen/ops/matmul.h>
#include <ATen/ops/ones.h>
#include <ATen/ops/rand.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/softmax.h>
#include <ATen/ops/zeros.h>
#include <catch2/catch.hpp>
#include <torch/autograd.h>
#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/conv.h>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"
#include "nets/kernels/attention.h"
#include "nets/stock_twins.h"
#include "support/kernel_checks.h"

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

// packed_attention written with plain at:: ops: qkv [B, L, 3C], additive mask [B, L] or undefined
torch::Tensor plain_attention(const torch::Tensor& qkv, const torch::Tensor& mask, int64_t H) {
  const auto B = qkv.size(0), L = qkv.size(1), C = qkv.size(2) / 3, dh = C / H;
  auto head = [&](int64_t part) {
    return qkv.slice(2, part * C, (part + 1) * C).reshape({B, L, H, dh}).transpose(1, 2);
  };
  auto s = at::matmul(head(0), head(1).transpose(2, 3)) / std::sqrt(static_cast<double>(dh));  // [B, H, L, L]
  if (mask.defined()) s = s + mask.view({B, 1, 1, L});
  return at::matmul(at::softmax(s, -1), head(2)).transpose(1, 2).reshape({B, L, C});
}

// the CAE encoder written with plain at:: ops, layer by layer (three Conv2d-style convolutions,
// attention as above, LayerNorm(tokens + attention), masked pooling), from the parameters p
torch::Tensor plain_encoder(std::map<std::string, torch::Tensor>& p, const nets::CaeEncoderOptions& o,
                            const torch::Tensor& x, const torch::Tensor& mask) {
  const auto B = x.size(0), T = x.size(1), D = x.size(2), C = o.channels;
  const auto kt = o.kernel_time, kf = o.kernel_feature;
  // "same" zero padding as explicit pads (odd and even kernels), then unpadded convolutions
  const auto xp = at::constant_pad_nd(x.unsqueeze(1), {0, 0, (kt - 1) / 2, kt - 1 - (kt - 1) / 2});
  auto t1 = at::conv2d(xp, p["time_weight"].view({C, 1, kt, 1}), p["time_bias"]);  // [B, C, T, D]
  t1 = at::constant_pad_nd(t1, {(kf - 1) / 2, kf - 1 - (kf - 1) / 2});
  auto t2 = at::conv2d(t1, p["feature_weight"].t().reshape({C, 1, 1, kf}), p["feature_bias"], at::IntArrayRef{1, 1},
                       at::IntArrayRef{0, 0}, at::IntArrayRef{1, 1}, C);                          // depthwise
  auto z = at::conv2d(t2, p["pointwise.weight"].view({C, C, 1, 1}), p["pointwise.bias"]).relu();  // [B, C, T, D]
  torch::Tensor tokens, valid;
  if (o.grid_tokens) {
    tokens = z.permute({0, 2, 3, 1}).reshape({B, T * D, C});
    valid = mask.unsqueeze(2).expand({B, T, D}).reshape({B, T * D});
  } else {
    tokens = z.mean(3).permute({0, 2, 1});
    valid = mask;
  }
  if (o.positional) tokens = tokens + p["positional"];
  for (int64_t i = 0; i < o.attention_layers; ++i) {
    const auto a = "attention" + std::to_string(i) + ".", n = "attention_norm" + std::to_string(i) + ".";
    const auto qkv = at::linear(tokens, p[a + "in_proj_weight"], p[a + "in_proj_bias"]);
    const auto att = at::linear(plain_attention(qkv, (1.0 - valid) * -1e9, o.heads), p[a + "out_proj_weight"],
                                p[a + "out_proj_bias"]);
    tokens = at::layer_norm(tokens + att, {C}, p[n + "weight"], p[n + "bias"], 1e-5);
  }
  const auto w = valid.unsqueeze(2);
  const auto pooled =
      o.max_pooling ? std::get<0>((tokens + (1.0 - w) * -1e9).max(1)) : (tokens * w).sum(1) / w.sum(1).clamp_min(1.0);
  return at::layer_norm(at::linear(pooled, p["project.weight"], p["project.bias"]), {o.out}, p["out_norm.weight"],
                        p["out_norm.bias"], 1e-5);
}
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

TEST_CASE("the fused convolution equals the layer-by-layer depthwise-separable convolution", "[unit][nets][cae]") {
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

TEST_CASE("the hand-written attention equals torch::nn::MultiheadAttention, gradients too", "[unit][nets][cae]") {
  torch::manual_seed(3);
  const int64_t B = 5, L = 9, C = 16, H = 4;
  nets::SelfAttention ours(C, H);
  auto stock = nets::stock_attention(ours, C, H);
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

TEST_CASE("the vectorised attention kernel equals a plain at:: implementation, gradients too", "[unit][nets][cae]") {
  torch::manual_seed(7);
  for (const bool baseline : {false, true}) {  // the build the CPU picks, then the x86-64 baseline build
    caerl::test::ForcedPath guard(nets::kernels::force_baseline_attention_kernels, baseline);
    INFO((baseline ? "baseline build" : "the CPU's build"));
    struct Shape {
      int64_t B, L, C, H;
    };
    // dh = 8 (the default, one vector), dh not a multiple of 8 (3, 10, 1), dh = 16 (two vectors);
    // L = 1, L not a multiple of 8 or of the 4-row block, L = 20 and 12 (Hopper's tokens)
    for (const Shape sh :
         {Shape{3, 20, 32, 4}, Shape{2, 12, 32, 4}, Shape{4, 1, 32, 4}, Shape{2, 9, 12, 4}, Shape{2, 17, 20, 2},
          Shape{2, 5, 48, 3}, Shape{1, 7, 6, 6}, Shape{2, 30, 16, 2}, Shape{1, 1, 3, 1}}) {
      for (bool masked : {false, true}) {
        const auto [B, L, C, H] = sh;
        INFO("B " << B << " L " << L << " C " << C << " H " << H << (masked ? " masked" : ""));
        torch::Tensor mask, pad;
        if (masked) {
          pad = at::rand({B, L}) < 0.3;
          pad.select(1, L - 1).fill_(false);  // at least one key per row
          mask = pad.to(at::kFloat) * -1e9;
        }
        const auto base = at::randn({B, L, 3 * C}) * 1.5;
        auto x = base.clone().set_requires_grad(true);
        auto xr = base.to(at::kDouble).set_requires_grad(true);  // the reference in double
        const auto y = nets::packed_attention(x, mask, H);
        const auto yr = plain_attention(xr, masked ? mask.to(at::kDouble) : mask, H);
        REQUIRE(y.sizes() == at::IntArrayRef({B, L, C}));
        CHECK(max_abs(y.to(at::kDouble), yr) < 1e-5);
        {
          torch::NoGradGuard g;  // the path without autograd node gives the same values
          CHECK(at::equal(nets::packed_attention(base, mask, H), y.detach()));
        }
        const auto w = at::randn({B, L, C});
        (y * w).sum().backward();
        (yr * w.to(at::kDouble)).sum().backward();
        CHECK(max_abs(x.grad().to(at::kDouble), xr.grad()) < 1e-5);
        if (masked) {  // masked keys get weight exactly 0: no gradient reaches their k and v
          const auto kv_grad = x.grad().slice(2, C, 3 * C);
          CHECK((kv_grad.abs().sum(2) * pad.to(at::kFloat)).sum().item<double>() == 0.0);
        }
        // bit-identical when repeated
        auto x2 = base.clone().set_requires_grad(true);
        const auto y2 = nets::packed_attention(x2, mask, H);
        (y2 * w).sum().backward();
        CHECK(at::equal(y, y2));
        CHECK(at::equal(x.grad(), x2.grad()));
      }
    }
  }
}

TEST_CASE("residual_layer_norm equals at::layer_norm(x + a), gradients too", "[unit][nets][cae]") {
  torch::manual_seed(8);
  for (const bool baseline : {false, true}) {  // the build the CPU picks, then the x86-64 baseline build
    caerl::test::ForcedPath guard(nets::kernels::force_baseline_attention_kernels, baseline);
    INFO((baseline ? "baseline build" : "the CPU's build"));
    for (const int64_t C : {32, 13, 5, 8, 1}) {
      for (const int64_t L : {20, 1}) {
        INFO("C " << C << " L " << L);
        const int64_t B = 3;
        const auto x0 = at::randn({B, L, C}) * 2 + 0.5, a0 = at::randn({B, L, C});
        const auto w0 = at::randn({C}), b0 = at::randn({C});
        auto leaf = [](const torch::Tensor& t, bool dbl) {
          return (dbl ? t.to(at::kDouble) : t.clone()).set_requires_grad(true);
        };
        auto x = leaf(x0, false), a = leaf(a0, false), w = leaf(w0, false), b = leaf(b0, false);
        auto xr = leaf(x0, true), ar = leaf(a0, true), wr = leaf(w0, true), br = leaf(b0, true);
        const auto y = nets::residual_layer_norm(x, a, w, b, 1e-5);
        const auto yr = at::layer_norm(xr + ar, {C}, wr, br, 1e-5);
        CHECK(max_abs(y.to(at::kDouble), yr) < 1e-5);
        {
          torch::NoGradGuard g;
          CHECK(at::equal(nets::residual_layer_norm(x0, a0, w0, b0, 1e-5), y.detach()));
        }
        // an upstream gradient that is contiguous, and one that is a broadcast row (mean pooling)
        for (bool expanded : {false, true}) {
          const auto g = expanded ? at::randn({B, 1, C}).expand({B, L, C}) : at::randn({B, L, C});
          for (auto* t : {&x, &a, &w, &b, &xr, &ar, &wr, &br}) t->mutable_grad() = torch::Tensor();
          nets::residual_layer_norm(x, a, w, b, 1e-5).backward(g);
          at::layer_norm(xr + ar, {C}, wr, br, 1e-5).backward(g.to(at::kDouble));
          CHECK(max_abs(x.grad().to(at::kDouble), xr.grad()) < 1e-4);
          CHECK(max_abs(a.grad().to(at::kDouble), ar.grad()) < 1e-4);
          CHECK(max_abs(w.grad().to(at::kDouble), wr.grad()) < 1e-4);
          CHECK(max_abs(b.grad().to(at::kDouble), br.grad()) < 1e-4);
        }
      }
    }
  }
}

TEST_CASE("forcing the attention kernels' baseline build switches the code that runs", "[unit][nets][cae]") {
#if defined(__x86_64__) && defined(__GNUC__)
  if (!__builtin_cpu_supports("avx2")) return;  // the baseline is what runs anyway
#endif
  torch::manual_seed(9);
  const auto qkv = at::randn({4, 20, 96}) * 1.5;
  const auto x = at::randn({4, 20, 32}), a = at::randn({4, 20, 32}), w = at::randn({32}), b = at::randn({32});
  auto run = [&](bool baseline) {
    caerl::test::ForcedPath guard(nets::kernels::force_baseline_attention_kernels, baseline);
    torch::NoGradGuard no_grad;
    return std::make_pair(nets::packed_attention(qkv, torch::Tensor(), 4), nets::residual_layer_norm(x, a, w, b, 1e-5));
  };
  const auto best = run(false), baseline = run(true), again = run(false);
  CHECK(at::equal(best.first, again.first));  // deterministic, and the switch is off again afterwards
  CHECK(at::equal(best.second, again.second));
#if defined(__OPTIMIZE__)  // an unoptimised build forms no fused multiply-adds
  // fused multiply-adds (x86-64-v3, v4) round differently somewhere
  CHECK_FALSE(at::equal(best.first, baseline.first));
#endif
  CHECK(max_abs(best.first, baseline.first) < 1e-5);
  CHECK(max_abs(best.second, baseline.second) < 1e-5);
}

TEST_CASE("the CAE encoder equals a plain layer-by-layer implementation, gradients too", "[unit][nets][cae]") {
  torch::manual_seed(9);
  struct Case {
    bool grid, max_pooling, padded;
    int64_t T, D, C, heads, kt, kf;
  };
  // the default (grid tokens, mean pooling, no padded step), padded steps (masking in attention
  // and pooling), max pooling, time tokens, odd sizes (C not a multiple of 8, dh = 3; kernels 2, 1)
  for (const Case c : {Case{true, false, false, 4, 5, 32, 4, 3, 3}, Case{true, false, true, 4, 5, 32, 4, 3, 3},
                       Case{true, true, true, 4, 3, 32, 4, 3, 3}, Case{true, true, false, 4, 3, 32, 4, 3, 3},
                       Case{false, false, true, 4, 5, 32, 4, 3, 3}, Case{true, false, true, 3, 2, 12, 4, 2, 1},
                       Case{true, false, false, 1, 1, 8, 1, 3, 3}}) {
    INFO("grid " << c.grid << " max " << c.max_pooling << " padded " << c.padded << " T " << c.T << " D " << c.D
                 << " C " << c.C);
    nets::CaeEncoderOptions o;
    o.steps = c.T;
    o.features = c.D;
    o.channels = c.C;
    o.heads = c.heads;
    o.kernel_time = c.kt;
    o.kernel_feature = c.kf;
    o.grid_tokens = c.grid;
    o.max_pooling = c.max_pooling;
    nets::CaeEncoder enc(o);
    const int64_t B = 6;
    auto mask = at::ones({B, c.T});
    if (c.padded && c.T > 1) {
      mask.slice(0, 0, 3).slice(1, 0, 1).fill_(0);      // rows 0-2: the oldest step padded
      mask.select(0, 4).slice(0, 0, c.T - 1).fill_(0);  // row 4: only the current step
    }
    const auto x0 = at::randn({B, c.T, c.D}) * mask.unsqueeze(2);
    auto x = x0.clone().set_requires_grad(true);  // the input may need a gradient (actor loss)
    auto xr = x0.to(at::kDouble).set_requires_grad(true);
    std::map<std::string, torch::Tensor> ref;
    for (const auto& kv : enc->named_parameters())
      ref[kv.key()] = kv.value().detach().to(at::kDouble).set_requires_grad(true);
    const auto y = enc->forward(x, mask);
    const auto yr = plain_encoder(ref, o, xr, mask.to(at::kDouble));
    REQUIRE(y.sizes() == yr.sizes());
    CHECK(max_abs(y.to(at::kDouble), yr) < 1e-4);
    const auto g = at::randn(y.sizes());
    y.backward(g);
    yr.backward(g.to(at::kDouble));
    CHECK(max_abs(x.grad().to(at::kDouble), xr.grad()) < 1e-4);
    for (const auto& kv : enc->named_parameters()) {
      INFO(kv.key());
      REQUIRE(kv.value().grad().defined());
      CHECK(max_abs(kv.value().grad().to(at::kDouble), ref[kv.key()].grad()) < 1e-4);
    }
  }
}

TEST_CASE("the attention kernels give the same bits however the batch is split over threads", "[unit][nets][cae]") {
  torch::manual_seed(11);
  const int64_t B = 70, L = 20, C = 32, H = 4;  // B > 2 x the kernels' 32 samples per task
  const auto base = at::randn({B, L, 3 * C});
  auto mask = (at::rand({B, L}) < 0.2).to(at::kFloat) * -1e9;
  mask.select(1, L - 1).fill_(0.0);
  const auto w = at::randn({B, L, C});
  auto run = [&](int threads) {
    const int before = at::get_num_threads();
    at::set_num_threads(threads);
    auto x = base.clone().set_requires_grad(true);
    const auto y = nets::packed_attention(x, mask, H);
    (y * w).sum().backward();
    at::set_num_threads(before);
    return std::make_pair(y.detach(), x.grad());
  };
  const auto [y1, g1] = run(1);
  const auto [y2, g2] = run(2);
  CHECK(at::equal(y1, y2));
  CHECK(at::equal(g1, g2));
  // and each sample alone gives its rows of the batched result
  for (int64_t b : {0, 31, 32, 69}) {
    auto x = base.slice(0, b, b + 1).clone().set_requires_grad(true);
    const auto y = nets::packed_attention(x, mask.slice(0, b, b + 1), H);
    (y * w.slice(0, b, b + 1)).sum().backward();
    CHECK(at::equal(y.detach(), y1.slice(0, b, b + 1)));
    CHECK(at::equal(x.grad(), g1.slice(0, b, b + 1)));
  }
  CHECK_THROWS_WITH(nets::packed_attention(base, mask.slice(0, 0, 1), H), Catch::Contains("mask"));
}

TEST_CASE("CaeTwinCritic::q1 (the actor loss) equals Q1 of forward(), and so does its gradient in act",
          "[unit][nets][cae]") {
  torch::manual_seed(12);
  const int64_t B = 6, W = 4, D = 5, A = 3;
  const auto obs = at::randn({B, W, D});
  const auto mask = at::ones({B, W});
  for (int variant = 0; variant <= 3; ++variant) {
    for (bool action_history : {true, false}) {
      INFO("variant " << variant << " action_history " << action_history);
      nets::CaeTwinCritic critic(hopper_p(variant, action_history));
      const auto base = at::rand({B, W, A}) * 2 - 1;
      auto a1 = base.clone().set_requires_grad(true), a2 = base.clone().set_requires_grad(true);
      const auto q_full = critic.forward(obs, a1, mask).first;
      const auto q_actor = critic.q1(obs, a2, mask);
      CHECK(at::equal(q_full, q_actor));
      q_full.sum().backward();
      q_actor.sum().backward();
      CHECK(at::equal(a1.grad(), a2.grad()));
    }
  }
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

TEST_CASE("CAE-TD3 on Hopper-v4 position-only is within 10% of the paper's 200,231 parameters", "[unit][nets][cae]") {
  const auto cfg =
      config::parse_run_config_string("", "t", {"algo.name=cae_td3", "env.id=Hopper-v4", "env.obs=position"});
  auto algo = algos::make_algorithm(cfg, {5, 3});
  const auto p = algo->params();
  INFO("paper rule " << p.paper_rule << ", total " << p.total);
  CHECK(std::abs(static_cast<double>(p.paper_rule) - 200231.0) / 200231.0 < 0.10);
}

TEST_CASE("cae_td3 and cae_td3_fo save and load through the Algorithm interface", "[unit][algos][cae]") {
  for (const std::string name : {"cae_td3", "cae_td3_fo"}) {
    INFO(name);
    const auto cfg = config::parse_run_config_string(
        "", "t", {"algo.name=" + name, "env.id=Hopper-v4", "env.obs=position", "train.batch_size=8"});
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
