#include "nets/mlp.h"

#include <string>

#include <ATen/ExpandUtils.h>
#include <ATen/ops/addmm.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/mm.h>
#include <ATen/ops/relu.h>
#include <ATen/ops/square.h>
#include <ATen/ops/sum.h>
#include <ATen/ops/tanh.h>
#include <ATen/ops/threshold_backward.h>
#include <torch/autograd.h>

#include "nets/policy.h"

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

torch::Tensor MlpImpl::forward(torch::Tensor x) { return forward_mlps(x, {this}).front(); }

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// one member's chain through its modules (at::linear: addmm(b, x, W^T) on a 2-D input)
torch::Tensor chain(torch::Tensor h, std::vector<torch::nn::Linear> layers) {
  for (std::size_t k = 0; k + 1 < layers.size(); ++k) h = at::relu(layers[k]->forward(h));
  return layers.back()->forward(h);
}

// inputs: x, then per member per layer (weight [out, in], bias [out]); outputs: one per member
struct MlpChains : torch::autograd::Function<MlpChains> {
  // params as a TensorList: autograd counts each of its tensors as an input (a std::vector is
  // taken for a non-tensor argument)
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& x, at::TensorList params,
                               std::int64_t members) {
    const auto layers = params.size() / (2 * static_cast<std::size_t>(members));
    variable_list outs, saved{x};
    saved.insert(saved.end(), params.begin(), params.end());
    for (std::int64_t m = 0; m < members; ++m) {
      const std::size_t first = 2 * layers * static_cast<std::size_t>(m);
      torch::Tensor h = x;
      for (std::size_t k = 0; k < layers; ++k) {
        h = at::addmm(params[first + 2 * k + 1], h, params[first + 2 * k].t());
        if (k + 1 < layers) {
          h = at::relu(h);
          saved.push_back(h);  // input of layer k + 1, and the mask of ReLU k
        }
      }
      outs.push_back(h);
    }
    ctx->save_for_backward(saved);
    ctx->saved_data["members"] = members;
    ctx->saved_data["layers"] = static_cast<std::int64_t>(layers);
    return outs;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto members = static_cast<std::size_t>(ctx->saved_data["members"].toInt());
    const auto layers = static_cast<std::size_t>(ctx->saved_data["layers"].toInt());
    // saved: x, params (2 * layers * members), then (layers - 1) activations per member
    const auto& x = saved[0];
    const std::size_t P = 2 * layers * members;
    variable_list out(1 + P + 1);
    torch::Tensor grad_x;
    for (std::size_t m = 0; m < members; ++m) {
      const std::size_t first = 2 * layers * m;
      const auto act = [&](std::size_t k) -> const torch::Tensor& {  // input of layer k (k >= 1)
        return saved[1 + P + (layers - 1) * m + (k - 1)];
      };
      torch::Tensor g = grads[m];  // [B, out] of the last layer
      for (std::size_t k = layers; k-- > 0;) {
        const auto& w = saved[1 + first + 2 * k];
        const auto& b = saved[1 + first + 2 * k + 1];
        const auto& h_in = k == 0 ? x : act(k);
        if (ctx->needs_input_grad(1 + first + 2 * k)) out[1 + first + 2 * k] = g.t().mm(h_in);
        if (ctx->needs_input_grad(1 + first + 2 * k + 1)) out[1 + first + 2 * k + 1] = at::sum_to(g, b.sizes());
        if (k > 0) {
          g = at::threshold_backward(g.mm(w), act(k), 0);
        } else if (ctx->needs_input_grad(0)) {
          auto gx = g.mm(w);
          grad_x = grad_x.defined() ? grad_x + gx : gx;
        }
      }
    }
    out[0] = grad_x;
    return out;
  }
};

}  // namespace

std::vector<torch::Tensor> forward_mlps(const torch::Tensor& x, const std::vector<MlpImpl*>& members) {
  TORCH_CHECK(!members.empty(), "forward_mlps: no MLP");
  const std::size_t layers = members.front()->layers().size();
  variable_list params;
  bool grad = false;
  for (auto* m : members) {
    TORCH_CHECK(m->layers().size() == layers, "forward_mlps: MLPs of different depths");
    for (const auto& l : m->layers()) {
      params.push_back(l->weight);
      params.push_back(l->bias);
      grad = grad || l->weight.requires_grad() || l->bias.requires_grad();
    }
  }
  grad = torch::autograd::GradMode::is_enabled() && (grad || x.requires_grad());
  if (!grad || x.dim() != 2) {
    std::vector<torch::Tensor> outs;
    for (auto* m : members) outs.push_back(chain(x, m->layers()));
    return outs;
  }
  return MlpChains::apply(x, at::TensorList(params), static_cast<std::int64_t>(members.size()));
}

namespace {
// y = tanh(u) with the backward dy (1 - y^2) in three rounded steps (LibTorch's fused
// tanh_backward rounds differently): the arithmetic cae_td3's runs have always had with the penalty
struct StepwiseTanh : torch::autograd::Function<StepwiseTanh> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& u) {
    auto y = at::tanh(u);
    ctx->save_for_backward({y});
    return y;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const auto y = ctx->get_saved_variables()[0];
    return {grad[0] * (1.0 - y * y)};
  }
};
}  // namespace

torch::Tensor ActorBase::squash(const torch::Tensor& u) {
  if (pre_activation_weight_ == 0.0) return at::tanh(u);
  TORCH_CHECK(u.dim() == 2, "ActorBase::squash: pre-activations [B, K] expected, got ", u.sizes());
  if (recording_ && at::GradMode::is_enabled() && u.requires_grad()) recorded_.push_back(u);
  return StepwiseTanh::apply(u);
}

torch::Tensor ActorBase::take_pre_activation_penalty() {
  torch::Tensor penalty;
  for (const auto& u : recorded_) {
    // w * mean_b sum_k u_bk^2, as sum_bk u_bk^2 * (w / B): its gradient 2 u (w / B) rounds once
    const auto term = (at::square(u) * (pre_activation_weight_ / static_cast<double>(u.size(0)))).sum();
    penalty = penalty.defined() ? penalty + term : term;
  }
  recorded_.clear();
  return penalty;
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
  polyak_buffers(target, online, tau);
}

void polyak_buffers(torch::nn::Module& target, const torch::nn::Module& online, double tau) {
  torch::NoGradGuard no_grad;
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
