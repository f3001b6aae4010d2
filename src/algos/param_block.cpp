#include "algos/param_block.h"

#include <cmath>
#include <string>

#include <ATen/ops/empty.h>
#include <ATen/ops/zeros.h>
#include <c10/util/string_utils.h>
#include <torch/utils.h>

#include "core/error.h"
#include "nets/mlp.h"

namespace caerl::algos {

namespace {
std::string key_of(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }
}  // namespace

ParamBlock::ParamBlock(torch::nn::Module& m, bool with_grad) : module_(&m), params_(m.parameters()) {
  std::int64_t n = 0;
  for (const auto& p : params_) {
    CAERL_CHECK(p.scalar_type() == at::kFloat && p.is_contiguous(), "ParamBlock: float32 contiguous parameters only");
    offsets_.push_back(n);
    n += p.numel();
  }
  data_ = at::empty({n}, at::kFloat);
  adopt();
  if (!with_grad) return;
  grad_ = at::zeros({n}, at::kFloat);
  for (std::size_t i = 0; i < params_.size(); ++i) {
    auto& p = params_[i];
    p.mutable_grad() = grad_.narrow(0, offsets_[i], p.numel()).view(p.sizes());
  }
}

void ParamBlock::adopt() {
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < params_.size(); ++i) {
    auto& p = params_[i];
    auto view = data_.narrow(0, offsets_[i], p.numel()).view(p.sizes());
    if (p.data_ptr() == view.data_ptr() && p.sizes() == view.sizes()) continue;
    view.copy_(p);
    p.set_data(view);
  }
}

BlockAdam::BlockAdam(ParamBlock& block, double lr)
    : block_(&block),
      opt_(std::make_unique<torch::optim::Adam>(block.params(), torch::optim::AdamOptions(lr))),
      exp_avg_(at::zeros_like(block.data())),
      exp_avg_sq_(at::zeros_like(block.data())) {
  const auto& o = static_cast<const torch::optim::AdamOptions&>(opt_->param_groups().at(0).options());
  CAERL_CHECK(o.weight_decay() == 0.0 && !o.amsgrad(), "BlockAdam: no weight decay, no AMSGrad");
  adopt();
}

void BlockAdam::adopt() {
  torch::NoGradGuard no_grad;
  auto& states = opt_->state();
  const auto& params = block_->params();
  bool first = true;
  std::int64_t offset = 0;
  for (const auto& p : params) {
    auto m = exp_avg_.narrow(0, offset, p.numel()).view(p.sizes());
    auto v = exp_avg_sq_.narrow(0, offset, p.numel()).view(p.sizes());
    offset += p.numel();
    auto it = states.find(key_of(p));
    if (it == states.end()) {  // no state yet: a fresh optimiser (torch creates it at the first step)
      auto s = std::make_unique<torch::optim::AdamParamState>();
      s->step(step_);
      m.zero_();
      v.zero_();
      s->exp_avg(m);
      s->exp_avg_sq(v);
      states[key_of(p)] = std::move(s);
      continue;
    }
    auto& s = static_cast<torch::optim::AdamParamState&>(*it->second);
    if (first) step_ = s.step();
    first = false;
    CAERL_CHECK(s.step() == step_, "optimiser state: parameters at different step counts (", s.step(), " and ", step_,
                ")");
    if (s.exp_avg().data_ptr() != m.data_ptr()) {
      m.copy_(s.exp_avg());
      v.copy_(s.exp_avg_sq());
      s.exp_avg(m);
      s.exp_avg_sq(v);
    }
  }
  states_.clear();
  for (const auto& p : params) {  // states created above take the step count of the loaded ones
    states_.push_back(static_cast<torch::optim::AdamParamState*>(states.at(key_of(p)).get()));
    states_.back()->step(step_);
  }
}

void BlockAdam::step() {
  // torch::optim::Adam::step, over the block
  torch::NoGradGuard no_grad;
  const auto& o = static_cast<const torch::optim::AdamOptions&>(opt_->param_groups().at(0).options());
  ++step_;
  for (auto* s : states_) s->step(step_);  // kept for the checkpoint (torch's Adam archive)
  const double beta1 = std::get<0>(o.betas()), beta2 = std::get<1>(o.betas());
  const double bias_correction1 = 1 - std::pow(beta1, step_);
  const double bias_correction2 = 1 - std::pow(beta2, step_);
  const auto& grad = block_->grad();
  exp_avg_.mul_(beta1).add_(grad, 1 - beta1);
  exp_avg_sq_.mul_(beta2).addcmul_(grad, grad, 1 - beta2);
  const auto denom = (exp_avg_sq_.sqrt() / std::sqrt(bias_correction2)).add_(o.eps());
  const double step_size = o.lr() / bias_correction1;
  block_->data().addcdiv_(exp_avg_, denom, -step_size);
}

void polyak(ParamBlock& target, const ParamBlock& online, double tau) {
  torch::NoGradGuard no_grad;
  CAERL_CHECK(target.data().numel() == online.data().numel(), "polyak: parameter blocks differ");
  if (tau >= 1.0) {
    target.data().copy_(online.data());
  } else {
    target.data().mul_(1.0 - tau).add_(online.data(), tau);
  }
  nets::polyak_buffers(target.module(), online.module(), tau);
}

}  // namespace caerl::algos
