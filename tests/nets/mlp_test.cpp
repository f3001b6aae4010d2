// The MLP as one autograd node: values and gradients bit-identical to the stock Linear + ReLU chain.
#include "nets/mlp.h"

#include <vector>

#include <ATen/ops/randn.h>
#include <ATen/ops/relu.h>
#include <catch2/catch.hpp>
#include <torch/autograd.h>

using namespace caerl;

namespace {
// the stock composition: torch::nn::Linear + at::relu per layer, through autograd's own nodes
torch::Tensor stock(nets::MlpImpl& m, torch::Tensor x) {
  auto layers = m.layers();
  for (std::size_t k = 0; k + 1 < layers.size(); ++k) x = at::relu(layers[k]->forward(x));
  return layers.back()->forward(x);
}

std::vector<torch::Tensor> grads_of(nets::MlpImpl& m) {
  std::vector<torch::Tensor> g;
  for (auto& p : m.parameters()) {
    g.push_back(p.grad().defined() ? p.grad().clone() : torch::Tensor());
    p.mutable_grad() = torch::Tensor();
  }
  return g;
}

bool same(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].defined() != b[i].defined()) return false;
    if (a[i].defined() && !a[i].equal(b[i])) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("forward_mlps: values and gradients bit-identical to the stock Linear + ReLU chains", "[unit][nets][mlp]") {
  torch::manual_seed(3);
  // odd sizes (vector-loop tails), one and three hidden layers, no hidden layer
  for (const std::vector<std::int64_t>& hidden :
       {std::vector<std::int64_t>{37, 19}, {64}, std::vector<std::int64_t>{}, {16, 16, 16}}) {
    CAPTURE(hidden.size());
    nets::Mlp a(nets::MlpOptions{13, hidden, 3}), b(nets::MlpOptions{13, hidden, 3});
    const auto x = at::randn({29, 13}).requires_grad_(true);
    const auto w = at::randn({29, 3});  // weights the outputs into a loss

    const auto fused = nets::forward_mlps(x, {a.get(), b.get()});
    REQUIRE(fused.size() == 2);
    ((fused[0] * w).sum() + (fused[1] * w).pow(2).sum()).backward();
    const auto gx_fused = x.grad().clone();
    x.mutable_grad() = torch::Tensor();
    const auto ga_fused = grads_of(*a), gb_fused = grads_of(*b);

    const auto qa = stock(*a, x), qb = stock(*b, x);
    CHECK(fused[0].equal(qa));
    CHECK(fused[1].equal(qb));
    ((qa * w).sum() + (qb * w).pow(2).sum()).backward();
    CHECK(x.grad().equal(gx_fused));
    x.mutable_grad() = torch::Tensor();
    CHECK(same(grads_of(*a), ga_fused));
    CHECK(same(grads_of(*b), gb_fused));

    // gradients for some inputs only (the actor loss asks for the actor's): the same values
    const auto one = a->forward(x);
    const auto gx = torch::autograd::grad({(one * w).sum()}, {x})[0];
    const auto ref = torch::autograd::grad({(stock(*a, x) * w).sum()}, {x})[0];
    CHECK(gx.equal(ref));
    for (auto& p : a->parameters()) CHECK_FALSE(p.grad().defined());

    // without grad mode: the plain chain, no graph
    torch::NoGradGuard no_grad;
    const auto plain = nets::forward_mlps(x, {a.get()});
    CHECK_FALSE(plain[0].requires_grad());
    CHECK(plain[0].equal(qa.detach()));
  }
}
