// `caerl bench update`: updates/s of an algorithm on real replay data, the cost of sampling the
// batch, the floating-point work of its matrix products against the machine's measured matmul
// rate, and (when a Python reference exists) the same update in Python in the same invocation.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace caerl::bench {

// ---- the FLOPs of matrix products, counted while a piece of code runs --------------------------
//
// A LibTorch RecordFunction global callback (with inputs), installed for the call only, reads
// the input shapes of every matrix-product op the dispatcher runs, forward and backward
// (autograd's backward functions call the same ops): mm, addmm, bmm, baddbmm, addbmm, mv,
// addmv, dot, vdot, outer/ger, addr (and their in-place / out variants), 2·m·n·k each (times
// the batch for the batched ones; outer products, k = 1: 2·m·n). Only the outermost product
// op is counted (mv runs addmv_, ger runs outer: nested products are not counted again);
// composites (aten::linear, aten::matmul, einsum) are not counted themselves, only the products
// they dispatch to. Hand-written kernels that are no aten op are added explicitly: caerl's
// packed attention (nets/cae.cpp), 4·B·L²·C forward (Q K^T and P V) and 8·B·L²·C backward,
// recognised by the RecordFunctions it runs in ("caerl::attention_forward", "..._backward").
struct FlopTally {
  std::int64_t calls = 0;
  double flops = 0.0;
};

struct MatmulCount {
  double flops = 0.0;                         // everything: aten products + hand-written kernels
  double custom_flops = 0.0;                  // of which hand-written kernels (the CAE attention)
  std::int64_t products = 0;                  // counted product calls (aten ops and kernel passes)
  std::map<std::string, FlopTally> by_op;     // "aten::mm", "cae attention forward (hand-written)"...
  std::map<std::string, FlopTally> by_shape;  // "mm 256x256x256" (m x k x n), "bmm 2x[...]"
  // product-like ops seen that the counter has no formula for (e.g. convolutions): not counted
  std::map<std::string, std::int64_t> uncounted;
  // every op / autograd node seen (name -> calls), to check what the code really runs
  std::map<std::string, std::int64_t> seen;
  // the shape with the most FLOPs: kind "mm" or "bmm", sizes (batch 1 for mm)
  std::string top_shape;
  std::int64_t top_batch = 0, top_m = 0, top_k = 0, top_n = 0;
  double top_flops = 0.0;
};

// runs fn once with the counter installed; the callback is removed afterwards (also when fn
// throws). Not reentrant: one count at a time per process.
MatmulCount count_matmul_flops(const std::function<void()>& fn);

// fp32 GFLOP/s of at::mm [m, k] x [k, n] (batch > 1: at::bmm of that many), best of `trials`
// timed trials (each long enough to time: repeated products into a preallocated output), in
// the current torch thread setting
double measure_matmul_gflops(std::int64_t m, std::int64_t k, std::int64_t n, std::int64_t batch = 1, int trials = 5);

// ---- where an update's time goes, by top-level op ----------------------------------------------
//
// A RecordFunction callback (no inputs) times every outermost scope on its thread: the aten ops
// the code calls, the autograd nodes the backward runs (with the ops inside them), the named
// scopes of the hand-written kernels. Time outside them is the code between ops (tensor
// bookkeeping, the autograd engine's own work). The callback itself costs ~1 us per scope, so
// the figures are for proportions, not for the rate.
struct OpTime {
  std::int64_t calls = 0;
  double seconds = 0.0;
};
struct OpBreakdown {
  int updates = 0;
  double total_s = 0.0;                 // the updates' wall time under the callback
  std::map<std::string, OpTime> by_op;  // outermost scope name -> calls, inclusive time
};
OpBreakdown time_top_level_ops(const std::function<void()>& fn, int updates);

// ---- the benchmark ---------------------------------------------------------------------------

struct UpdateBenchOptions {
  std::string algo = "td3";
  std::string env = "Hopper-v4";
  std::string obs = "position";  // the setting of the paper's Table 3, as `caerl params`
  int batch = 0;                 // 0: the algorithm's default
  int updates = 200;             // per round
  int rounds = 5;
  std::string python;             // interpreter for the reference ("" = skip)
  std::string script_dir;         // scripts/bench
  std::vector<std::string> sets;  // config overrides (--set)
  bool breakdown = false;         // also time `updates` updates by top-level op (OpBreakdown)
};

struct UpdateBenchResult {
  double updates_per_s = 0.0;         // sample + update, median over rounds
  double update_only_per_s = 0.0;     // update alone
  double sample_us = 0.0;             // one batch
  double python_updates_per_s = 0.0;  // 0 when not run
  std::string python_line;
  std::string python_note;  // why no Python reference ran, when it was asked for
  int batch = 0, obs_dim = 0, act_dim = 0, history = 0;
  int critic_threads = 1;             // train.critic_threads of the benchmarked config
  std::vector<double> warmup_losses;  // critic losses of the 20 seeded warm-up updates

  // matrix products of the last `counted_updates` warm-up updates (a whole number of
  // policy-delay cycles), and the machine's matmul rate measured in the same process
  MatmulCount count;
  int counted_updates = 0;
  double gflop_per_update() const { return counted_updates > 0 ? count.flops / counted_updates / 1e9 : 0.0; }
  double mm_1024_gflops = 0.0;  // 1024^3 sgemm
  double mm_256_gflops = 0.0;   // 256^3 sgemm
  double mm_top_gflops = 0.0;   // the update's most FLOP-heavy product shape (count.top_*)

  // the process's GEMM (core/gemm.h) and, when it is oneDNN, the same rounds with LibTorch's
  // BLAS route switched in for comparison (0 when not measured)
  std::string gemm;
  double blas_updates_per_s = 0.0;
  double blas_mm_1024_gflops = 0.0;
  OpBreakdown breakdown;  // when asked for (updates 0 otherwise)
};

UpdateBenchResult bench_update(const UpdateBenchOptions& o);

// ---- the Python reference --------------------------------------------------------------------

// the rate of the first line of `output` of exactly the form "python <name>: <rate> updates/s",
// optionally followed by " (...)" (scripts/bench/bench_common.py), with a finite rate > 0; 0
// when there is none
double python_rate_line(const std::string& name, const std::string& output);

// runs `cmd` (a Python reference, its stderr merged into stdout), puts its output in `output`
// and returns python_rate_line(name, output); throws caerl::Error with the command and its output
// when it exits non-zero (a missing interpreter: 127) or prints no such line
double run_python_reference(const std::string& cmd, const std::string& name, std::string& output);

}  // namespace caerl::bench
