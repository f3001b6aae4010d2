// The matrix-product FLOP counter of `caerl bench update`: hand-counted products forward and
// backward (no double counting through composites or nested products), the hand-written CAE
// attention kernel, and the callback removed afterwards; the Python reference's rate line.
#include "bench/update_bench.h"

#include <stdexcept>

#include <ATen/ops/addmm.h>
#include <ATen/ops/baddbmm.h>
#include <ATen/ops/bmm.h>
#include <ATen/ops/dot.h>
#include <ATen/ops/linear.h>
#include <ATen/ops/matmul.h>
#include <ATen/ops/mm.h>
#include <ATen/ops/mv.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/zeros.h>
#include <ATen/record_function.h>
#include <catch2/catch.hpp>
#include <torch/autograd.h>

#include "nets/cae.h"

using namespace caerl;

namespace {
torch::Tensor leaf(at::IntArrayRef shape) { return at::randn(shape).requires_grad_(true); }
double op_flops(const bench::MatmulCount& c, const std::string& op) {
  const auto it = c.by_op.find(op);
  return it == c.by_op.end() ? 0.0 : it->second.flops;
}
}  // namespace

TEST_CASE("matmul FLOP counter: each product op forward, by hand", "[unit]") {
  const auto a = at::randn({3, 4}), b = at::randn({4, 5}), bias = at::randn({5});
  struct Case {
    const char* what;
    std::function<void()> fn;
    double flops;
    const char* op;
  };
  const std::vector<Case> cases = {
      {"addmm", [&] { at::addmm(bias, a, b); }, 2.0 * 3 * 4 * 5, "aten::addmm"},
      {"mm", [&] { at::mm(a, b); }, 2.0 * 3 * 4 * 5, "aten::mm"},
      {"mm_out",
       [&] {
         auto o = at::zeros({3, 5});
         at::mm_out(o, a, b);
       },
       2.0 * 3 * 4 * 5, "aten::mm"},
      {"bmm",
       [&] {
         at::bmm(at::randn({2, 3, 4}), at::randn({2, 4, 5}));
       },
       2.0 * 2 * 3 * 4 * 5, "aten::bmm"},
      {"baddbmm_",
       [&] {
         at::zeros({2, 3, 5}).baddbmm_(at::randn({2, 3, 4}), at::randn({2, 4, 5}));
       },
       2.0 * 2 * 3 * 4 * 5, "aten::baddbmm"},
      // mv runs addmv_ inside: counted once, as mv
      {"mv", [&] { at::mv(a, at::randn({4})); }, 2.0 * 3 * 4, "aten::mv"},
      {"dot", [&] { at::dot(at::randn({7}), at::randn({7})); }, 2.0 * 7, "aten::dot"},
      // composites: counted as the products they dispatch to, once
      {"linear 2-D", [&] { at::linear(a, b.t(), bias); }, 2.0 * 3 * 4 * 5, "aten::addmm"},
      {"linear 3-D",
       [&] {
         at::linear(at::randn({2, 3, 4}), b.t(), bias);
       },
       2.0 * 6 * 4 * 5, "aten::addmm"},
      {"matmul 3-D x 2-D",
       [&] {
         at::matmul(at::randn({2, 3, 4}), b);
       },
       2.0 * 6 * 4 * 5, "aten::mm"},
      {"matmul 3-D x 3-D",
       [&] {
         at::matmul(at::randn({2, 3, 4}), at::randn({2, 4, 5}));
       },
       2.0 * 2 * 3 * 4 * 5, "aten::bmm"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    const auto n = bench::count_matmul_flops(c.fn);
    CHECK(n.flops == Approx(c.flops));
    CHECK(op_flops(n, c.op) == Approx(c.flops));
    CHECK(n.products == 1);
    CHECK(n.custom_flops == 0.0);
    CHECK(n.uncounted.empty());
  }
  // the largest shape, m x k x n
  const auto n = bench::count_matmul_flops([&] {
    at::mm(a, b);
    at::mm(at::randn({8, 16}), at::randn({16, 2}));
  });
  CHECK(n.top_shape == "mm 8x16x2");
  CHECK(n.top_m == 8);
  CHECK(n.top_k == 16);
  CHECK(n.top_n == 2);
  CHECK(n.top_batch == 1);
}

TEST_CASE("matmul FLOP counter: forward and backward of a small graph, by hand", "[unit]") {
  const auto x = leaf({3, 4}), w = leaf({4, 5}), bias = leaf({5});  // addmm: 120 each way
  const auto c = at::randn({2, 6}), d = leaf({6, 7});               // mm, only d learns: 168 x 2
  const auto p = leaf({2, 3, 4}), q = leaf({2, 4, 5});              // bmm: 240 each way
  const auto m = leaf({3, 4}), v = leaf({4});                       // mv: 24 each way
  const auto n = bench::count_matmul_flops([&] {
    const auto loss = at::addmm(bias, x, w).sum() + at::mm(c, d).sum() + at::bmm(p, q).sum() + at::mv(m, v).sum();
    loss.backward();
  });
  // forward: 120 + 168 + 240 + 24; backward: addmm dX, dW (mm each) 240; mm dW only 168;
  // bmm dX, dW 480; mv: dm = outer(grad, v) (2 m n, as a k = 1 product) 24, dv = m^T grad 24
  const double fwd = 120 + 168 + 240 + 24, bwd = 240 + 168 + 480 + 48;
  CHECK(n.flops == Approx(fwd + bwd));
  CHECK(n.products == 3 + 2 + 3 + 3);  // addmm, mm, bmm, mv (mv, ger, mv)
  CHECK(op_flops(n, "aten::addmm") == Approx(120));
  CHECK(op_flops(n, "aten::bmm") == Approx(240 + 480));
  CHECK(n.seen.count("AddmmBackward0") == 1);  // the backward really ran under the counter
  CHECK(n.uncounted.empty());
}

TEST_CASE("matmul FLOP counter: the hand-written CAE attention kernel", "[unit]") {
  const std::int64_t B = 2, L = 5, C = 16, H = 2;
  const auto qkv = leaf({B, L, 3 * C});
  const auto mask = at::zeros({B, L});
  const double fwd = 4.0 * B * L * L * C, bwd = 8.0 * B * L * L * C;
  SECTION("forward") {
    torch::NoGradGuard no_grad;
    const auto n = bench::count_matmul_flops([&] { nets::packed_attention(qkv, mask, H); });
    CHECK(n.flops == Approx(fwd));
    CHECK(n.custom_flops == Approx(fwd));
    CHECK(n.products == 1);
  }
  SECTION("forward and backward, between two projections") {
    const auto x = leaf({B, L, C}), w_in = leaf({3 * C, C}), w_out = leaf({C, C});
    const auto n = bench::count_matmul_flops([&] {
      const auto o = nets::packed_attention(at::linear(x, w_in), mask, H);
      at::linear(o, w_out).sum().backward();
    });
    const double proj = 2.0 * B * L * C * 3 * C + 2.0 * B * L * C * C;  // forward of the two linears
    CHECK(n.custom_flops == Approx(fwd + bwd));
    CHECK(n.flops == Approx(fwd + bwd + 3 * proj));  // each projection: forward, dX, dW
  }
}

TEST_CASE("matmul FLOP counter: the callback is removed afterwards", "[unit]") {
  REQUIRE_FALSE(at::hasGlobalCallbacks());
  const auto a = at::randn({8, 8});
  const auto n = bench::count_matmul_flops([&] {
    CHECK(at::hasGlobalCallbacks());
    at::mm(a, a);
  });
  CHECK(n.flops == Approx(2.0 * 8 * 8 * 8));
  CHECK_FALSE(at::hasGlobalCallbacks());
  at::mm(a, a);  // outside any count
  const auto none = bench::count_matmul_flops([] {});
  CHECK(none.flops == 0.0);
  CHECK(none.products == 0);
  // also when the counted code throws; and a second count works afterwards
  CHECK_THROWS_AS(bench::count_matmul_flops([&] {
                    at::mm(a, a);
                    throw std::runtime_error("boom");
                  }),
                  std::runtime_error);
  CHECK_FALSE(at::hasGlobalCallbacks());
  CHECK(bench::count_matmul_flops([&] { at::mm(a, a); }).flops == Approx(2.0 * 8 * 8 * 8));
}

TEST_CASE("matmul rate measurement returns a positive rate", "[unit]") {
  CHECK(bench::measure_matmul_gflops(32, 32, 32, 1, 1) > 0.0);
  CHECK(bench::measure_matmul_gflops(16, 8, 4, 3, 1) > 0.0);
}

TEST_CASE("python reference: only the exact rate line is read", "[unit][bench]") {
  CHECK(bench::python_rate_line("td3", "python td3: 123.5 updates/s (median of 5 rounds of 200 updates)\n") == 123.5);
  CHECK(bench::python_rate_line("td3", "python td3: 98 updates/s\n") == 98.0);
  // the CAE-TD3 script prints its parameter count first
  CHECK(bench::python_rate_line("cae_td3",
                                "python cae_td3 params: actor+critics 1234, paper rule 567\n"
                                "python cae_td3: 12.25 updates/s (median of 1 rounds of 1 updates)\n") == 12.25);
  for (const char* bad : {"sh: 1: /nonexistent: not found\n", "python td3: 300junk updates/s\n",
                          "python td3: nan updates/s\n", "python td3: inf updates/s\n", "python td3: 0 updates/s\n",
                          "python td3: -5 updates/s\n", "python td3: 5 updates/sec\n", "python td3: 5\n",
                          "python rmf: 5 updates/s\n", "Traceback: python td3: 5 updates/s\n", ""}) {
    INFO(bad);
    CHECK(bench::python_rate_line("td3", bad) == 0.0);
  }
}

TEST_CASE("python reference: a failing command or a missing rate line is an error with the output", "[unit][bench]") {
  std::string out;
  CHECK(bench::run_python_reference("printf 'python td3: 42.5 updates/s (median)\\n'", "td3", out) == 42.5);
  CHECK(out == "python td3: 42.5 updates/s (median)\n");
  // the audit's case: the shell's "not found" has ": 1" in it
  CHECK_THROWS_WITH(bench::run_python_reference("/nonexistent/python td3_update.py 2>&1", "td3", out),
                    Catch::StartsWith("bench: the Python reference failed (exit status 127): "
                                      "/nonexistent/python td3_update.py 2>&1\n") &&
                        Catch::Contains("not found"));
  CHECK_THROWS_WITH(bench::run_python_reference("echo 'python td3: 42 updates/s'; exit 3", "td3", out),
                    Catch::StartsWith("bench: the Python reference failed (exit status 3): "));
  CHECK_THROWS_WITH(bench::run_python_reference("echo 'python td3: 42junk updates/s'", "td3", out),
                    "bench: the Python reference printed no line 'python td3: <rate> updates/s' (a finite rate > 0): "
                    "echo 'python td3: 42junk updates/s'\npython td3: 42junk updates/s\n");
}

TEST_CASE("python reference: skipped, saying why, when --set changes what it does not mirror", "[unit][bench]") {
  bench::UpdateBenchOptions o;
  o.algo = "td3";
  o.env = "Pendulum-v1";
  o.updates = 1;
  o.rounds = 1;
  o.python = "/nonexistent/python3";  // would throw if it were run
  o.script_dir = "/nonexistent";
  o.sets = {"algo.hidden=[16, 16]", "train.batch_size=32"};
  const auto r = bench::bench_update(o);
  CHECK(r.python_updates_per_s == 0.0);
  CHECK(r.python_note ==
        "python: the reference has fixed sizes and one thread; --set algo.hidden is not mirrored there: skipped "
        "(no ratio)");
  CHECK(r.batch == 32);
}

TEST_CASE("op timer: outermost scopes only, autograd nodes named, the callback removed", "[unit][bench]") {
  REQUIRE_FALSE(at::hasGlobalCallbacks());
  const auto w = leaf({8, 8});
  const auto x = at::randn({4, 8});
  const auto b = bench::time_top_level_ops(
      [&] {
        for (int i = 0; i < 3; ++i) {
          // aten::linear dispatches aten::t and aten::addmm/matmul inside it: only linear is timed
          at::linear(x, w).sum().backward();
        }
      },
      3);
  CHECK_FALSE(at::hasGlobalCallbacks());
  CHECK(b.updates == 3);
  CHECK(b.total_s > 0.0);
  REQUIRE(b.by_op.count("aten::linear") == 1);
  CHECK(b.by_op.at("aten::linear").calls == 3);
  CHECK(b.by_op.count("aten::t") == 0);  // nested inside linear
  double in_ops = 0.0;
  bool backward_node = false;
  for (const auto& [name, t] : b.by_op) {
    in_ops += t.seconds;
    if (name.find("Backward") != std::string::npos) backward_node = true;
  }
  CHECK(backward_node);
  CHECK(in_ops <= b.total_s);
  // also removed when the timed code throws
  CHECK_THROWS_AS(bench::time_top_level_ops([] { throw std::runtime_error("boom"); }, 1), std::runtime_error);
  CHECK_FALSE(at::hasGlobalCallbacks());
}
