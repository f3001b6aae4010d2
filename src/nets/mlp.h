// A multi-layer perceptron: Linear + ReLU hidden layers, a linear output layer.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

namespace caerl::nets {

struct MlpOptions {
  std::int64_t in = 0;
  std::vector<std::int64_t> hidden = {256, 256};
  std::int64_t out = 1;
};

class MlpImpl : public torch::nn::Module {
 public:
  explicit MlpImpl(const MlpOptions& o);
  // [B, in] -> [B, out]
  torch::Tensor forward(torch::Tensor x);
  const std::vector<torch::nn::Linear>& layers() const { return layers_; }

 private:
  std::vector<torch::nn::Linear> layers_;
};
TORCH_MODULE(Mlp);

// MLPs of the same depth applied to one input x [B, in] -> one [B, out] each, as one autograd
// node: the forward and backward run the ATen ops autograd runs for the Linear + ReLU chains
// (addmm; relu; threshold_backward, mm for the weight and input gradients, sum_to for the bias),
// so values and gradients are bit-identical to mlp->forward(x) per member, for a fraction of the
// autograd bookkeeping (one node instead of two per layer and member). Without grad mode, or
// when nothing needs a gradient, the plain chain runs.
std::vector<torch::Tensor> forward_mlps(const torch::Tensor& x, const std::vector<MlpImpl*>& members);

// target <- tau * online + (1 - tau) * target over parameters and buffers (tau = 1: hard copy)
void polyak(torch::nn::Module& target, const torch::nn::Module& online, double tau);
// the same over the buffers alone (integer buffers are copied)
void polyak_buffers(torch::nn::Module& target, const torch::nn::Module& online, double tau);
std::int64_t count_params(const torch::nn::Module& m);

}  // namespace caerl::nets
