// `caerl bench buffer`: resident memory of a full replay buffer and the cost of sampling windows.
#pragma once

#include <cstdint>
#include <vector>

namespace caerl::bench {

struct BufferBenchResult {
  std::int64_t steps = 0;
  int obs_dim = 0, act_dim = 0;
  double allocated_mb = 0.0;   // what the buffer allocates
  double rss_before_mb = 0.0;  // VmRSS before allocation
  double rss_after_mb = 0.0;   // VmRSS after filling every slot
  struct Sample {
    int history = 0;
    double us_per_batch = 0.0;
  };
  std::vector<Sample> samples;  // batch 256
};

BufferBenchResult bench_buffer(std::int64_t steps, int obs_dim, int act_dim, const std::vector<int>& histories,
                               int batch);

// this process's resident set size in MB (10^6 bytes; VmRSS)
double resident_mb();

}  // namespace caerl::bench
