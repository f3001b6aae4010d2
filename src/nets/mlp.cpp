#include "nets/mlp.h"

#include "nets/policy.h"

#include <ATen/ops/cat.h>
#include <ATen/ops/relu.h>
#include <ATen/ops/tanh.h>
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

namespace {
// y = tanh(u); du = dy (1 - y^2) + 2 w u / B: the gradient of tanh plus that of w mean_b sum_k u^2
struct PenalisedTanh : torch::autograd::Function<PenalisedTanh> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& u, double w) {
    const auto y = at::tanh(u);
    ctx->save_for_backward({u, y});
    ctx->saved_data["w"] = w;
    return y;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const auto saved = ctx->get_saved_variables();
    const auto& u = saved[0];
    const auto& y = saved[1];
    const double w = ctx->saved_data["w"].toDouble();
    const auto du = grad[0] * (1.0 - y * y) + u * (2.0 * w / static_cast<double>(u.size(0)));
    return {du, torch::Tensor()};
  }
};
}  // namespace

torch::Tensor ActorBase::squash(const torch::Tensor& u) const {
  if (pre_activation_weight_ == 0.0) return at::tanh(u);
  TORCH_CHECK(u.dim() == 2, "ActorBase::squash: pre-activations [B, K] expected, got ", u.sizes());
  return PenalisedTanh::apply(u, pre_activation_weight_);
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
