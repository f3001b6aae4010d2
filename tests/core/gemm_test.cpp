// core/gemm: LibTorch's float matrix products reach caerl's sgemm_, and oneDNN and the BLAS
// give the same products (to float rounding) for every operand layout LibTorch passes.
#include "core/gemm.h"

#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/ops/addmm.h>
#include <ATen/ops/bmm.h>
#include <ATen/ops/empty.h>
#include <ATen/ops/equal.h>
#include <ATen/ops/full.h>
#include <ATen/ops/linear.h>
#include <ATen/ops/mm.h>
#include <catch2/catch.hpp>

using namespace caerl;

namespace {

at::Tensor rand(std::vector<std::int64_t> shape, at::Generator& g) {
  return at::empty(shape, at::kFloat).uniform_(-1.0, 1.0, g);
}

// runs f under `b`, restoring the backend chosen at start-up afterwards
at::Tensor with_backend(gemm::Backend b, const std::function<at::Tensor()>& f) {
  const gemm::Backend before = gemm::backend();
  gemm::set_backend(b);
  at::Tensor r = f();
  gemm::set_backend(before);
  return r;
}

// the same product in double precision through the same op: the reference both must match
double rel_error(const at::Tensor& x, const at::Tensor& ref) {
  const double scale = std::max(1.0, ref.abs().max().item().toDouble());
  return x.to(at::kDouble).sub(ref).abs().max().item().toDouble() / scale;
}

}  // namespace

TEST_CASE("LibTorch's float products go through caerl's sgemm_", "[unit][gemm]") {
  INFO(gemm::describe());
  REQUIRE(gemm::interposed());
  auto g = at::make_generator<at::CPUGeneratorImpl>(7);
  const auto a = rand({64, 32}, g), b = rand({32, 48}, g);
  const auto before = gemm::calls();
  (void)at::mm(a, b);
  CHECK(gemm::calls() > before);
  // the default is oneDNN when it is there; CAERL_GEMM=blas (a user's choice) is honoured
  const char* env = std::getenv("CAERL_GEMM");
  const std::string want = env != nullptr && std::string(env) == "blas" ? "blas"
                           : gemm::onednn_available()                   ? "onednn"
                                                                        : "blas";
  CHECK(std::string(gemm::name(gemm::backend())) == want);
}

TEST_CASE("oneDNN and the BLAS agree on every layout LibTorch passes", "[unit][gemm]") {
  if (!gemm::onednn_available()) {
    WARN("SKIPPED: libdnnl.so.2 not loaded; only the BLAS is in use");
    return;
  }
  auto g = at::make_generator<at::CPUGeneratorImpl>(11);
  struct Case {
    std::string name;
    std::function<at::Tensor()> f;
    std::function<at::Tensor()> ref;  // the same product in double precision
  };
  const auto a = rand({37, 19}, g), b = rand({19, 53}, g), c = rand({37, 53}, g);
  const auto at_ = rand({19, 37}, g), bt = rand({53, 19}, g);
  const auto x = rand({256, 14}, g), w = rand({256, 14}, g), bias = rand({256}, g);
  const auto row = rand({1, 300}, g), col = rand({300, 1}, g), m7 = rand({300, 7}, g);
  const auto ba = rand({3, 20, 8}, g), bb = rand({3, 8, 20}, g);
  auto d = [](const at::Tensor& t) { return t.to(at::kDouble); };
  std::vector<Case> cases = {
      {"mm NN", [&] { return at::mm(a, b); }, [&] { return at::mm(d(a), d(b)); }},
      {"mm TN", [&] { return at::mm(at_.t(), b); }, [&] { return at::mm(d(at_).t(), d(b)); }},
      {"mm NT", [&] { return at::mm(a, bt.t()); }, [&] { return at::mm(d(a), d(bt).t()); }},
      {"mm TT", [&] { return at::mm(at_.t(), bt.t()); }, [&] { return at::mm(d(at_).t(), d(bt).t()); }},
      {"addmm beta 0.5 alpha 2", [&] { return at::addmm(c, a, b, 0.5, 2.0); },
       [&] { return at::addmm(d(c), d(a), d(b), 0.5, 2.0); }},
      {"linear (x W^T + b)", [&] { return at::linear(x, w, bias); }, [&] { return at::linear(d(x), d(w), d(bias)); }},
      {"row x matrix", [&] { return at::mm(row, m7); }, [&] { return at::mm(d(row), d(m7)); }},
      {"outer-like [300,1] x [1,300]", [&] { return at::mm(col, row); }, [&] { return at::mm(d(col), d(row)); }},
      {"bmm", [&] { return at::bmm(ba, bb); }, [&] { return at::bmm(d(ba), d(bb)); }},
  };
  for (auto& k : cases) {
    DYNAMIC_SECTION(k.name) {
      const auto o = with_backend(gemm::Backend::kOneDnn, k.f);
      const auto l = with_backend(gemm::Backend::kBlas, k.f);
      const auto ref = k.ref();
      CHECK(rel_error(o, ref) < 1e-5);
      CHECK(rel_error(l, ref) < 1e-5);
      // the same call twice gives the same bits
      CHECK(at::equal(o, with_backend(gemm::Backend::kOneDnn, k.f)));
    }
  }
}

TEST_CASE("beta = 0 ignores what the output held (BLAS semantics), on both backends", "[unit][gemm]") {
  auto g = at::make_generator<at::CPUGeneratorImpl>(3);
  const auto a = rand({40, 24}, g), b = rand({24, 30}, g);
  for (auto be : {gemm::Backend::kOneDnn, gemm::Backend::kBlas}) {
    if (be == gemm::Backend::kOneDnn && !gemm::onednn_available()) continue;
    INFO(gemm::name(be));
    const auto out = with_backend(be, [&] {
      auto o = at::full({40, 30}, std::numeric_limits<float>::quiet_NaN());
      at::mm_out(o, a, b);
      return o;
    });
    CHECK_FALSE(out.isnan().any().item<bool>());
    CHECK(rel_error(out, at::mm(a.to(at::kDouble), b.to(at::kDouble))) < 1e-5);
  }
}
