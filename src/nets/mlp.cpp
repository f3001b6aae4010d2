#include "nets/mlp.h"

#include "nets/policy.h"

#include <ATen/ops/cat.h>
#include <ATen/ops/relu.h>
#include <torch/autograd.h>

#include <string>

namespace caerl::nets {

MlpImpl::MlpImpl(const MlpOptions& o) {
  std::int64_t in = o.in;
  std::size_t k = 0;
  for (std::int64_t h : o.hidden) {
    layers_.push_back(register_module("fc" + std::to_string(k++), torch::nn::Linear(in, h)));
    in = h;
  }
  layers_.push_back(register_module("fc" + std::to_string(k), torch::nn::Linear(in, o.out)));
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t i = 0; i + 1 < layers_.size(); ++i) x = at::relu(layers_[i]->forward(x));
  return layers_.back()->forward(x);
}

torch::Tensor ActorBase::policy_window(const torch::Tensor& obs, const torch::Tensor& past_act,
                                      const torch::Tensor& mask, const torch::Tensor& last_noise) {
  torch::Tensor a = forward(obs, past_act, mask);  // [B, A]
  if (last_noise.defined()) a = (a + last_noise).clamp(-1.0, 1.0);
  return at::cat({past_act, a.unsqueeze(1)}, 1);  // [B, W, A]
}

torch::Tensor TwinCriticBase::q(int i, const torch::Tensor& /*obs*/, const torch::Tensor& /*act*/,
                                const torch::Tensor& /*mask*/) {
  TORCH_CHECK(false, "this twin critic's members share parts: Q", i + 1, " cannot be evaluated alone");
}

void polyak(torch::nn::Module& target, const torch::nn::Module& online, double tau) {
  torch::NoGradGuard no_grad;
  auto tp = target.parameters();
  const auto op = online.parameters();
  TORCH_CHECK(tp.size() == op.size(), "polyak: parameter lists differ");
  for (std::size_t i = 0; i < tp.size(); ++i) {
    if (tau >= 1.0) {
      tp[i].copy_(op[i]);
    } else {
      tp[i].mul_(1.0 - tau).add_(op[i], tau);
    }
  }
  auto tb = target.buffers();
  const auto ob = online.buffers();
  TORCH_CHECK(tb.size() == ob.size(), "polyak: buffer lists differ");
  for (std::size_t i = 0; i < tb.size(); ++i) {
    if (tau >= 1.0 || !tb[i].is_floating_point()) {
      tb[i].copy_(ob[i]);
    } else {
      tb[i].mul_(1.0 - tau).add_(ob[i], tau);
    }
  }
}

std::int64_t count_params(const torch::nn::Module& m) {
  std::int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

}  // namespace caerl::nets
