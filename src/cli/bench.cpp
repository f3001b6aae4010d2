// `caerl bench ...`: benchmarks that report ratios measured side by side in one run.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "bench/env_bench.h"
#include "cli/commands.h"
#include "envs/registry.h"

namespace caerl::cli {

namespace {

struct EnvBenchArgs {
  std::string env_id;
  long steps = 20000;
  int rounds = 5;
  std::uint64_t seed = 0;
};

void run_env_bench(const EnvBenchArgs& a) {
  const std::vector<std::string> ids = a.env_id.empty() ? envs::env_ids() : std::vector{a.env_id};
  std::printf("env steps per round: %ld, rounds: %d (fastest round reported), random actions\n",
              a.steps, a.rounds);
  std::printf("%-20s %6s %14s %14s %14s %16s %9s\n", "env", "frames", "env steps/s",
              "agent steps/s", "raw steps/s", "raw mj_step/s", "overhead");
  std::vector<bench::EnvBenchResult> results;
  for (const auto& id : ids) {
    const auto r = bench::bench_env(id, a.steps, a.rounds, a.seed);
    results.push_back(r);
    if (r.frame_skip > 0) {
      std::printf("%-20s %6d %14.0f %14.0f %14.0f %16.0f %8.3fx\n", r.id.c_str(), r.frame_skip,
                  r.env_steps_per_s, r.agent_steps_per_s, r.raw_env_steps_per_s, r.mj_steps_per_s,
                  r.overhead);
    } else {
      std::printf("%-20s %6s %14.0f %14.0f %14s %16s %9s\n", r.id.c_str(), "-", r.env_steps_per_s,
                  r.agent_steps_per_s, "-", "-", "n/a");
    }
    std::fflush(stdout);
  }
  for (const auto& r : results) {
    if (r.frame_skip > 0) std::printf("%s overhead %.3fx\n", r.id.c_str(), r.overhead);
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks (ratios measured side by side in one run)");
  bench->require_subcommand(1);

  auto a = std::make_shared<EnvBenchArgs>();
  auto* env = bench->add_subcommand(
      "env", "Env steps/s against the raw mj_step calls of the same trajectory");
  env->add_option("--env", a->env_id, "Environment id (default: all)");
  env->add_option("--steps", a->steps, "Env steps per round")->capture_default_str()->check(CLI::PositiveNumber);
  env->add_option("--rounds", a->rounds, "Timed rounds per side")->capture_default_str()->check(CLI::PositiveNumber);
  env->add_option("--seed", a->seed, "Seed of the random actions")->capture_default_str();
  env->callback([a] { run_env_bench(*a); });
}

}  // namespace caerl::cli
