// `caerl bench env`: our env step against the raw mj_step calls it makes, same model, same
// trajectory, same run.
#pragma once

#include <cstdint>
#include <string>

namespace caerl::bench {

struct EnvBenchResult {
  std::string id;
  long steps = 0;                    // env steps per timed round
  int frame_skip = 0;                // 0 for pure C++ envs (no raw comparison)
  double env_steps_per_s = 0.0;      // Env::step, full observation
  double agent_steps_per_s = 0.0;    // AgentEnv::step ([-1, 1] actions, position-only obs)
  double raw_env_steps_per_s = 0.0;  // frame_skip raw mj_step calls per "step", same trajectory
  double mj_steps_per_s = 0.0;       // raw mj_step calls per second
  double overhead = 0.0;             // env time / raw time (1.0 = free)
  int episodes = 0;
};

// rounds: timed rounds per side, interleaved; the fastest round of each side is reported
EnvBenchResult bench_env(const std::string& id, long steps, int rounds, std::uint64_t seed);

}  // namespace caerl::bench
