// `caerl bench ...`: benchmarks that report ratios measured side by side in one run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "algos/torch_runtime.h"
#include "bench/buffer_bench.h"
#include "bench/env_bench.h"
#include "bench/module_bench.h"
#include "bench/render_bench.h"
#include "bench/update_bench.h"
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "cli/video_options.h"
#include "config/algo_traits.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/strings.h"
#include "core/version.h"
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
  std::printf("env steps per round: %ld, rounds: %d (fastest round reported), random actions\n", a.steps, a.rounds);
  std::printf("%-20s %6s %14s %14s %14s %16s %9s\n", "env", "frames", "env steps/s", "agent steps/s", "raw steps/s",
              "raw mj_step/s", "overhead");
  std::vector<bench::EnvBenchResult> results;
  for (const auto& id : ids) {
    const auto r = bench::bench_env(id, a.steps, a.rounds, a.seed);
    results.push_back(r);
    if (r.frame_skip > 0) {
      std::printf("%-20s %6d %14.0f %14.0f %14.0f %16.0f %8.3fx\n", r.id.c_str(), r.frame_skip, r.env_steps_per_s,
                  r.agent_steps_per_s, r.raw_env_steps_per_s, r.mj_steps_per_s, r.overhead);
    } else {
      std::printf("%-20s %6s %14.0f %14.0f %14s %16s %9s\n", r.id.c_str(), "-", r.env_steps_per_s, r.agent_steps_per_s,
                  "-", "-", "n/a");
    }
    std::fflush(stdout);
  }
  for (const auto& r : results) {
    if (r.frame_skip > 0) std::printf("%s overhead %.3fx\n", r.id.c_str(), r.overhead);
  }
}

// the same benchmark in a child process with OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE unset
struct UnsetRun {
  double updates_per_s = 0;
  double python_updates_per_s = 0;
  std::vector<double> losses;
  double gflop_per_update = 0, mm_1024 = 0, mm_256 = 0;  // its own count and matmul rates
  double blas_updates_per_s = 0, blas_mm_1024 = 0;       // on LibTorch's BLAS route
};
UnsetRun run_unset_child(const bench::UpdateBenchOptions& o) {
  std::string cmd = "env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /proc/" + std::to_string(getpid()) +
                    "/exe bench update --fingerprint --python " + shell_quote(o.python) + " --algo " +
                    shell_quote(o.algo) + " --env " + shell_quote(o.env) + " --obs " + shell_quote(o.obs) +
                    " --updates " + std::to_string(o.updates) + " --rounds " + std::to_string(o.rounds) +
                    (o.batch > 0 ? " --batch " + std::to_string(o.batch) : "");
  for (const auto& s : o.sets) cmd += " --set " + shell_quote(s);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  UnsetRun u;
  if (!p) return u;
  char line[4096];
  while (std::fgets(line, sizeof line, p.get())) {
    double v = 0;
    if (std::sscanf(line, "fingerprint-rate %lf", &v) == 1) u.updates_per_s = v;
    if (std::sscanf(line, "fingerprint-python %lf", &v) == 1) u.python_updates_per_s = v;
    if (std::sscanf(line, "fingerprint-flops %lf", &v) == 1) u.gflop_per_update = v;
    std::sscanf(line, "fingerprint-matmul %lf %lf", &u.mm_1024, &u.mm_256);
    std::sscanf(line, "fingerprint-blas %lf %lf", &u.blas_updates_per_s, &u.blas_mm_1024);
    if (std::strncmp(line, "fingerprint-losses", 18) == 0) {
      char* s = line + 18;
      char* end = nullptr;
      for (double x = std::strtod(s, &end); end != s; x = std::strtod(s, &end)) {
        u.losses.push_back(x);
        s = end;
      }
    }
  }
  return u;
}

// "matrix products: 2.41 GFLOP per update (counted) -> 35.0 GFLOP/s achieved = 33% of the
// measured matmul rate (105.2 GFLOP/s, 1024^3 sgemm, 1 thread; 256x256x256: 88.1 GFLOP/s)"
void print_achieved(const char* indent, double gflop, double updates_per_s, double mm_1024, double mm_256) {
  const double achieved = gflop * updates_per_s;
  std::printf(
      "%smatrix products: %.3f GFLOP per update (counted) -> %.1f GFLOP/s achieved = %.0f%% of the "
      "measured matmul rate (%.1f GFLOP/s, 1024^3 sgemm, 1 thread; 256x256x256: %.1f GFLOP/s)\n",
      indent, gflop, achieved, mm_1024 > 0 ? 100.0 * achieved / mm_1024 : 0.0, mm_1024, mm_256);
}

// what the count consists of: per op, the hand-written kernels, the largest shape
void print_count(const bench::UpdateBenchResult& r) {
  const auto& c = r.count;
  const double per = 1.0 / std::max(1, r.counted_updates);
  std::printf("  counted over %d updates with a RecordFunction callback (forward and backward), per update:",
              r.counted_updates);
  std::vector<std::pair<std::string, bench::FlopTally>> ops(c.by_op.begin(), c.by_op.end());
  std::sort(ops.begin(), ops.end(), [](const auto& a, const auto& b) { return a.second.flops > b.second.flops; });
  const char* sep = " ";
  for (const auto& [name, t] : ops) {
    std::printf("%s%s: %.4g calls, %.3f GFLOP", sep, name.c_str(), static_cast<double>(t.calls) * per,
                t.flops * per / 1e9);
    sep = "; ";
  }
  std::printf("\n");
  if (c.custom_flops > 0) {
    std::printf(
        "  of which %.3f GFLOP in the hand-written attention kernel (nets/kernels/attention.cpp, no aten op: "
        "4*B*L^2*C forward, 8*B*L^2*C backward, added explicitly)\n",
        c.custom_flops * per / 1e9);
  }
  if (!c.top_shape.empty()) {
    std::printf("  largest product shape: %s (m x k x n), %.0f%% of the FLOPs; sgemm at that shape: %.1f GFLOP/s\n",
                c.top_shape.c_str(), 100.0 * c.top_flops / std::max(1.0, c.flops), r.mm_top_gflops);
  }
  if (!c.uncounted.empty()) {
    std::printf("  NOT counted (product-like ops without a formula):");
    for (const auto& [name, n] : c.uncounted) std::printf(" %s x %lld", name.c_str(), static_cast<long long>(n));
    std::printf("\n");
  }
  const double alone = r.gflop_per_update() * r.update_only_per_s;
  std::printf("  update alone (without sampling): %.1f GFLOP/s = %.0f%% of the 1024^3 rate\n", alone,
              r.mm_1024_gflops > 0 ? 100.0 * alone / r.mm_1024_gflops : 0.0);
}

// "the same update on LibTorch's BLAS route (CAERL_GEMM=blas), same process: 196.4 updates/s,
// 1024^3 sgemm 107.3 GFLOP/s; oneDNN/BLAS 1.52x"
void print_blas(const char* indent, double onednn_rate, double blas_rate, double blas_mm) {
  if (blas_rate <= 0) return;
  std::printf(
      "%sthe same update on LibTorch's BLAS route (CAERL_GEMM=blas), this process: %.1f updates/s, "
      "1024^3 sgemm %.1f GFLOP/s; oneDNN / BLAS: %.2fx\n",
      indent, blas_rate, blas_mm, onednn_rate / blas_rate);
}

// the outermost scopes by time, per update, and what is left between them
void print_breakdown(const bench::OpBreakdown& b) {
  const double per = 1e3 / b.updates;
  std::vector<std::pair<std::string, bench::OpTime>> ops(b.by_op.begin(), b.by_op.end());
  std::sort(ops.begin(), ops.end(), [](const auto& x, const auto& y) { return x.second.seconds > y.second.seconds; });
  double in_ops = 0.0;
  for (const auto& [name, t] : ops) in_ops += t.seconds;
  std::printf(
      "where an update's time goes (%d updates, sample included, timed by outermost op: forward ops, "
      "autograd nodes with the ops inside them; the timer adds ~1 us per op): %.2f ms per update\n",
      b.updates, b.total_s * per);
  std::printf("| op or autograd node | calls per update | ms per update | share |\n|---|---|---|---|\n");
  const std::size_t shown = std::min<std::size_t>(ops.size(), 30);
  double rest = 0.0;
  std::int64_t rest_calls = 0;
  for (std::size_t i = 0; i < ops.size(); ++i) {
    const auto& [name, t] = ops[i];
    if (i >= shown) {
      rest += t.seconds, rest_calls += t.calls;
      continue;
    }
    std::printf("| %s | %.1f | %.3f | %.1f%% |\n", name.c_str(), static_cast<double>(t.calls) / b.updates,
                t.seconds * per, 100.0 * t.seconds / b.total_s);
  }
  if (rest > 0.0) {
    std::printf("| %zu other ops | %.1f | %.3f | %.1f%% |\n", ops.size() - shown,
                static_cast<double>(rest_calls) / b.updates, rest * per, 100.0 * rest / b.total_s);
  }
  std::printf("| outside any op (code between ops, the autograd engine) | | %.3f | %.1f%% |\n",
              (b.total_s - in_ops) * per, 100.0 * (b.total_s - in_ops) / b.total_s);
}

void run_update_bench(const bench::UpdateBenchOptions& o, bool fingerprint) {
  algos::set_torch_threads(1);
  const auto r = bench::bench_update(o);
  if (fingerprint) {
    std::printf("fingerprint-blas %.3f %.3f\n", r.blas_updates_per_s, r.blas_mm_1024_gflops);
    std::printf(
        "fingerprint-rate %.3f\nfingerprint-python %.3f\nfingerprint-flops %.17g\n"
        "fingerprint-matmul %.3f %.3f\nfingerprint-losses",
        r.updates_per_s, r.python_updates_per_s, r.gflop_per_update(), r.mm_1024_gflops, r.mm_256_gflops);
    for (double l : r.warmup_losses) std::printf(" %.17g", l);
    std::printf("\n");
    return;
  }
  std::printf("caerl build: %s\n", build_commit());
  std::printf("BLAS: %s\n", algos::blas_library().c_str());
  std::printf("GEMM: %s\n", r.gemm.c_str());
  std::printf("%s on %s (%s): obs %d, act %d, history N = %d, batch %d, %d rounds of %d updates, 1 thread%s\n",
              o.algo.c_str(), o.env.c_str(), o.obs.c_str(), r.obs_dim, r.act_dim, r.history, r.batch, o.rounds,
              o.updates, r.critic_threads > 1 ? " (the twin critics on 2: train.critic_threads)" : "");
  std::printf("caerl %s: %.1f updates/s (sample + update; update alone %.1f/s)\n", o.algo.c_str(), r.updates_per_s,
              r.update_only_per_s);
  const double update_us = 1e6 / r.update_only_per_s;
  std::printf("sampling: %.1f us per batch = %.2f%% of one update (%.0f us)\n", r.sample_us,
              100.0 * r.sample_us / update_us, update_us);
  print_achieved("", r.gflop_per_update(), r.updates_per_s, r.mm_1024_gflops, r.mm_256_gflops);
  print_count(r);
  print_blas("", r.updates_per_s, r.blas_updates_per_s, r.blas_mm_1024_gflops);
  if (r.breakdown.updates > 0) print_breakdown(r.breakdown);
  if (r.python_updates_per_s > 0) {
    std::printf("%s", r.python_line.c_str());
    std::printf("ratio caerl/python: %.2fx\n", r.updates_per_s / r.python_updates_per_s);
  } else if (!r.python_note.empty()) {
    std::printf("%s\n", r.python_note.c_str());
  } else if (!o.python.empty()) {
    std::printf("python: no reference for %s\n", o.algo.c_str());
  }
  const char* core = std::getenv("OPENBLAS_CORETYPE");
  const char* l2 = std::getenv("OPENBLAS_L2_SIZE");
  if (core || l2) {
    // a second measurement in this one command, with both OpenBLAS variables unset, once the
    // two agree numerically (same seeds, same batches: the losses of the warm-up updates)
    const UnsetRun u = run_unset_child(o);
    double worst = u.losses.size() == r.warmup_losses.size() ? 0.0 : 1.0;
    for (std::size_t i = 0; i < u.losses.size() && i < r.warmup_losses.size(); ++i) {
      worst =
          std::max(worst, std::abs(u.losses[i] - r.warmup_losses[i]) / std::max(1e-12, std::abs(r.warmup_losses[i])));
    }
    std::printf("with OPENBLAS_CORETYPE=%s OPENBLAS_L2_SIZE=%s unset (second measurement, this command):\n",
                core ? core : "", l2 ? l2 : "");
    if (worst < 1e-3 && u.updates_per_s > 0) {
      std::printf("  numerics agree (max relative difference of %zu warm-up critic losses: %.2g)\n", u.losses.size(),
                  worst);
      std::printf("  caerl %s: %.1f updates/s\n", o.algo.c_str(), u.updates_per_s);
      print_achieved("  ", u.gflop_per_update, u.updates_per_s, u.mm_1024, u.mm_256);
      print_blas("  ", u.updates_per_s, u.blas_updates_per_s, u.blas_mm_1024);
      if (u.python_updates_per_s > 0) {
        std::printf("  python %s: %.1f updates/s\n", o.algo.c_str(), u.python_updates_per_s);
        std::printf("  ratio caerl/python: %.2fx\n", u.updates_per_s / u.python_updates_per_s);
      }
    } else {
      std::printf("  not reported: the results differ (max relative difference %.3g) or the run failed\n", worst);
    }
  }
}

struct RenderBenchArgs {
  std::vector<std::string> env_ids;
  long frames = 300;
  std::vector<int> samples;
  std::string size;
  std::uint64_t seed = 0;
};

void run_render_bench(const RenderBenchArgs& a) {
  const std::vector<std::string> ids = a.env_ids.empty() ? envs::env_ids() : a.env_ids;
  const std::vector<int> samples = a.samples.empty() ? std::vector<int>{-1, 0} : a.samples;
  int w = 0, h = 0;
  if (!a.size.empty()) parse_size(a.size, w, h);
  std::printf("offscreen rendering (OSMesa, software), %ld frames of random-action steps per side, one process\n",
              a.frames);
  std::printf("%-20s %9s %7s %14s %22s  %s\n", "env", "size", "samples", "render fps", "render + encode fps", "camera");
  for (const auto& id : ids) {
    for (int s : samples) {
      const auto r = bench::bench_render(id, a.frames, s, w, h, a.seed);
      const std::string size = std::to_string(r.width) + "x" + std::to_string(r.height);
      std::printf("%-20s %9s %7d %14.1f %22.1f  %s\n", r.id.c_str(), size.c_str(), r.samples, r.render_fps, r.video_fps,
                  r.camera.c_str());
      std::fflush(stdout);
    }
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks (ratios measured side by side in one run)");
  bench->require_subcommand(1);

  auto a = std::make_shared<EnvBenchArgs>();
  auto* env = bench->add_subcommand("env", "Env steps/s against the raw mj_step calls of the same trajectory");
  env->add_option("--env", a->env_id, "Environment id (default: all)")->check(one_of(envs::env_ids()));
  env->add_option("--steps", a->steps, "Env steps per round")->capture_default_str()->check(positive_integer());
  env->add_option("--rounds", a->rounds, "Timed rounds per side")->capture_default_str()->check(positive_integer());
  env->add_option("--seed", a->seed, "Seed of the random actions")->capture_default_str()->check(seed_integer());
  env->callback([a] { run_env_bench(*a); });

  auto ra = std::make_shared<RenderBenchArgs>();
  auto* ren =
      bench->add_subcommand("render", "Offscreen frames/s of each env, rendering alone and with H.264 encoding");
  ren->add_option("--env", ra->env_ids, "Environment ids (default: all)")->check(one_of(envs::env_ids()));
  ren->add_option("--frames", ra->frames, "Frames per side")->capture_default_str()->check(positive_integer());
  ren->add_option("--samples", ra->samples,
                  "Anti-aliasing samples to measure, one row each (default: the model's, 4, and 0)")
      ->check(CLI::Range(0, 16));
  ren->add_option("--size", ra->size, "Frame size WxH (default: the env's, 480x480)")->check(frame_size());
  ren->add_option("--seed", ra->seed, "Seed of the random actions")->capture_default_str()->check(seed_integer());
  ren->callback([ra] { run_render_bench(*ra); });

  auto steps = std::make_shared<std::int64_t>(1'000'000);
  auto dims = std::make_shared<std::vector<int>>(std::vector<int>{27, 8});
  auto* buf = bench->add_subcommand("buffer", "Resident memory of a full replay buffer and window sampling cost");
  buf->add_option("--steps", *steps, "Steps stored")->capture_default_str()->check(positive_integer());
  buf->add_option("--dims", *dims, "OBS_DIM ACT_DIM: the float32 sizes of a step (default: 27 8, Ant-v4 full)")
      ->expected(2)
      ->type_name("OBS_DIM ACT_DIM");
  buf->callback([steps, dims] {
    const auto r = bench::bench_buffer(*steps, (*dims)[0], (*dims)[1], {0, 3, 5, 64}, 256);
    std::printf("replay buffer: %lld steps of obs %d + act %d float32\n", static_cast<long long>(r.steps), r.obs_dim,
                r.act_dim);
    std::printf("allocated %.1f MB; resident %.1f MB before, %.1f MB after filling (+%.1f MB)\n", r.allocated_mb,
                r.rss_before_mb, r.rss_after_mb, r.rss_after_mb - r.rss_before_mb);
    for (const auto& s : r.samples) {
      std::printf("sample batch 256, history N = %d: %.1f us\n", s.history, s.us_per_batch);
    }
  });

  auto reps = std::make_shared<int>(10), rounds = std::make_shared<int>(5);
  auto* mod = bench->add_subcommand(
      "modules",
      "The hand-written attention, LSTM and GRU against torch::nn's, forward + backward at the algorithms' sizes");
  mod->add_option("--reps", *reps, "Forward + backward passes per timed round")
      ->capture_default_str()
      ->check(positive_integer());
  mod->add_option("--rounds", *rounds, "Rounds, stock and ours alternating (median reported)")
      ->capture_default_str()
      ->check(positive_integer());
  mod->callback([reps, rounds] {
    algos::set_torch_threads(1);
    std::printf("BLAS: %s\nGEMM: %s\n", algos::blas_library().c_str(), gemm::describe().c_str());
    std::printf(
        "forward + backward of a random linear functional of the output, same weights and inputs, 1 thread; "
        "median of %d rounds of %d\n\n",
        *rounds, *reps);
    std::printf(
        "| module | sizes | torch::nn (ms) | caerl (ms) | speed-up | max output diff | max input-gradient diff |\n"
        "|---|---|---|---|---|---|---|\n");
    std::string disagree;
    for (const auto& r : bench::bench_modules(*reps, *rounds)) {
      std::printf("| %s | %s | %.3f | %.3f | %.2fx | %.1e | %.1e |\n", r.module.c_str(), r.shape.c_str(), r.stock_ms,
                  r.ours_ms, r.stock_ms / r.ours_ms, r.out_diff, r.grad_diff);
      // float32 rounding is ~1e-7 here: more means the two do not compute the same thing
      if (!(r.out_diff < 1e-4 && r.grad_diff < 1e-4)) disagree += " " + r.module + ";";
    }
    if (!disagree.empty()) throw Error("bench modules: outputs or gradients differ by more than 1e-4:" + disagree);
  });

  auto u = std::make_shared<bench::UpdateBenchOptions>();
  u->python = "/usr/bin/python3";
  u->script_dir = CAERL_SOURCE_DIR "/scripts/bench";
  auto* upd = bench->add_subcommand("update", "Updates/s of an algorithm next to its Python reference");
  upd->add_option("--algo", u->algo, "Algorithm id")->capture_default_str()->check(one_of(config::algo_ids()));
  upd->add_option("--env", u->env, "Environment id (sets the observation and action sizes)")
      ->capture_default_str()
      ->check(one_of(envs::env_ids()));
  upd->add_option("--obs", u->obs, "Observation model (the default: Table 3's setting, as `caerl params`)")
      ->capture_default_str()
      ->check(observation_model());
  upd->add_option("--batch", u->batch, "Batch size (default: the algorithm's)")->check(positive_integer());
  upd->add_option("--set", u->sets,
                  "Config override for the algorithm, e.g. --set algo.cae.channels=16 (the Python reference "
                  "mirrors only algo.history, algo.rmf.seq_len, algo.cae.action_history and train.batch_size; "
                  "with any other key it is skipped)")
      ->allow_extra_args(false);
  upd->add_option("--updates", u->updates, "Updates per round")->capture_default_str()->check(positive_integer());
  upd->add_option("--rounds", u->rounds, "Rounds (median reported)")->capture_default_str()->check(positive_integer());
  upd->add_option("--python", u->python, "Python interpreter with torch for the reference ('' = skip)")
      ->capture_default_str();
  upd->add_flag("--breakdown", u->breakdown,
                "Also time --updates updates by outermost op and autograd node, and print where the time goes");
  auto fingerprint = std::make_shared<bool>(false);
  upd->add_flag("--fingerprint", *fingerprint, "Machine-readable rate and warm-up losses (internal)")->group("");
  upd->callback([u, fingerprint] { run_update_bench(*u, *fingerprint); });
}

}  // namespace caerl::cli
