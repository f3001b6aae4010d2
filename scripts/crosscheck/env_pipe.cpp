// One caerl environment behind a binary pipe, so that a Python program can drive it (the
// cross-check of docs/results/learning/README.md: the reference Python TD3 trained on caerl's own Hopper-v4).
// Built on request: `cmake --build --preset release --target env_pipe` (build/release/env_pipe).
// Protocol (native-endian): on start it writes int32 obs_dim, int32 act_dim, int32 max_steps.
// Then per request: 'r' uint64 seed -> obs_dim float64 (reset); 's' act_dim float64 -> obs_dim
// float64, float64 reward, uint8 terminated, uint8 truncated; 'q' -> exits.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

#include "envs/registry.h"

namespace {
void put(const void* p, std::size_t n) {
  if (std::fwrite(p, 1, n, stdout) != n) std::exit(2);
}
void get(void* p, std::size_t n) {
  if (std::fread(p, 1, n, stdin) != n) std::exit(0);  // the other side went away
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: env_pipe ENV_ID\n");
    return 1;
  }
  try {
    auto env = caerl::envs::make_env(argv[1]);
    const auto& s = env->spec();
    // the raw env, in its own action units: the agent's [-1, 1] are those units only when the
    // bounds are [-1, 1] (Hopper, Walker2d, Ant; not Pendulum's 2 or InvertedPendulum's 3)
    for (int i = 0; i < s.act_dim; ++i) {
      if (s.act_low[static_cast<std::size_t>(i)] != -1.0 || s.act_high[static_cast<std::size_t>(i)] != 1.0) {
        std::fprintf(stderr, "env_pipe: %s has action bounds other than [-1, 1]; not supported\n", argv[1]);
        return 1;
      }
    }
    const std::int32_t head[3] = {s.obs_dim, s.act_dim, s.max_episode_steps};
    put(head, sizeof head);
    std::fflush(stdout);
    std::vector<double> act(static_cast<std::size_t>(s.act_dim));
    for (;;) {
      char c = 0;
      get(&c, 1);
      if (c == 'q') return 0;
      if (c == 'r') {
        std::uint64_t seed = 0;
        get(&seed, sizeof seed);
        env->seed(seed);
        const auto& o = env->reset();
        put(o.data(), o.size() * sizeof(double));
      } else if (c == 's') {
        get(act.data(), act.size() * sizeof(double));
        const auto r = env->step(act);
        const auto& o = env->observation();
        put(o.data(), o.size() * sizeof(double));
        put(&r.reward, sizeof r.reward);
        const std::uint8_t flags[2] = {r.terminated, r.truncated};
        put(flags, 2);
      } else {
        std::fprintf(stderr, "env_pipe: unknown request %d\n", c);
        return 1;
      }
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "env_pipe: %s\n", e.what());
    return 1;
  }
}
