// The one TD3 update against hand-computed targets, the policy delay, and Polyak averaging.
#include "algos/td3_core.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <ATen/Parallel.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/rand.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/tensor.h>
#include <catch2/catch.hpp>
#include <torch/autograd.h>
#include <torch/nn/modules/linear.h>
#include <torch/serialize/input-archive.h>

#include "config/algo_traits.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "nets/mlp.h"

using namespace caerl;
using Catch::Matchers::WithinAbs;

namespace {

// a = tanh(u . flat(obs window) + c)
class LinearActor : public nets::ActorBase {
 public:
  explicit LinearActor(double bias = 0.1) : bias_(bias) {
    fc = register_module("fc", torch::nn::Linear(2, 1));
    set();
  }
  void set() {
    torch::NoGradGuard g;
    fc->weight.copy_(at::tensor({0.5f, -0.25f}).view({1, 2}));
    fc->bias.fill_(bias_);
  }
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor&, const torch::Tensor&) override {
    return squash(fc->forward(obs.reshape({obs.size(0), -1})));
  }
  double bias_;
  torch::nn::Linear fc{nullptr};
};

// Q_i = w_i . [flat(obs window), flat(action window)] + b_i
class LinearCritic : public nets::TwinCriticBase {
 public:
  LinearCritic() {
    q1 = register_module("q1", torch::nn::Linear(4, 1));
    q2 = register_module("q2", torch::nn::Linear(4, 1));
    torch::NoGradGuard g;
    q1->weight.copy_(at::tensor({1.0f, 0.5f, 2.0f, -1.0f}).view({1, 4}));
    q1->bias.fill_(0.2);
    q2->weight.copy_(at::tensor({-0.5f, 1.0f, 1.5f, 0.5f}).view({1, 4}));
    q2->bias.fill_(-0.1);
  }
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                  const torch::Tensor&) override {
    const auto x = at::cat({obs.reshape({obs.size(0), -1}), act.reshape({act.size(0), -1})}, 1);
    return {q1->forward(x), q2->forward(x)};
  }
  std::int64_t single_critic_params() const override { return nets::count_params(*q1); }
  torch::nn::Linear q1{nullptr}, q2{nullptr};
};

double actor_fn(double o0, double o1) { return std::tanh(0.5 * o0 - 0.25 * o1 + 0.1); }
double q1_fn(double o0, double o1, double a0, double a1) { return 1.0 * o0 + 0.5 * o1 + 2.0 * a0 - 1.0 * a1 + 0.2; }
double q2_fn(double o0, double o1, double a0, double a1) { return -0.5 * o0 + 1.0 * o1 + 1.5 * a0 + 0.5 * a1 - 0.1; }

buffer::Batch hand_batch() {
  // B = 3, W = 2 (N = 1), obs_dim = act_dim = 1. Sample 0's target takes Q1' (the smaller),
  // sample 1's Q2', sample 2 is terminal: a target of Q1' alone, or of max(Q1', Q2'), or one
  // that bootstraps through done gives another loss.
  buffer::Batch b;
  b.resize(3, 2, 1, 1);
  b.obs = {0.3f, -0.7f, 1.0f, 0.4f, 0.5f, 2.0f};
  b.act = {0.2f, -0.6f, -0.1f, 0.9f, 0.3f, -0.2f};
  b.mask = {1, 1, 1, 1, 1, 1};
  b.next_obs = {-0.7f, 0.25f, 0.4f, -1.5f, 2.0f, 2.0f};
  b.next_mask = {1, 1, 1, 1, 1, 1};
  b.reward = {1.5f, -2.0f, 0.7f};
  b.done = {0.0f, 0.0f, 1.0f};
  return b;
}

enum class Target { min, q1, max };

// TD3's critic loss on hand_batch() by hand, with the target actor's action moved by eps[i] on
// sample i (before the clamp to [-1, 1]), the target taking `t` of the two target critics, and
// the networks at their initial parameters
double hand_critic_loss(const buffer::Batch& b, double gamma, const std::vector<double>& eps, Target t = Target::min,
                        bool use_done = true) {
  double loss = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t k = 2 * i;
    // target: a' = pi'(next window) + eps; next action window = [a_t, a']
    const double a_next = std::clamp(actor_fn(b.next_obs[k], b.next_obs[k + 1]) + eps[i], -1.0, 1.0);
    const double q1n = q1_fn(b.next_obs[k], b.next_obs[k + 1], b.act[k + 1], a_next);
    const double q2n = q2_fn(b.next_obs[k], b.next_obs[k + 1], b.act[k + 1], a_next);
    const double qn = t == Target::min ? std::min(q1n, q2n) : t == Target::q1 ? q1n : std::max(q1n, q2n);
    const double y = b.reward[i] + gamma * (use_done ? 1.0 - b.done[i] : 1.0) * qn;
    const double q1 = q1_fn(b.obs[k], b.obs[k + 1], b.act[k], b.act[k + 1]);
    const double q2 = q2_fn(b.obs[k], b.obs[k + 1], b.act[k], b.act[k + 1]);
    loss += ((q1 - y) * (q1 - y) + (q2 - y) * (q2 - y)) / 3.0;  // mean over the batch of 3
  }
  return loss;
}

// the parameters of a module, detached copies in registration order
std::vector<torch::Tensor> params_of(torch::nn::Module& m) {
  std::vector<torch::Tensor> v;
  for (const auto& p : m.parameters()) v.push_back(p.detach().clone());
  return v;
}

// a TD3 agent on the linear networks, which it keeps: actors and critics are [online, target]
struct LinearAgent {
  std::vector<std::shared_ptr<LinearActor>> actors;
  std::vector<std::shared_ptr<LinearCritic>> critics;
  std::unique_ptr<algos::Algorithm> agent;
};
LinearAgent linear_agent(const algos::Td3Options& o) {
  LinearAgent a;
  a.agent = algos::make_td3_agent(
      "test", 1, {1, 1},
      [&] {
        a.actors.push_back(std::make_shared<LinearActor>());
        return a.actors.back();
      },
      [&] {
        a.critics.push_back(std::make_shared<LinearCritic>());
        return a.critics.back();
      },
      o, 1);
  return a;
}

}  // namespace

TEST_CASE("the TD3 critic target is r + gamma (1 - d) min(Q1', Q2') with shifted action windows",
          "[unit][algos][td3]") {
  algos::Td3Options o;
  o.gamma = 0.9;
  o.policy_noise = 0.0;  // deterministic target for the hand computation
  o.noise_clip = 0.5;
  o.critic_lr = 1e-3;
  auto agent = algos::make_td3_agent(
      "test", 1, {1, 1}, [] { return std::make_shared<LinearActor>(); },
      [] { return std::make_shared<LinearCritic>(); }, o, 1);
  const auto b = hand_batch();
  const std::vector<double> no_noise = {0, 0, 0};
  const double loss = hand_critic_loss(b, o.gamma, no_noise);
  // the batch tells the right target from the wrong ones
  CHECK(std::abs(loss - hand_critic_loss(b, o.gamma, no_noise, Target::q1)) > 0.05);
  CHECK(std::abs(loss - hand_critic_loss(b, o.gamma, no_noise, Target::max)) > 0.05);
  CHECK(std::abs(loss - hand_critic_loss(b, o.gamma, no_noise, Target::min, false)) > 0.05);

  const auto s = agent->update(b);
  CHECK_THAT(s.critic_loss, WithinAbs(loss, 1e-5));
  CHECK_FALSE(s.actor_updated);  // policy_delay 2: first update is critic-only
  CHECK(std::isnan(s.actor_loss));
  const auto s2 = agent->update(b);
  CHECK(s2.actor_updated);
  CHECK(std::isfinite(s2.actor_loss));
  CHECK(agent->updates() == 2);
}

TEST_CASE(
    "the actor loss is -mean Q1(s, [a_past, pi(s)]) on the just-updated critic; targets follow "
    "by Polyak on actor updates only",
    "[unit][algos][td3]") {
  algos::Td3Options o;
  o.gamma = 0.9;
  o.tau = 0.25;  // large, so a wrong orientation (tau on the target) shows
  o.policy_noise = 0.0;
  o.actor_lr = 1e-2;
  o.critic_lr = 1e-2;
  auto linear = linear_agent(o);
  auto& actors = linear.actors;
  auto& critics = linear.critics;
  auto& agent = linear.agent;
  REQUIRE(actors.size() == 2);
  REQUIRE(critics.size() == 2);
  const auto b = hand_batch();
  const auto actor0 = params_of(*actors[0]), critic0 = params_of(*critics[0]);
  const auto same = [](const std::vector<torch::Tensor>& x, const std::vector<torch::Tensor>& y) {
    bool eq = x.size() == y.size();
    for (std::size_t i = 0; eq && i < x.size(); ++i) eq = x[i].equal(y[i]);
    return eq;
  };
  // Polyak of `online` into `target_before`: tau * online + (1 - tau) * target_before
  const auto polyak = [&](const std::vector<torch::Tensor>& online, const std::vector<torch::Tensor>& before) {
    std::vector<torch::Tensor> v;
    for (std::size_t i = 0; i < online.size(); ++i) v.push_back(online[i] * o.tau + before[i] * (1.0 - o.tau));
    return v;
  };
  const auto close = [](const std::vector<torch::Tensor>& x, const std::vector<torch::Tensor>& y) {
    bool eq = x.size() == y.size();
    for (std::size_t i = 0; eq && i < x.size(); ++i) eq = x[i].allclose(y[i], 1e-6, 1e-7);
    return eq;
  };

  // update 1: the critic moves, nothing else
  agent->update(b);
  CHECK_FALSE(same(params_of(*critics[0]), critic0));
  CHECK(same(params_of(*actors[0]), actor0));
  CHECK(same(params_of(*actors[1]), actor0));
  CHECK(same(params_of(*critics[1]), critic0));

  // update 2: the actor's loss on the critic after this update's critic step, the actor as it
  // was (its first step), then both targets one Polyak step towards the online networks
  const auto s2 = agent->update(b);
  REQUIRE(s2.actor_updated);
  const auto critic2 = params_of(*critics[0]);
  double actor_loss = 0.0;
  {
    torch::NoGradGuard g;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t k = 2 * i;
      const double a_pi = actor_fn(b.obs[k], b.obs[k + 1]);
      const auto x = at::tensor({b.obs[k], b.obs[k + 1], b.act[k], static_cast<float>(a_pi)}).view({1, 4});
      actor_loss -= critics[0]->q1->forward(x).item<double>() / 3.0;
    }
  }
  CHECK_THAT(s2.actor_loss, WithinAbs(actor_loss, 1e-5));
  // -Q1, not -min(Q1, Q2): the two differ on this batch
  double min_loss = 0.0;
  {
    torch::NoGradGuard g;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t k = 2 * i;
      const auto x =
          at::tensor({b.obs[k], b.obs[k + 1], b.act[k], static_cast<float>(actor_fn(b.obs[k], b.obs[k + 1]))})
              .view({1, 4});
      min_loss -= std::min(critics[0]->q1->forward(x).item<double>(), critics[0]->q2->forward(x).item<double>()) / 3.0;
    }
  }
  CHECK(std::abs(actor_loss - min_loss) > 0.05);
  const auto actor2 = params_of(*actors[0]);
  CHECK_FALSE(same(actor2, actor0));
  const auto actor_target2 = polyak(actor2, actor0), critic_target2 = polyak(critic2, critic0);
  CHECK(close(params_of(*actors[1]), actor_target2));
  CHECK(close(params_of(*critics[1]), critic_target2));

  // update 3: critic only again, targets untouched; update 4: a second Polyak step
  agent->update(b);
  CHECK(same(params_of(*actors[0]), actor2));
  CHECK(close(params_of(*actors[1]), actor_target2));
  CHECK(close(params_of(*critics[1]), critic_target2));
  REQUIRE(agent->update(b).actor_updated);
  CHECK(close(params_of(*actors[1]), polyak(params_of(*actors[0]), actor_target2)));
  CHECK(close(params_of(*critics[1]), polyak(params_of(*critics[0]), critic_target2)));
}

TEST_CASE("a non-finite actor loss takes no actor step; the critic's step and targets go on", "[unit][algos][td3]") {
  algos::Td3Options o;
  o.policy_noise = 0.0;
  auto linear = linear_agent(o);
  auto& actors = linear.actors;
  auto& critics = linear.critics;
  auto& agent = linear.agent;
  REQUIRE(actors.size() == 2);
  {
    torch::NoGradGuard g;  // the online actor acts NaN; its target (the critic's targets) stays finite
    actors[0]->fc->bias.fill_(std::numeric_limits<float>::quiet_NaN());
  }
  const auto weight0 = actors[0]->fc->weight.detach().clone();
  const auto actor_target0 = params_of(*actors[1]);
  const auto b = hand_batch();
  REQUIRE(std::isfinite(agent->update(b).critic_loss));  // critic only (policy delay 2)
  const auto critic_target1 = params_of(*critics[1]);
  const auto s = agent->update(b);
  CHECK(std::isfinite(s.critic_loss));
  CHECK(s.actor_updated);
  CHECK_FALSE(std::isfinite(s.actor_loss));
  CHECK(actors[0]->fc->weight.equal(weight0));  // no actor step ...
  const auto actor_target2 = params_of(*actors[1]);
  for (std::size_t i = 0; i < actor_target0.size(); ++i)
    CHECK(actor_target2[i].equal(actor_target0[i]));  // ... nor its Polyak
  const auto critic_target2 = params_of(*critics[1]);
  bool moved = false;
  for (std::size_t i = 0; i < critic_target1.size(); ++i) moved = moved || !critic_target2[i].equal(critic_target1[i]);
  CHECK(moved);  // the critic's targets follow its (finite) step
  CHECK(agent->updates() == 2);
}

TEST_CASE("the actor's pre-activation penalty adds the gradient of w mean_b sum_k u^2", "[unit][algos][td3]") {
  for (const double w : {0.0, 0.3}) {
    CAPTURE(w);
    torch::manual_seed(3);
    const auto obs = at::randn({5, 2, 1}) * 2.0, c = at::randn({5, 1});
    LinearActor a, ref;
    a.set_pre_activation_weight(w);
    // the actor loss as the TD3 update forms it: the forward recorded, then its penalty term
    a.record_pre_activations(true);
    auto loss = -(a.forward(obs, {}, {}) * c).mean();
    a.record_pre_activations(false);
    const auto penalty = a.take_pre_activation_penalty();
    CHECK(penalty.defined() == (w > 0.0));
    if (penalty.defined()) loss = loss + penalty;
    loss.backward();
    // autograd of tanh and of the penalty written out
    const auto u = ref.fc->forward(obs.reshape({5, -1}));
    (-(at::tanh(u) * c).mean() + w * u.pow(2).sum(1).mean()).backward();
    CHECK(a.fc->weight.grad().allclose(ref.fc->weight.grad(), 1e-6, 1e-7));
    CHECK(a.fc->bias.grad().allclose(ref.fc->bias.grad(), 1e-6, 1e-7));
    if (w == 0.0) CHECK(a.fc->weight.grad().equal(ref.fc->weight.grad()));
  }
}

TEST_CASE("a saturated actor gets no gradient, and the pre-activation penalty pulls it back", "[unit][algos][td3]") {
  // bias 20: tanh is exactly 1 in float32 on every state, so -Q1's gradient through it is 0
  for (const double w : {0.0, 1e-3}) {
    CAPTURE(w);
    algos::Td3Options o;
    o.policy_delay = 1;
    o.actor_lr = 1e-2;
    o.policy_pre_activation_weight = w;
    std::vector<std::shared_ptr<LinearActor>> made;  // [online, target]
    auto agent = algos::make_td3_agent(
        "test", 1, {1, 1},
        [&] {
          made.push_back(std::make_shared<LinearActor>(20.0));
          return made.back();
        },
        [] { return std::make_shared<LinearCritic>(); }, o, 1);
    REQUIRE(made.size() == 2);
    CHECK(made[0]->pre_activation_weight() == w);
    CHECK(made[1]->pre_activation_weight() == 0.0);  // the target is never trained
    for (int i = 0; i < 3; ++i) REQUIRE(agent->update(hand_batch()).actor_updated);
    const float bias = made[0]->fc->bias.item<float>();
    if (w == 0.0) {
      CHECK(bias == 20.0f);  // stuck
    } else {
      CHECK_THAT(bias, WithinAbs(20.0 - 3 * o.actor_lr, 1e-4));  // Adam: lr per step down
    }
  }
}

TEST_CASE("target smoothing noise is clipped to +-noise_clip before the action clamp", "[unit][algos][td3]") {
  // with a noise std far above the clip every sample's noise is exactly +-noise_clip, so the
  // critic loss is one of the 4 losses of eps = +-0.1 on the two bootstrapping samples (the third
  // is terminal); without the clip the target actions would be clamped to +-1, other losses
  algos::Td3Options o;
  o.gamma = 0.9;
  o.policy_noise = 1e6;
  o.noise_clip = 0.1;
  const auto b = hand_batch();
  std::vector<double> clipped, unclipped;
  for (const double e0 : {-1.0, 1.0}) {
    for (const double e1 : {-1.0, 1.0}) {
      clipped.push_back(hand_critic_loss(b, o.gamma, {e0 * o.noise_clip, e1 * o.noise_clip, 0}));
      unclipped.push_back(hand_critic_loss(b, o.gamma, {e0 * 10, e1 * 10, 0}));
    }
  }
  for (const double c : clipped) {
    for (const double u : unclipped) REQUIRE(std::abs(c - u) > 1e-3);
  }
  std::set<std::size_t> seen;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    auto agent = algos::make_td3_agent(
        "test", 1, {1, 1}, [] { return std::make_shared<LinearActor>(); },
        [] { return std::make_shared<LinearCritic>(); }, o, seed);
    const double loss = agent->update(b).critic_loss;
    CAPTURE(seed, loss);
    std::size_t match = clipped.size();
    for (std::size_t i = 0; i < clipped.size(); ++i) {
      if (std::abs(loss - clipped[i]) < 1e-5) match = i;
    }
    CHECK(match < clipped.size());
    seen.insert(match);
  }
  CHECK(seen.size() >= 3);  // the noise's sign is random per sample
}

TEST_CASE("polyak averages parameters and buffers; tau = 1 copies", "[unit][algos][td3]") {
  torch::nn::Linear a(2, 1), b(2, 1);
  {
    torch::NoGradGuard g;
    a->weight.fill_(1.0);
    a->bias.fill_(1.0);
    b->weight.fill_(0.0);
    b->bias.fill_(0.0);
  }
  nets::polyak(*b, *a, 0.25);
  CHECK(b->weight[0][0].item<float>() == Approx(0.25));
  nets::polyak(*b, *a, 0.25);
  CHECK(b->weight[0][0].item<float>() == Approx(0.25 + 0.75 * 0.25));
  nets::polyak(*b, *a, 1.0);
  CHECK(b->bias[0].item<float>() == 1.0f);
}

TEST_CASE("save/load restores networks, optimisers and the noise RNG exactly", "[unit][algos][td3]") {
  algos::Td3Options o;
  auto make = [&] {
    return algos::make_td3_agent(
        "test", 1, {1, 1}, [] { return std::make_shared<LinearActor>(); },
        [] { return std::make_shared<LinearCritic>(); }, o, 7);
  };
  auto a = make();
  const auto batch = hand_batch();
  for (int i = 0; i < 3; ++i) a->update(batch);
  std::stringstream ss;
  a->save(ss);
  auto b = make();
  b->load(ss);
  CHECK(b->updates() == 3);
  for (int i = 0; i < 4; ++i) {
    const auto sa = a->update(batch);
    const auto sb = b->update(batch);
    CHECK(sa.critic_loss == sb.critic_loss);
    CHECK(sa.actor_updated == sb.actor_updated);
  }
  const float obs[2] = {0.1f, 0.2f}, past[1] = {0.3f}, mask[2] = {1, 1};
  float x = 0, y = 0;
  a->act({obs, past, mask}, &x);
  b->act({obs, past, mask}, &y);
  CHECK(x == y);
}

namespace {
// LinearActor's parameters with a third input: the same names, other shapes
class WiderActor : public nets::ActorBase {
 public:
  WiderActor() { fc = register_module("fc", torch::nn::Linear(3, 1)); }
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor&, const torch::Tensor&) override {
    return squash(fc->forward(obs.reshape({obs.size(0), -1})));
  }
  torch::nn::Linear fc{nullptr};
};
}  // namespace

TEST_CASE("a checkpoint without an algorithm id (from older builds) loads where its shapes fit", "[unit][algos][td3]") {
  algos::Td3Options o;
  const auto agent = [&](const std::string& name, bool wider) {
    algos::ActorFactory actor = [] { return std::make_shared<LinearActor>(); };
    if (wider) actor = [] { return std::make_shared<WiderActor>(); };
    return algos::make_td3_agent(
        name, 1, {1, 1}, actor, [] { return std::make_shared<LinearCritic>(); }, o, 7);
  };
  auto a = agent("", false);  // an agent without an id writes none, as every agent did before
  for (int i = 0; i < 2; ++i) a->update(hand_batch());
  std::stringstream ckpt;
  a->save(ckpt);
  const std::string bytes = ckpt.str();
  std::stringstream in(bytes);
  auto b = agent("test", false);
  b->load(in);
  CHECK(b->updates() == 2);
  CHECK(a->update(hand_batch()).critic_loss == b->update(hand_batch()).critic_loss);
  std::stringstream in2(bytes);
  CHECK_THROWS_WITH(agent("test", true)->load(in2),
                    Catch::Contains("checkpoint does not fit this test agent: actor.fc.weight is [1, 2] in the "
                                    "checkpoint, [1, 3] here"));
}

namespace {
// B = 16 windows of Hopper-v4 position-only (obs 5, act 3) with window W; the first `padded`
// windows have their oldest positions masked (zero_pad episode starts), to take the masked path
buffer::Batch random_batch(int W, int padded) {
  buffer::Batch b;
  b.resize(16, W, 5, 3);
  torch::manual_seed(11);
  const auto o = at::randn({16 * W * 5}), o2 = at::randn({16 * W * 5}), a = at::rand({16 * W * 3}) * 2 - 1;
  const auto r = at::randn({16});
  std::copy(o.data_ptr<float>(), o.data_ptr<float>() + o.numel(), b.obs.begin());
  std::copy(o2.data_ptr<float>(), o2.data_ptr<float>() + o2.numel(), b.next_obs.begin());
  std::copy(a.data_ptr<float>(), a.data_ptr<float>() + a.numel(), b.act.begin());
  std::copy(r.data_ptr<float>(), r.data_ptr<float>() + 16, b.reward.begin());
  std::fill(b.mask.begin(), b.mask.end(), 1.0f);
  std::fill(b.next_mask.begin(), b.next_mask.end(), 1.0f);
  for (int i = 0; i < padded; ++i) {
    for (int t = 0; t + 1 < W && t <= i % W; ++t) b.mask[static_cast<std::size_t>(i * W + t)] = 0.0f;
  }
  b.done[3] = 1.0f;
  return b;
}
// every tensor and value of a saved agent with its key path, in the archive's order (the bytes
// also hold TorchScript type names that count up per process, and the optimiser state's keys are
// tensor addresses, so neither bytes nor keys can be compared)
using Saved = std::vector<std::pair<std::string, c10::IValue>>;
void flatten(torch::serialize::InputArchive& ar, const std::string& prefix, Saved& out) {
  for (const auto& key : ar.keys()) {
    torch::Tensor t;
    torch::serialize::InputArchive sub;
    c10::IValue v;
    if (ar.try_read(key, t)) {
      out.emplace_back(prefix + key, t);
    } else if (ar.try_read(key, sub)) {
      flatten(sub, prefix + key + "/", out);
    } else if (ar.try_read(key, v)) {
      out.emplace_back(prefix + key, v);
    }
  }
}
// ... with each optimiser state key "<opt>/state/<address>/..." renamed to "<opt>/state/p<i>/..."
// by the parameter's position i in its group ("<opt>/param_groups/.../params/<i>" holds the
// address), sorted by key
std::map<std::string, c10::IValue> saved_state(const algos::Algorithm& a) {
  std::stringstream ss;
  a.save(ss);
  torch::serialize::InputArchive ar;
  ar.load_from(ss);
  Saved flat;
  flatten(ar, "", flat);
  std::map<std::string, std::string> position;  // "<opt>/<address>" -> "p<i>"
  for (const auto& [key, v] : flat) {
    const auto at = key.find("/params/");
    if (at != std::string::npos && v.isString()) {
      position[key.substr(0, key.find('/')) + "/" + v.toStringRef()] = "p" + key.substr(at + 8);
    }
  }
  std::map<std::string, c10::IValue> out;
  for (const auto& [key, v] : flat) {
    if (key.find("/params/") != std::string::npos) continue;
    const auto at = key.find("/state/");
    if (at == std::string::npos) {
      out[key] = v;
      continue;
    }
    const auto opt = key.substr(0, at), rest = key.substr(at + 7);
    const auto slash = rest.find('/');
    const auto it = position.find(opt + "/" + rest.substr(0, slash));
    REQUIRE(it != position.end());
    out[opt + "/state/" + it->second + rest.substr(slash)] = v;
  }
  return out;
}
}  // namespace

// the threads of this process (Linux)
std::size_t thread_count() {
  const std::filesystem::directory_iterator tasks("/proc/self/task");
  return static_cast<std::size_t>(std::distance(begin(tasks), end(tasks)));
}

TEST_CASE("critic_threads 2 gives the same updates, bit for bit, as one thread", "[unit][algos][td3]") {
  struct Case {
    std::string algo;
    std::vector<std::string> sets;
    int torch_threads = 1;
  };
  const std::vector<Case> cases = {{"td3", {}},
                                   {"fw_td3", {}},
                                   {"cae_td3", {}},
                                   {"cae_td3", {"algo.cae.variant=1"}},
                                   {"cae_td3", {"algo.cae.variant=2"}},
                                   {"cae_td3", {"algo.cae.variant=3"}},
                                   {"cae_td3_fo", {}},
                                   {"cae_td3", {}, 2},  // two intra-op threads on each thread
                                   {"td3", {}, 2}};
  const int threads_before = at::get_num_threads();
  for (const auto& c : cases) {
    at::set_num_threads(c.torch_threads);
    std::vector<std::string> sets = {"algo.name=" + c.algo, "env.id=Hopper-v4",    "env.obs=position",
                                     "train.batch_size=16", "algo.cae.channels=8", "algo.cae.heads=2",
                                     "algo.hidden=[32, 32]"};
    sets.insert(sets.end(), c.sets.begin(), c.sets.end());
    INFO(c.algo << (c.sets.empty() ? "" : " " + c.sets[0]) << ", torch threads " << c.torch_threads);
    const auto one = config::parse_run_config_string("", "t", sets);
    sets.push_back("train.critic_threads=2");
    const auto two = config::parse_run_config_string("", "t", sets);
    auto a = algos::make_algorithm(one, {5, 3});
    auto b = algos::make_algorithm(two, {5, 3});
    const auto batch = random_batch(a->history() + 1, 6);
    for (int i = 0; i < 6; ++i) {
      const auto sa = a->update(batch);
      const std::size_t before = thread_count();
      const auto sb = b->update(batch);
      // the two-thread path ran: its thread started (with more torch threads, its OpenMP team too)
      if (i == 0) CHECK(thread_count() > before);
      CHECK(sa.critic_loss == sb.critic_loss);
      CHECK(sa.q_mean == sb.q_mean);
      CHECK(sa.actor_updated == sb.actor_updated);
      if (sa.actor_updated) CHECK(sa.actor_loss == sb.actor_loss);
    }
    // every parameter, target, optimiser moment and RNG state: the checkpoints are the same bytes
    const auto ma = saved_state(*a), mb = saved_state(*b);
    REQUIRE(ma.size() == mb.size());
    CHECK(ma.size() > 20);
    std::size_t differ = 0;
    for (const auto& [key, va] : ma) {
      const auto it = mb.find(key);
      REQUIRE(it != mb.end());
      const auto& vb = it->second;
      const bool same = va.isTensor() ? vb.isTensor() && va.toTensor().sizes() == vb.toTensor().sizes() &&
                                            va.toTensor().equal(vb.toTensor())
                                      : va == vb;
      if (!same) {
        ++differ;
        UNSCOPED_INFO("differs: " << key);
      }
    }
    CHECK(differ == 0);
  }
  at::set_num_threads(threads_before);
}

TEST_CASE("critic_threads 2 is refused for critics that share parts", "[unit][algos][td3][config]") {
  for (const std::string algo : {"lstm_td3", "rmf"}) {
    INFO(algo);
    try {
      config::parse_run_config_string("train:\n  critic_threads: 2\n", "t.yaml", {"algo.name=" + algo});
      FAIL("accepted");
    } catch (const Error& e) {
      const std::string msg = e.what();
      CHECK_THAT(
          msg, Catch::Matchers::Contains("t.yaml:2:19: train.critic_threads: 2 needs two critics that share nothing"));
    }
  }
  // the descriptors' trait (config::AlgoTraits::independent_critics) against the networks'
  // own answer (TwinCriticBase::independent(), checked by the TD3 core when it is built): past
  // the config check, a TD3-core agent with critics that share parts refuses two threads
  CHECK_FALSE(config::algorithm("rmf").td3_core);
  for (const auto& algo : config::algo_ids()) {
    if (!config::algorithm(algo).td3_core) continue;  // its own update (rmf); refused by the config layer (above)
    INFO(algo);
    auto cfg = config::parse_run_config_string("", "t", {"algo.name=" + algo, "env.id=Hopper-v4", "env.obs=position"});
    cfg.train.critic_threads = 2;
    if (config::algorithm(algo).independent_critics) {
      CHECK_NOTHROW(algos::make_algorithm(cfg, {5, 3}));
    } else {
      CHECK_THROWS_WITH(algos::make_algorithm(cfg, {5, 3}), Catch::Matchers::Contains("share parts"));
    }
  }
  // and only 1 or 2
  CHECK_THROWS_WITH(config::parse_run_config_string("", "t", {"train.critic_threads=3"}),
                    Catch::Matchers::Contains("train.critic_threads: expected an integer in [1, 2], got 3"));
}

TEST_CASE("a positive pre-activation weight with an actor that does not squash through ActorBase is an error",
          "[unit][algos][td3]") {
  // the actions from at::tanh directly: nothing is recorded, so the penalty would be missing
  struct Unsquashed : LinearActor {
    torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor&, const torch::Tensor&) override {
      return at::tanh(fc->forward(obs.reshape({obs.size(0), -1})));
    }
  };
  for (const bool squashes : {true, false}) {
    CAPTURE(squashes);
    algos::Td3Options o;
    o.policy_pre_activation_weight = 0.01;
    auto agent = algos::make_td3_agent(
        "test", 1, {1, 1},
        [&]() -> std::shared_ptr<nets::ActorBase> {
          if (squashes) return std::make_shared<LinearActor>();
          return std::make_shared<Unsquashed>();
        },
        [] { return std::make_shared<LinearCritic>(); }, o, 1);
    const auto b = hand_batch();
    REQUIRE_NOTHROW(agent->update(b));  // critic only (policy delay 2)
    if (squashes) {
      CHECK(agent->update(b).actor_updated);
    } else {
      CHECK_THROWS_WITH(agent->update(b), Catch::Matchers::Contains("recorded no tanh pre-activations"));
    }
  }
}
