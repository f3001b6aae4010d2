#include "bench/buffer_bench.h"

#include <chrono>
#include <fstream>
#include <string>

#include "buffer/replay_buffer.h"
#include "core/rng.h"

namespace caerl::bench {

double resident_mb() {
  std::ifstream s("/proc/self/status");
  std::string line;
  while (std::getline(s, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) * 1024.0 / 1e6;  // kB -> MB
  }
  return 0.0;
}

BufferBenchResult bench_buffer(std::int64_t steps, int obs_dim, int act_dim, const std::vector<int>& histories,
                               int batch) {
  BufferBenchResult r;
  r.steps = steps;
  r.obs_dim = obs_dim;
  r.act_dim = act_dim;
  r.rss_before_mb = resident_mb();
  buffer::ReplayBuffer buf(obs_dim, act_dim, steps);
  r.allocated_mb = static_cast<double>(buf.bytes()) / 1e6;
  // fill: 1000-step episodes (Ant-like), random values; every slot written (pages touched)
  Rng rng(0);
  std::vector<float> o(static_cast<std::size_t>(obs_dim)), a(static_cast<std::size_t>(act_dim));
  auto rnd = [&](std::vector<float>& v) {
    for (float& x : v) x = static_cast<float>(rng.normal());
  };
  std::int64_t written = 0;
  while (written < buf.slots() + 1000) {
    rnd(o);
    buf.start_episode(o.data());
    for (int t = 0; t < 1000; ++t) {
      rnd(a);
      rnd(o);
      buf.add_step(a.data(), 0.0f, false, t == 999, o.data());
    }
    written += 1001;
  }
  r.rss_after_mb = resident_mb();
  buffer::Batch b;
  for (int h : histories) {
    for (int i = 0; i < 50; ++i) buf.sample(batch, h, buffer::EpisodeStart::kZeroPad, rng, b);
    const int n = 2000;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) buf.sample(batch, h, buffer::EpisodeStart::kZeroPad, rng, b);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.samples.push_back({h, 1e6 * s / n});
  }
  return r;
}

}  // namespace caerl::bench
