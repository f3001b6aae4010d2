#include "bench/update_bench.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <memory>
#include <mutex>
#include <sys/wait.h>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/ivalue.h>
#include <ATen/ops/bmm.h>
#include <ATen/ops/empty.h>
#include <ATen/ops/mm.h>
#include <ATen/record_function.h>

#include "algos/algorithm.h"
#include "algos/descriptor.h"
#include "bench/median.h"
#include "buffer/replay_buffer.h"
#include "config/schema.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/rng.h"
#include "core/strings.h"
#include "envs/agent_env.h"
#include "envs/registry.h"

namespace caerl::bench {

namespace {

using Clock = std::chrono::steady_clock;

// fills the buffer with random-policy steps of the real env
void fill(buffer::ReplayBuffer& buf, envs::AgentEnv& env, long steps, Rng& rng) {
  std::vector<float> o(static_cast<std::size_t>(env.obs_dim())), a(static_cast<std::size_t>(env.act_dim()));
  std::vector<double> ad(a.size());
  auto to_f = [&](const std::vector<double>& x) {
    for (std::size_t i = 0; i < x.size(); ++i) o[i] = static_cast<float>(x[i]);
  };
  to_f(env.reset());
  buf.start_episode(o.data());
  for (long t = 0; t < steps; ++t) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i] = static_cast<float>(rng.uniform(-1.0, 1.0));
      ad[i] = a[i];
    }
    const auto r = env.step(ad);
    to_f(env.observation());
    buf.add_step(a.data(), static_cast<float>(r.reward), r.terminated, r.truncated, o.data());
    if (r.terminated || r.truncated) {
      to_f(env.reset());
      buf.start_episode(o.data());
    }
  }
}

// ---- the matrix-product counter (see update_bench.h) -----------------------------------------

struct ProductMarker : at::ObserverContext {};  // returned for counted ops: their end lowers depth

std::mutex g_count_mutex;        // guards g_count (callbacks may run on autograd threads)
MatmulCount* g_count = nullptr;  // the count being taken, null when none
at::CallbackHandle g_handle = at::INVALID_CALLBACK_HANDLE;
thread_local int t_depth = 0;  // counted product ops open on this thread

std::vector<std::int64_t> tensor_sizes(const at::RecordFunction& fn, std::size_t i) {
  const auto in = fn.inputs();
  if (i >= in.size() || !in[i].isTensor()) return {};
  const auto& t = in[i].toTensor();
  if (!t.defined()) return {};
  return t.sizes().vec();
}

struct Product {
  const char* kind = nullptr;  // "mm" (also mv, dot, outer: n or k = 1) or "bmm"
  std::int64_t b = 1, m = 0, k = 0, n = 0;
};

// the product an op computes, from its name and input shapes; kind null: not a product op
Product product_of(const std::string& op, const at::RecordFunction& fn) {
  Product p;
  auto mat = [&](std::size_t a, std::size_t b2) {  // [m, k] x [k, n]
    const auto x = tensor_sizes(fn, a), y = tensor_sizes(fn, b2);
    if (x.size() == 2 && y.size() == 2) p = {"mm", 1, x[0], x[1], y[1]};
  };
  auto batched = [&](std::size_t a, std::size_t b2) {  // [b, m, k] x [b, k, n]
    const auto x = tensor_sizes(fn, a), y = tensor_sizes(fn, b2);
    if (x.size() == 3 && y.size() == 3) p = {"bmm", x[0], x[1], x[2], y[2]};
  };
  auto matvec = [&](std::size_t a, std::size_t b2) {  // [m, k] x [k]
    const auto x = tensor_sizes(fn, a), y = tensor_sizes(fn, b2);
    if (x.size() == 2 && y.size() == 1) p = {"mm", 1, x[0], x[1], 1};
  };
  auto outer = [&](std::size_t a, std::size_t b2) {  // [m] x [n], k = 1
    const auto x = tensor_sizes(fn, a), y = tensor_sizes(fn, b2);
    if (x.size() == 1 && y.size() == 1) p = {"mm", 1, x[0], 1, y[0]};
  };
  if (op == "mm")
    mat(0, 1);
  else if (op == "addmm" || op == "_addmm_activation")
    mat(1, 2);
  else if (op == "bmm")
    batched(0, 1);
  else if (op == "baddbmm" || op == "addbmm")
    batched(1, 2);
  else if (op == "mv")
    matvec(0, 1);
  else if (op == "addmv")
    matvec(1, 2);
  else if (op == "outer" || op == "ger")
    outer(0, 1);
  else if (op == "addr")
    outer(1, 2);
  else if (op == "dot" || op == "vdot") {
    const auto x = tensor_sizes(fn, 0);
    if (x.size() == 1) p = {"mm", 1, 1, x[0], 1};
  } else {
    return p;
  }
  if (p.kind == nullptr) p.kind = "?";  // a product op with unexpected inputs: reported, not counted
  return p;
}

void add(MatmulCount& c, const std::string& op, const std::string& shape, double flops, bool custom) {
  auto& t = c.by_op[op];
  ++t.calls;
  t.flops += flops;
  auto& s = c.by_shape[shape];
  ++s.calls;
  s.flops += flops;
  c.flops += flops;
  if (custom) c.custom_flops += flops;
  ++c.products;
}

std::string dims(std::int64_t m, std::int64_t k, std::int64_t n) {
  return std::to_string(m) + "x" + std::to_string(k) + "x" + std::to_string(n);
}

std::unique_ptr<at::ObserverContext> on_start(const at::RecordFunction& fn) {
  const std::string name = fn.name();
  std::lock_guard<std::mutex> lock(g_count_mutex);
  if (g_count == nullptr) return nullptr;
  MatmulCount& c = *g_count;
  ++c.seen[name];
  if (fn.scope() == at::RecordScope::BACKWARD_FUNCTION) return nullptr;  // seen; its ops count

  // the hand-written attention kernels (nets/cae.cpp), named RecordFunctions with qkv [B, L, 3C]:
  // forward q k^T and p v (2 B L^2 C each), backward four products of the same size
  if (name == "caerl::attention_forward" || name == "caerl::attention_backward") {
    const bool fwd = name == "caerl::attention_forward";
    const auto qkv = tensor_sizes(fn, 0);
    if (qkv.size() == 3) {
      add(c, fwd ? "cae attention forward (hand-written loops)" : "cae attention backward (hand-written loops)",
          fwd ? "attention forward" : "attention backward",
          (fwd ? 4.0 : 8.0) * static_cast<double>(qkv[0] * qkv[1] * qkv[1] * (qkv[2] / 3)), true);
    } else {
      ++c.uncounted[name];
    }
    return nullptr;
  }

  std::string op = name.rfind("aten::", 0) == 0 ? name.substr(6) : std::string();
  if (!op.empty() && op.back() == '_' && op != "_") op.pop_back();  // in-place variants
  const Product p = op.empty() ? Product{} : product_of(op, fn);
  if (p.kind == nullptr) {
    // product-like ops the counter has no formula for, unless inside a counted product
    if (t_depth == 0 && !op.empty() &&
        ((op.find("conv") != std::string::npos && op.find("convert") == std::string::npos) ||
         op.find("mkldnn") != std::string::npos)) {
      ++c.uncounted[name];
    }
    return nullptr;
  }
  if (t_depth++ == 0) {  // only the outermost product (mv runs addmv_, ger runs outer)
    if (std::strcmp(p.kind, "?") == 0) {
      ++c.uncounted[name];
    } else {
      const std::string key = std::strcmp(p.kind, "bmm") == 0
                                  ? "bmm " + std::to_string(p.b) + "x[" + dims(p.m, p.k, p.n) + "]"
                                  : "mm " + dims(p.m, p.k, p.n);
      add(c, "aten::" + op, key,
          2.0 * static_cast<double>(p.b) * static_cast<double>(p.m) * static_cast<double>(p.k) *
              static_cast<double>(p.n),
          false);
    }
  }
  return std::make_unique<ProductMarker>();
}

void on_end(const at::RecordFunction& /*fn*/, at::ObserverContext* ctx) {
  if (ctx != nullptr) --t_depth;
}

// the largest shape: top_* of the count
void pick_top(MatmulCount& c) {
  for (const auto& [key, t] : c.by_shape) {
    long long b = 1, m = 0, k = 0, n = 0;
    const bool is_bmm = std::sscanf(key.c_str(), "bmm %lldx[%lldx%lldx%lld]", &b, &m, &k, &n) == 4;
    if (!is_bmm && std::sscanf(key.c_str(), "mm %lldx%lldx%lld", &m, &k, &n) != 3) continue;
    if (t.flops > c.top_flops) {
      c.top_flops = t.flops;
      c.top_shape = key;
      c.top_batch = is_bmm ? b : 1;
      c.top_m = m, c.top_k = k, c.top_n = n;
    }
  }
}

// ---- the op timer (see update_bench.h) --------------------------------------------------------

struct TimedScope : at::ObserverContext {
  bool top = false;
  Clock::time_point t0;
};

std::mutex g_time_mutex;            // guards g_times
OpBreakdown* g_times = nullptr;     // the breakdown being taken, null when none
thread_local int t_time_depth = 0;  // scopes open on this thread

// "torch::autograd::CppNode<caerl::nets::(anonymous namespace)::AttentionFn>" -> "AttentionFn (backward)"
std::string scope_name(const at::RecordFunction& fn) {
  std::string name = fn.name();
  const std::string node = "torch::autograd::CppNode<";
  if (name.rfind(node, 0) == 0 && name.back() == '>') {
    name = name.substr(node.size(), name.size() - node.size() - 1) + " (backward)";
  }
  for (const std::string noise : {"caerl::nets::(anonymous namespace)::", "caerl::algos::(anonymous namespace)::",
                                  "autograd::engine::evaluate_function: "}) {
    for (auto at = name.find(noise); at != std::string::npos; at = name.find(noise)) name.erase(at, noise.size());
  }
  return name;
}

std::unique_ptr<at::ObserverContext> on_time_start(const at::RecordFunction& /*fn*/) {
  auto ctx = std::make_unique<TimedScope>();
  ctx->top = t_time_depth++ == 0;
  if (ctx->top) ctx->t0 = Clock::now();
  return ctx;
}

void on_time_end(const at::RecordFunction& fn, at::ObserverContext* ctx_in) {
  --t_time_depth;
  auto* ctx = static_cast<TimedScope*>(ctx_in);
  if (ctx == nullptr || !ctx->top) return;
  const double s = std::chrono::duration<double>(Clock::now() - ctx->t0).count();
  const std::string name = scope_name(fn);
  std::lock_guard<std::mutex> lock(g_time_mutex);
  if (g_times == nullptr) return;
  auto& t = g_times->by_op[name];
  ++t.calls;
  t.seconds += s;
}

}  // namespace

OpBreakdown time_top_level_ops(const std::function<void()>& fn, int updates) {
  OpBreakdown b;
  b.updates = updates;
  {
    std::lock_guard<std::mutex> lock(g_time_mutex);
    CAERL_CHECK(g_times == nullptr, "time_top_level_ops: a breakdown is already running");
    g_times = &b;
  }
  t_time_depth = 0;
  const auto handle = at::addGlobalCallback(at::RecordFunctionCallback(&on_time_start, &on_time_end));
  struct Remove {  // also when fn throws
    at::CallbackHandle handle;
    ~Remove() {
      at::removeCallback(handle);
      std::lock_guard<std::mutex> lock(g_time_mutex);
      g_times = nullptr;
    }
  } remove{handle};
  const auto t0 = Clock::now();
  fn();
  b.total_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return b;
}

MatmulCount count_matmul_flops(const std::function<void()>& fn) {
  MatmulCount c;
  {
    std::lock_guard<std::mutex> lock(g_count_mutex);
    CAERL_CHECK(g_count == nullptr, "count_matmul_flops: a count is already running");
    g_count = &c;
  }
  t_depth = 0;
  g_handle = at::addGlobalCallback(at::RecordFunctionCallback(&on_start, &on_end)
                                       .needsInputs(true)
                                       .scopes({at::RecordScope::FUNCTION, at::RecordScope::BACKWARD_FUNCTION}));
  struct Remove {  // also when fn throws
    ~Remove() {
      at::removeCallback(g_handle);
      g_handle = at::INVALID_CALLBACK_HANDLE;
      std::lock_guard<std::mutex> lock(g_count_mutex);
      g_count = nullptr;
    }
  } remove;
  fn();
  pick_top(c);
  return c;
}

double measure_matmul_gflops(std::int64_t m, std::int64_t k, std::int64_t n, std::int64_t batch, int trials) {
  CAERL_CHECK(m > 0 && k > 0 && n > 0 && batch > 0 && trials > 0, "measure_matmul_gflops: bad sizes");
  // a generator of its own: the global one (network initialisation) is left as it is
  auto gen = at::make_generator<at::CPUGeneratorImpl>(12345);
  const bool b3 = batch > 1;
  auto shape = [&](std::int64_t r, std::int64_t c) {
    return b3 ? std::vector<std::int64_t>{batch, r, c} : std::vector<std::int64_t>{r, c};
  };
  const auto a = at::empty(shape(m, k)).uniform_(-1.0, 1.0, gen);
  const auto b = at::empty(shape(k, n)).uniform_(-1.0, 1.0, gen);
  auto out = at::empty(shape(m, n));
  auto run = [&] { b3 ? at::bmm_out(out, a, b) : at::mm_out(out, a, b); };
  auto seconds = [](Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  run();  // first touch, packing buffers
  auto t0 = Clock::now();
  run();
  // repetitions per trial: ~25 ms of work (one call when it takes longer)
  const double one = std::max(1e-7, seconds(t0));
  const int reps = static_cast<int>(std::clamp(std::ceil(0.025 / one), 1.0, 100000.0));
  double best = 1e300;
  for (int t = 0; t < trials; ++t) {
    t0 = Clock::now();
    for (int r = 0; r < reps; ++r) run();
    best = std::min(best, seconds(t0) / reps);
  }
  return 2.0 * static_cast<double>(batch * m) * static_cast<double>(k * n) / best / 1e9;
}

double python_rate_line(const std::string& name, const std::string& output) {
  const std::string prefix = "python " + name + ": ";
  for (const auto& raw : split(output, '\n')) {
    const std::string line = trim(raw);
    if (line.rfind(prefix, 0) != 0) continue;
    const std::string rest = line.substr(prefix.size());
    const auto space = rest.find(' ');
    if (space == std::string::npos) continue;
    const std::string unit = rest.substr(space);
    if (unit != " updates/s" && unit.rfind(" updates/s (", 0) != 0) continue;
    double v = 0.0;
    const char* begin = rest.data();
    const auto [end, ec] = std::from_chars(begin, begin + space, v);
    if (ec == std::errc() && end == begin + space && std::isfinite(v) && v > 0.0) return v;
  }
  return 0.0;
}

double run_python_reference(const std::string& cmd, const std::string& name, std::string& output) {
  output.clear();
  std::FILE* p = popen(cmd.c_str(), "r");
  CAERL_CHECK(p, "bench: cannot run the Python reference: ", cmd);
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) output += buf.data();
  const int status = pclose(p);
  std::string failure;
  if (status == -1) {
    failure = "cannot read its exit status";
  } else if (WIFSIGNALED(status)) {
    failure = "killed by signal " + std::to_string(WTERMSIG(status));
  } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    failure = "exit status " + std::to_string(WEXITSTATUS(status));
  }
  CAERL_CHECK(failure.empty(), "bench: the Python reference failed (", failure, "): ", cmd, "\n", output);
  const double rate = python_rate_line(name, output);
  CAERL_CHECK(rate > 0.0, "bench: the Python reference printed no line 'python ", name,
              ": <rate> updates/s' (a finite rate > 0): ", cmd, "\n", output);
  return rate;
}

UpdateBenchResult bench_update(const UpdateBenchOptions& o) {
  std::vector<std::string> sets = {"algo.name=" + o.algo, "env.id=" + o.env, "env.obs=" + o.obs};
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  config::RunConfig cfg = config::parse_run_config_string("", "bench", sets);
  if (o.batch > 0) cfg.train.batch_size = o.batch;
  envs::AgentEnv env(envs::make_env(cfg.env.id), envs::ObsModel::parse(cfg.env.obs, envs::env_spec(cfg.env.id)), 0);
  auto algo = algos::make_algorithm(cfg, {env.obs_dim(), env.act_dim()});
  const int N = algo->history();
  const auto mode = buffer::parse_episode_start(cfg.buffer.episode_start);

  buffer::ReplayBuffer buf(env.obs_dim(), env.act_dim(), 100000);
  Rng rng(1);
  fill(buf, env, 20000, rng);

  UpdateBenchResult r;
  r.batch = static_cast<int>(cfg.train.batch_size);
  r.critic_threads = static_cast<int>(cfg.train.critic_threads);
  r.obs_dim = env.obs_dim();
  r.act_dim = env.act_dim();
  r.history = N;
  buffer::TrainingSamples samples;
  buffer::TrainingBatch batch = samples.windows;  // set by each sample()
  const int L = algo->sequence_length();
  auto sample = [&] { batch = buf.sample_training(r.batch, N, L, mode, rng, samples); };
  auto update = [&] { return algo->update(batch); };
  // warm-up; its last updates (a whole number of policy-delay cycles, so that actor updates
  // are in proportion) run under the matrix-product counter
  const int delay = static_cast<int>(std::max<std::int64_t>(1, cfg.algo.policy_delay));
  r.counted_updates = 4 % delay == 0 ? 4 : delay;
  const int warmup = std::max(20, r.counted_updates);
  for (int i = 0; i < warmup - r.counted_updates; ++i) {
    sample();
    r.warmup_losses.push_back(update().critic_loss);
  }
  r.count = count_matmul_flops([&] {
    for (int i = 0; i < r.counted_updates; ++i) {
      sample();
      r.warmup_losses.push_back(update().critic_loss);
    }
  });
  std::vector<double> both, upd, samp;
  auto rounds = [&] {
    both.clear(), upd.clear(), samp.clear();
    for (int k = 0; k < o.rounds; ++k) {
      double ts = 0, tu = 0;
      for (int i = 0; i < o.updates; ++i) {
        auto t0 = Clock::now();
        sample();
        auto t1 = Clock::now();
        update();
        auto t2 = Clock::now();
        ts += std::chrono::duration<double>(t1 - t0).count();
        tu += std::chrono::duration<double>(t2 - t1).count();
      }
      both.push_back(o.updates / (ts + tu));
      upd.push_back(o.updates / tu);
      samp.push_back(1e6 * ts / o.updates);
    }
  };
  rounds();
  r.updates_per_s = median(both);
  r.update_only_per_s = median(upd);
  r.sample_us = median(samp);
  r.gemm = gemm::describe();

  // the machine's matmul rate, in this process and thread setting
  r.mm_1024_gflops = measure_matmul_gflops(1024, 1024, 1024);
  if (gemm::backend() == gemm::Backend::kOneDnn && gemm::interposed()) {
    // the same rounds (the algorithm carries on from where it is) on LibTorch's BLAS route
    struct Restore {
      ~Restore() { gemm::set_backend(gemm::Backend::kOneDnn); }
    } restore;
    gemm::set_backend(gemm::Backend::kBlas);
    rounds();
    r.blas_updates_per_s = median(both);
    r.blas_mm_1024_gflops = measure_matmul_gflops(1024, 1024, 1024);
  }
  if (o.breakdown) {
    r.breakdown = time_top_level_ops(
        [&] {
          for (int i = 0; i < o.updates; ++i) {
            sample();
            update();
          }
        },
        o.updates);
  }
  r.mm_256_gflops = measure_matmul_gflops(256, 256, 256);
  if (r.count.top_m > 0) {
    r.mm_top_gflops = measure_matmul_gflops(r.count.top_m, r.count.top_k, r.count.top_n, r.count.top_batch);
  }

  // the algorithm's Python reference (its descriptor): sizes from the command line below only
  const algos::PythonReference& ref = algos::descriptor(o.algo).python;
  bool run_python = !o.python.empty() && !ref.script.empty();
  const std::string script = (std::filesystem::path(o.script_dir) / ref.script).string();
  // the references take their sizes from the command line below, nothing else: an override of
  // anything else (a layer size, train.critic_threads) would be compared with the default
  for (const auto& set : o.sets) {
    static const char* const kMirrored[] = {"algo.history", "algo.rmf.seq_len", "algo.cae.action_history",
                                            "train.batch_size"};
    const std::string key = trim(set.substr(0, set.find('=')));
    if (run_python && std::find(std::begin(kMirrored), std::end(kMirrored), key) == std::end(kMirrored)) {
      r.python_note = "python: the reference has fixed sizes and one thread; --set " + key +
                      " is not mirrored there: skipped (no ratio)";
      run_python = false;
    }
  }
  std::string args;
  if (run_python) {
    algos::PythonReferenceInput in;
    in.cfg = &cfg;
    in.obs_dim = r.obs_dim;
    in.act_dim = r.act_dim;
    in.history = N;
    in.sequence_length = L;
    in.batch = r.batch;
    args = ref.args(in, &r.python_note);
    run_python = !args.empty();
  }
  if (run_python) {
    CAERL_CHECK(std::filesystem::exists(script), "bench: Python reference not found at ", script);
    const std::string cmd = shell_quote(o.python) + " " + shell_quote(script) + " " + args + " --updates " +
                            std::to_string(o.updates) + " --rounds " + std::to_string(o.rounds) + " 2>&1";
    r.python_updates_per_s = run_python_reference(cmd, ref.name, r.python_line);
  }
  return r;
}

}  // namespace caerl::bench
