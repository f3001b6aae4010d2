#include "nets/flat.h"

#include <ATen/ops/cat.h>

namespace caerl::nets {

namespace {
// [B, W, D] -> [B, K * D]: the last K positions of the window
torch::Tensor last_k_flat(const torch::Tensor& obs, std::int64_t k) {
  const auto w = obs.size(1);
  return obs.slice(1, w - k, w).reshape({obs.size(0), -1});
}
}  // namespace

FlatActor::FlatActor(const FlatOptions& o) : o_(o) {
  mlp_ = register_module("mlp", Mlp(MlpOptions{o.obs_dim * o.window, o.hidden, o.act_dim}));
}

torch::Tensor FlatActor::forward(const torch::Tensor& obs, const torch::Tensor& /*past_act*/,
                                 const torch::Tensor& /*mask*/) {
  // obs [B, W, D] -> [B, K * D] -> [B, A]
  return squash(mlp_->forward(last_k_flat(obs, o_.window)));
}

FlatTwinCritic::FlatTwinCritic(const FlatOptions& o) : o_(o) {
  const MlpOptions m{o.obs_dim * o.window + o.act_dim, o.hidden, 1};
  q1_ = register_module("q1", Mlp(m));
  q2_ = register_module("q2", Mlp(m));
}

torch::Tensor FlatTwinCritic::input(const torch::Tensor& obs, const torch::Tensor& act) const {
  // [B, K * D] ++ a_t [B, A]
  return at::cat({last_k_flat(obs, o_.window), act.select(1, act.size(1) - 1)}, 1);
}

std::pair<torch::Tensor, torch::Tensor> FlatTwinCritic::forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                                const torch::Tensor& /*mask*/) {
  const auto q = forward_mlps(input(obs, act), {q1_.get(), q2_.get()});  // one autograd node for both
  return {q[0], q[1]};
}

torch::Tensor FlatTwinCritic::q1(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& /*mask*/) {
  return q1_->forward(input(obs, act));
}

torch::Tensor FlatTwinCritic::q(int i, const torch::Tensor& obs, const torch::Tensor& act,
                                const torch::Tensor& /*mask*/) {
  TORCH_CHECK(i == 0 || i == 1, "twin critic: no Q", i + 1);
  return (i == 0 ? q1_ : q2_)->forward(input(obs, act));
}

std::int64_t FlatTwinCritic::single_critic_params() const { return count_params(*q1_); }

}  // namespace caerl::nets
