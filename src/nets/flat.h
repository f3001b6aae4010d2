// TD3 and FW-TD3 networks: the last K observations flattened into an MLP (K = 1: TD3).
#pragma once

#include <cstdint>
#include <vector>

#include "nets/mlp.h"
#include "nets/policy.h"

namespace caerl::nets {

struct FlatOptions {
  std::int64_t obs_dim = 0;
  std::int64_t act_dim = 0;
  std::int64_t window = 1;  // K observations concatenated, oldest first
  std::vector<std::int64_t> hidden = {256, 256};
};

class FlatActor : public ActorBase {
 public:
  explicit FlatActor(const FlatOptions& o);
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask) override;

 private:
  FlatOptions o_;
  Mlp mlp_{nullptr};
};

class FlatTwinCritic : public TwinCriticBase {
 public:
  explicit FlatTwinCritic(const FlatOptions& o);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                  const torch::Tensor& mask) override;
  torch::Tensor q1(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) override;
  std::int64_t single_critic_params() const override;
  bool independent() const override { return true; }
  torch::Tensor q(int i, const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) override;

 private:
  torch::Tensor input(const torch::Tensor& obs, const torch::Tensor& act) const;
  FlatOptions o_;
  Mlp q1_{nullptr}, q2_{nullptr};
};

}  // namespace caerl::nets
