// Where the twin critics' half of a TD3 update runs: on the calling thread, both critics in one
// call (fused), or on two threads, one critic on each (train.critic_threads: 2). Both compute the
// same numbers bit for bit: the critics share nothing, and each loss term's backward alone gives
// its critic's gradients (tests/algos/td3_core_test.cpp). Internal to src/algos (includes torch).
#pragma once

#include <functional>
#include <memory>

#include "nets/policy.h"

namespace caerl::algos {

// the critic step's inputs: the replayed window (s̄_t, ā_t) and the next one's s̄_{t+1}, the
// critics, and the two pieces the update defines
struct TwinCriticInputs {
  nets::TwinCriticBase& critic;
  nets::TwinCriticBase& critic_target;
  const torch::Tensor& obs;        // [B, W, D]
  const torch::Tensor& act;        // [B, W, A] ā_t
  const torch::Tensor& mask;       // [B, W]
  const torch::Tensor& next_obs;   // [B, W, D]
  const torch::Tensor& next_mask;  // [B, W]
  // ā_{t+1} = [a_{t-N+1..t}, pi'(s̄_{t+1}) + eps], without a graph
  std::function<torch::Tensor()> next_act;
  // y from Q'_1, Q'_2 of (s̄_{t+1}, ā_{t+1}), without a graph
  std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)> target;
};

struct TwinCriticResult {
  torch::Tensor q1;    // Q1(s̄_t, ā_t) [B, 1]
  torch::Tensor loss;  // sum_i mse(Q_i, y), already back-propagated into the critics' gradients
};

class TwinExecutor {
 public:
  virtual ~TwinExecutor() = default;
  // y, both critics' values on the replayed window, the loss sum_i mse(Q_i, y) and its backward
  // (the critics' gradients must be zero before)
  virtual TwinCriticResult critic_step(const TwinCriticInputs& in) = 0;
  // a() and b(), which touch disjoint state: one after the other, or at the same time
  virtual void both(const std::function<void()>& a, const std::function<void()>& b) = 0;
};

// threads 1: the calling thread, both critics in one forward (TwinCriticBase::forward); threads 2:
// a second thread that lives as long as the executor, the critics evaluated one each
// (TwinCriticBase::q, for critics that are independent())
std::unique_ptr<TwinExecutor> make_twin_executor(int threads);

}  // namespace caerl::algos
