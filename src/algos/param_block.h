// A network's parameters as views of one contiguous buffer, and their gradients as views of a
// second one, so that Adam, Polyak averaging and zeroing the gradients are a handful of tensor ops
// over the whole network instead of a handful per parameter tensor (a TD3 critic has 12 tensors,
// a CAE-TD3 critic 60). The arithmetic is the same ATen ops element by element, and an ATen
// elementwise result does not depend on where a vector loop's tail falls, so the results are
// bit-identical to torch::optim::Adam and nets::polyak over the separate tensors (tested).
// Internal to src/algos (includes torch).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <torch/nn/module.h>
#include <torch/optim/adam.h>

namespace caerl::algos {

class ParamBlock {
 public:
  // moves m's parameters into one buffer (values kept); with_grad: each gets a gradient that is
  // a view of a second buffer (zeros), which backward passes accumulate into in place
  ParamBlock(torch::nn::Module& m, bool with_grad);
  ParamBlock(const ParamBlock&) = delete;
  ParamBlock& operator=(const ParamBlock&) = delete;

  // after something replaced the parameters' storage (Module::load sets the loaded tensors in
  // place of the views): copies their values into the buffer and makes them views again
  void adopt();
  void zero_grad() { grad_.zero_(); }

  const torch::Tensor& data() const { return data_; }
  const torch::Tensor& grad() const { return grad_; }
  const std::vector<torch::Tensor>& params() const { return params_; }
  torch::nn::Module& module() const { return *module_; }

 private:
  torch::nn::Module* module_;
  std::vector<torch::Tensor> params_;
  std::vector<std::int64_t> offsets_;  // params_[i] is data_[offsets_[i] .. offsets_[i] + numel)
  torch::Tensor data_, grad_;
};

// torch::optim::Adam's step (LibTorch 1.13: no weight decay, no AMSGrad) over a ParamBlock. The
// state lives in a torch::optim::Adam over the block's parameters whose per-parameter moments are
// views of two buffers, so a checkpoint holds exactly torch's Adam archive (and one written by
// torch's Adam loads).
class BlockAdam {
 public:
  BlockAdam(ParamBlock& block, double lr);
  void zero_grad() { block_->zero_grad(); }
  void step();
  torch::optim::Optimizer& optimizer() { return *opt_; }
  // after opt_ was loaded from an archive: moments back into the buffers; throws caerl::Error
  // when the parameters' step counts differ (an archive of some other optimiser use)
  void adopt();

 private:
  ParamBlock* block_;
  std::unique_ptr<torch::optim::Adam> opt_;
  // opt_'s per-parameter states, in the block's order (owned by opt_; refreshed by adopt())
  std::vector<torch::optim::AdamParamState*> states_;
  torch::Tensor exp_avg_, exp_avg_sq_;
  std::int64_t step_ = 0;
};

// target <- tau * online + (1 - tau) * target over the blocks' parameters, and over the
// modules' buffers as nets::polyak does (tau = 1: hard copy)
void polyak(ParamBlock& target, const ParamBlock& online, double tau);

}  // namespace caerl::algos
