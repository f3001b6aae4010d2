// RMF's fused GRU and LSTM gate kernels, called directly: the vector path and the scalar path
// (forced on, as machines without AVX2 run it) against the formulas in double precision, at a
// width with a scalar tail (H = 13: one vector of 8, then 5 columns).
#include "nets/kernels/rnn_gates.h"

#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "support/kernel_checks.h"

using namespace caerl::nets::kernels;

using caerl::test::max_diff;
using caerl::test::randv;
using caerl::test::sig;

TEST_CASE("rnn gate kernels: GRU step forward and backward against the formulas, both paths", "[unit][nets]") {
  const std::int64_t B = 3, H = 13;
  const auto n = static_cast<std::size_t>(B * H);
  std::mt19937 g(7);
  const auto gi = randv(3 * n, g), gh = randv(3 * n, g), bhh = randv(3 * static_cast<std::size_t>(H), g),
             hp = randv(n, g, 1.0f), up = randv(n, g), carry = randv(n, g), direct0 = randv(n, g);
  // reference in double: PyTorch's GRU
  std::vector<double> r(n), z(n), nn(n), ghn(n), h(n), dgh(3 * n), dgi(3 * n), dir(n);
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t j = 0; j < H; ++j) {
      const auto i = static_cast<std::size_t>(b * H + j), x = static_cast<std::size_t>(b * 3 * H + j);
      const auto jj = static_cast<std::size_t>(j), hh = static_cast<std::size_t>(H);
      r[i] = sig(double(gi[x]) + gh[x] + bhh[jj]);
      z[i] = sig(double(gi[x + hh]) + gh[x + hh] + bhh[jj + hh]);
      ghn[i] = double(gh[x + 2 * hh]) + bhh[jj + 2 * hh];
      nn[i] = std::tanh(double(gi[x + 2 * hh]) + r[i] * ghn[i]);
      h[i] = nn[i] + z[i] * (hp[i] - nn[i]);
      const double gg = double(carry[i]) + direct0[i] + up[i];
      const double dnpre = gg * (1 - z[i]) * (1 - nn[i] * nn[i]);
      const double dz = gg * (hp[i] - nn[i]) * z[i] * (1 - z[i]);
      const double dr = dnpre * ghn[i] * r[i] * (1 - r[i]);
      dgh[x] = dgi[x] = dr;
      dgh[x + hh] = dgi[x + hh] = dz;
      dgh[x + 2 * hh] = dnpre * r[i];
      dgi[x + 2 * hh] = dnpre;
      dir[i] = gg * z[i];
    }
  }
  for (const bool scalar : {false, true}) {
    SECTION(scalar ? "scalar path" : "fastest path") {
      caerl::test::ForcedPath guard(force_scalar_rnn_gates, scalar);
      std::vector<float> rz(2 * n), on(n), oghn(n), oh(n);
      gru_fwd({gi.data(), gh.data(), bhh.data(), hp.data(), rz.data(), on.data(), oghn.data(), oh.data()}, B, H);
      std::vector<double> rz_ref(2 * n);
      for (std::int64_t b = 0; b < B; ++b) {
        for (std::int64_t j = 0; j < H; ++j) {
          rz_ref[static_cast<std::size_t>(b * 2 * H + j)] = r[static_cast<std::size_t>(b * H + j)];
          rz_ref[static_cast<std::size_t>(b * 2 * H + H + j)] = z[static_cast<std::size_t>(b * H + j)];
        }
      }
      CHECK(max_diff(rz, rz_ref) < 2e-6);
      CHECK(max_diff(on, nn) < 2e-6);
      CHECK(max_diff(oghn, ghn) < 2e-6);
      CHECK(max_diff(oh, h) < 2e-6);
      auto direct = direct0;
      std::vector<float> ogh(3 * n), ogi(3 * n);
      gru_bwd({rz.data(), on.data(), oghn.data(), hp.data(), up.data(), carry.data(), direct.data(), ogh.data(),
               ogi.data()},
              B, H);
      CHECK(max_diff(ogh, dgh) < 1e-5);
      CHECK(max_diff(ogi, dgi) < 1e-5);
      CHECK(max_diff(direct, dir) < 1e-5);
    }
  }
}

TEST_CASE("rnn gate kernels: LSTM step forward and backward against the formulas, both paths", "[unit][nets]") {
  const std::int64_t B = 2, H = 13;
  const auto n = static_cast<std::size_t>(B * H), hh = static_cast<std::size_t>(H);
  std::mt19937 g(11);
  const auto pre = randv(4 * n, g), cp = randv(n, g, 1.0f), up = randv(n, g), carry = randv(n, g), dc0 = randv(n, g);
  std::vector<double> act(4 * n), c(n), tc(n), h(n), dg(4 * n), dcp(n);
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t j = 0; j < H; ++j) {
      const auto i = static_cast<std::size_t>(b * H + j), x = static_cast<std::size_t>(b * 4 * H + j);
      const double ig = sig(pre[x]), fg = sig(pre[x + hh]), gg = std::tanh(double(pre[x + 2 * hh])),
                   og = sig(pre[x + 3 * hh]);
      act[x] = ig, act[x + hh] = fg, act[x + 2 * hh] = gg, act[x + 3 * hh] = og;
      c[i] = fg * cp[i] + ig * gg;
      tc[i] = std::tanh(c[i]);
      h[i] = og * tc[i];
      const double dh = double(carry[i]) + up[i];
      const double dcv = dc0[i] + dh * og * (1 - tc[i] * tc[i]);
      dg[x] = dcv * gg * ig * (1 - ig);
      dg[x + hh] = dcv * cp[i] * fg * (1 - fg);
      dg[x + 2 * hh] = dcv * ig * (1 - gg * gg);
      dg[x + 3 * hh] = dh * tc[i] * og * (1 - og);
      dcp[i] = dcv * fg;
    }
  }
  for (const bool scalar : {false, true}) {
    SECTION(scalar ? "scalar path" : "fastest path") {
      caerl::test::ForcedPath guard(force_scalar_rnn_gates, scalar);
      auto gates = pre;
      std::vector<float> oc(n), otc(n), oh(n);
      lstm_fwd({gates.data(), cp.data(), oc.data(), otc.data(), oh.data()}, B, H);
      CHECK(max_diff(gates, act) < 2e-6);
      CHECK(max_diff(oc, c) < 4e-6);
      CHECK(max_diff(otc, tc) < 4e-6);
      CHECK(max_diff(oh, h) < 4e-6);
      auto car = carry;
      auto dc = dc0;
      std::vector<float> odg(4 * n);
      lstm_bwd({gates.data(), cp.data(), otc.data(), up.data(), car.data(), dc.data(), odg.data()}, B, H);
      CHECK(max_diff(odg, dg) < 2e-5);
      CHECK(max_diff(dc, dcp) < 2e-5);
    }
  }
}

TEST_CASE("rnn gate kernels: forcing the scalar path switches the code that runs", "[unit][nets]") {
#if defined(__x86_64__) && defined(__GNUC__)
  if (!(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))) return;  // one path only
#endif
  const std::int64_t B = 4, H = 16;  // whole vectors: no scalar tail on the fast path
  const auto n = static_cast<std::size_t>(B * H);
  std::mt19937 g(3);
  const auto gi = randv(3 * n, g), gh = randv(3 * n, g), bhh = randv(3 * static_cast<std::size_t>(H), g),
             hp = randv(n, g, 1.0f);
  auto run = [&](bool scalar) {
    caerl::test::ForcedPath guard(force_scalar_rnn_gates, scalar);
    std::vector<float> rz(2 * n), on(n), oghn(n), oh(n);
    gru_fwd({gi.data(), gh.data(), bhh.data(), hp.data(), rz.data(), on.data(), oghn.data(), oh.data()}, B, H);
    return oh;
  };
  const auto fast = run(false), scalar = run(true), again = run(false);
  CHECK(fast == again);   // deterministic, and the switch is off again afterwards
  CHECK(fast != scalar);  // std::exp and the vector polynomial differ in the last bits somewhere
}
