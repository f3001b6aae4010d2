// `caerl bench update`: updates/s of an algorithm on real replay data, the cost of sampling the
// batch, and (when a Python reference exists) the same update in Python in the same invocation.
#pragma once

#include <string>
#include <vector>

namespace caerl::bench {

struct UpdateBenchOptions {
  std::string algo = "td3";
  std::string env = "Hopper-v4";
  std::string obs = "full";
  int batch = 0;       // 0: the algorithm's default
  int updates = 200;   // per round
  int rounds = 5;
  std::string python;  // interpreter for the reference ("" = skip)
  std::string script_dir;  // scripts/bench
  std::vector<std::string> sets;  // config overrides (--set)
};

struct UpdateBenchResult {
  double updates_per_s = 0.0;        // sample + update, median over rounds
  double update_only_per_s = 0.0;    // update alone
  double sample_us = 0.0;            // one batch
  double python_updates_per_s = 0.0; // 0 when not run
  std::string python_line;
  int batch = 0, obs_dim = 0, act_dim = 0, history = 0;
  std::vector<double> warmup_losses;  // critic losses of the 20 seeded warm-up updates

};

UpdateBenchResult bench_update(const UpdateBenchOptions& o);

}  // namespace caerl::bench
