// `caerl bench modules`: the hand-written attention, LSTM and GRU against the LibTorch 1.13
// modules they replace (torch::nn::MultiheadAttention, LSTM, GRU), forward + backward at the
// shapes the algorithms run them at, with the same weights and inputs, side by side in one process.
#pragma once

#include <string>
#include <vector>

namespace caerl::bench {

struct ModuleBenchRow {
  std::string module;                    // what is compared, e.g. "attention (CAE-TD3 observation encoder)"
  std::string shape;                     // the sizes it ran at
  double stock_ms = 0.0, ours_ms = 0.0;  // median forward + backward time
  double out_diff = 0.0;                 // largest |difference| of the outputs
  double grad_diff = 0.0;                // ... of the input gradients
};

// `reps` forward + backward passes per timed round, `rounds` rounds alternating stock and ours
std::vector<ModuleBenchRow> bench_modules(int reps, int rounds);

}  // namespace caerl::bench
