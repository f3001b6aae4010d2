#include "bench/module_bench.h"

#include <chrono>
#include <functional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <ATen/ops/ones.h>
#include <ATen/ops/randn.h>
#include <torch/autograd.h>

#include "bench/median.h"
#include "nets/cae.h"
#include "nets/lstm_td3.h"
#include "nets/rmf.h"
#include "nets/stock_twins.h"

namespace caerl::bench {

namespace {

using Clock = std::chrono::steady_clock;

double max_abs(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

// one side of a comparison: a forward pass from x (a leaf that requires grad) to the output
using Forward = std::function<torch::Tensor(const torch::Tensor& x)>;

// forward + backward of sum(w * f(x)) (every parameter's gradient too); -> output, input gradient
std::pair<torch::Tensor, torch::Tensor> pass(const Forward& f, const torch::Tensor& x0, const torch::Tensor& w) {
  auto x = x0.detach().clone().set_requires_grad(true);
  const auto y = f(x);
  (y * w).sum().backward();
  return {y.detach(), x.grad()};
}

ModuleBenchRow compare(std::string module, std::string shape, const Forward& stock, const Forward& ours,
                       const torch::Tensor& x, const torch::Tensor& w, int reps, int rounds) {
  ModuleBenchRow row{std::move(module), std::move(shape)};
  const auto [ys, gs] = pass(stock, x, w);
  const auto [yo, go] = pass(ours, x, w);
  row.out_diff = max_abs(ys, yo);
  row.grad_diff = max_abs(gs, go);
  std::vector<double> t_stock, t_ours;
  const auto timed = [&](const Forward& f) {
    const auto t0 = Clock::now();
    for (int i = 0; i < reps; ++i) pass(f, x, w);
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / reps;
  };
  for (int r = 0; r < rounds; ++r) {  // alternating, so a change of machine load hits both
    t_stock.push_back(timed(stock));
    t_ours.push_back(timed(ours));
  }
  row.stock_ms = median(t_stock);
  row.ours_ms = median(t_ours);
  return row;
}

// CAE-TD3's attention: B windows of L grid tokens of C channels, H heads, no padded step
ModuleBenchRow attention(const char* which, std::int64_t B, std::int64_t L, std::int64_t C, std::int64_t H, int reps,
                         int rounds) {
  nets::SelfAttention ours(C, H);
  auto stock = nets::stock_attention(ours, C, H);
  const auto x = at::randn({B, L, C});
  const auto w = at::randn({B, L, C});
  return compare(
      std::string("attention (CAE-TD3 ") + which + ")",
      "B " + std::to_string(B) + ", " + std::to_string(L) + " tokens, C " + std::to_string(C) + ", " +
          std::to_string(H) + " heads",
      [&](const torch::Tensor& xb) {
        const auto xs = xb.transpose(0, 1);  // LibTorch 1.13's module is sequence-first
        return std::get<0>(stock->forward(xs, xs, xs, {}, false)).transpose(0, 1);
      },
      [&](const torch::Tensor& xb) { return ours->forward(xb, torch::Tensor()); }, x, w, reps, rounds);
}

// LSTM-TD3's history LSTM: B histories of T steps, the last step's h
ModuleBenchRow lstm(std::int64_t B, std::int64_t T, std::int64_t I, std::int64_t Hd, int reps, int rounds) {
  nets::FastLstm ours(nets::FastLstmOptions{I, Hd, 1, 1});
  auto stock = nets::stock_lstm(ours, 0);
  const auto x = at::randn({T, B, I});
  const auto w = at::randn({B, Hd});
  const auto mask = at::ones({B, T});
  return compare(
      "LSTM (LSTM-TD3 history)",
      "B " + std::to_string(B) + ", " + std::to_string(T) + " steps, in " + std::to_string(I) + ", hidden " +
          std::to_string(Hd),
      [&](const torch::Tensor& xb) { return std::get<0>(stock->forward(xb))[T - 1]; },
      [&](const torch::Tensor& xb) { return ours->forward(xb, mask)[0]; }, x, w, reps, rounds);
}

// RMF's GRU: B subsequences of L steps, every step's h
ModuleBenchRow gru(std::int64_t B, std::int64_t L, std::int64_t I, std::int64_t Hd, int reps, int rounds) {
  nets::FastRnn ours(nets::FastRnnOptions{nets::RnnCell::kGru, I, Hd});
  auto stock = nets::stock_rnn<torch::nn::GRU>(ours);
  const auto x = at::randn({L, B, I});
  const auto w = at::randn({L, B, Hd});
  return compare(
      "GRU (RMF, actor or critic)",
      "B " + std::to_string(B) + ", " + std::to_string(L) + " steps, in " + std::to_string(I) + ", hidden " +
          std::to_string(Hd),
      [&](const torch::Tensor& xb) { return std::get<0>(stock->forward(xb)); },
      [&](const torch::Tensor& xb) { return ours->forward(xb); }, x, w, reps, rounds);
}

}  // namespace

std::vector<ModuleBenchRow> bench_modules(int reps, int rounds) {
  torch::manual_seed(0);
  // the default sizes: Hopper-v4 position-only (5 observation, 3 action components), history
  // N = 3 (4 steps), C = 32 in 4 heads, batch 256; LSTM-TD3: pre-LSTM 128, LSTM 128, history 5,
  // batch 100; RMF: embeddings 32 + 16 + 16 into a GRU of 128, 64 subsequences of 64 steps
  return {attention("observation encoder", 256, 4 * 5, 32, 4, reps, rounds),
          attention("action encoder", 256, 4 * 3, 32, 4, reps, rounds), lstm(100, 5, 128, 128, reps, rounds),
          gru(64, 64, 64, 128, reps, rounds)};
}

}  // namespace caerl::bench
