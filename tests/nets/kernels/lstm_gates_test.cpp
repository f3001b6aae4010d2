// LSTM-TD3's LSTM gate kernels, called directly: the build the CPU picks and the x86-64 baseline
// build (forced on, as machines without AVX2 run it) against the formulas in double precision, at
// a width with a tail (H = 20: one vector of 16, then 4 lanes), with a masked row, at t = 0 and
// later.
#include "nets/kernels/lstm_gates.h"

#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "support/kernel_checks.h"

using namespace caerl::nets::kernels;

using caerl::test::max_diff;
using caerl::test::randv;
using caerl::test::sig;

TEST_CASE("lstm gate kernels: a step forward and backward against the formulas, both builds", "[unit][nets]") {
  const std::int64_t B = 3, H = 20;
  const auto n = static_cast<std::size_t>(B * H), hh = static_cast<std::size_t>(H);
  std::mt19937 g(11);
  const auto z0 = randv(4 * n, g), bias = randv(4 * hh, g), cp = randv(n, g), hp = randv(n, g, 1.0f), dh = randv(n, g),
             dc = randv(n, g), dy = randv(n, g);
  const std::vector<float> mask = {1.0f, 0.0f, 1.0f};  // row 1 keeps its state
  for (const bool first : {false, true}) {             // first: t = 0, no c_{t-1}
    for (const bool baseline : {false, true}) {
      CAPTURE(first, baseline);
      caerl::test::ForcedPath guard(force_baseline_lstm_gates, baseline);
      // forward
      std::vector<float> z = z0, c(n, -7.0f), tc(n, -7.0f), h(n, -7.0f);
      lstm_step_forward(z.data(), bias.data(), first ? nullptr : cp.data(), first ? nullptr : hp.data(), c.data(),
                        tc.data(), h.data(), mask.data(), 1, B, H);
      std::vector<double> rz(4 * n), rc(n), rtc(n), rh(n);
      for (std::size_t b = 0; b < 3; ++b) {
        for (std::size_t j = 0; j < hh; ++j) {
          const std::size_t x = b * 4 * hh + j, i = b * hh + j;
          if (mask[b] == 0.0f) {
            for (std::size_t q = 0; q < 4; ++q) rz[x + q * hh] = z0[x + q * hh];  // left as it was
            rc[i] = first ? 0.0 : cp[i];
            rh[i] = first ? 0.0 : hp[i];
            rtc[i] = -7.0;
            continue;
          }
          const double ig = sig(double(z0[x]) + bias[j]), fg = sig(double(z0[x + hh]) + bias[j + hh]),
                       gg = std::tanh(double(z0[x + 2 * hh]) + bias[j + 2 * hh]),
                       og = sig(double(z0[x + 3 * hh]) + bias[j + 3 * hh]);
          rz[x] = ig, rz[x + hh] = fg, rz[x + 2 * hh] = gg, rz[x + 3 * hh] = og;
          rc[i] = (first ? 0.0 : fg * cp[i]) + ig * gg;
          rtc[i] = std::tanh(rc[i]);
          rh[i] = og * rtc[i];
        }
      }
      CHECK(max_diff(z, rz) < 2e-6);
      CHECK(max_diff(c, rc) < 4e-6);
      CHECK(max_diff(tc, rtc) < 4e-6);
      CHECK(max_diff(h, rh) < 4e-6);

      // backward, from the kernel's own forward outputs
      std::vector<float> dz(4 * n, -7.0f), dcp(n, -7.0f), base(n, -7.0f);
      lstm_step_backward(z.data(), tc.data(), first ? nullptr : cp.data(), dh.data(), dc.data(),
                         first ? nullptr : dy.data(), mask.data(), 1, dz.data(), first ? nullptr : dcp.data(),
                         first ? nullptr : base.data(), B, H);
      std::vector<double> rdz(4 * n), rdcp(n), rbase(n);
      for (std::size_t b = 0; b < 3; ++b) {
        for (std::size_t j = 0; j < hh; ++j) {
          const std::size_t x = b * 4 * hh + j, i = b * hh + j;
          if (mask[b] == 0.0f) {  // the state passed through: gradients go straight to t - 1
            for (std::size_t q = 0; q < 4; ++q) rdz[x + q * hh] = 0.0;
            rdcp[i] = dc[i];
            rbase[i] = double(dy[i]) + dh[i];
            continue;
          }
          const double ig = z[x], fg = z[x + hh], gg = z[x + 2 * hh], og = z[x + 3 * hh], t = tc[i];
          const double cprev = first ? 0.0 : cp[i];
          const double dcs = dc[i] + dh[i] * og * (1.0 - t * t);
          rdz[x] = dcs * gg * ig * (1.0 - ig);
          rdz[x + hh] = dcs * cprev * fg * (1.0 - fg);
          rdz[x + 2 * hh] = dcs * ig * (1.0 - gg * gg);
          rdz[x + 3 * hh] = dh[i] * t * og * (1.0 - og);
          rdcp[i] = dcs * fg;
          rbase[i] = dy[i];
        }
      }
      CHECK(max_diff(dz, rdz) < 1e-5);
      if (!first) {
        CHECK(max_diff(dcp, rdcp) < 1e-5);
        CHECK(max_diff(base, rbase) < 1e-6);
      }
    }
  }
}

TEST_CASE("lstm gate kernels: forcing the baseline build switches the code that runs", "[unit][nets]") {
#if defined(__x86_64__) && defined(__GNUC__)
  // only the AVX-512 clone forms fused multiply-adds (GCC's "avx2" target has no FMA): elsewhere the
  // builds compute the same operations
  if (!__builtin_cpu_supports("avx512f")) return;
#endif
  const std::int64_t B = 8, H = 32;
  const auto n = static_cast<std::size_t>(B * H);
  std::mt19937 g(5);
  const auto z0 = randv(4 * n, g), bias = randv(4 * static_cast<std::size_t>(H), g), cp = randv(n, g),
             hp = randv(n, g, 1.0f);
  auto run = [&](bool baseline) {
    caerl::test::ForcedPath guard(force_baseline_lstm_gates, baseline);
    std::vector<float> z = z0, c(n), tc(n), h(n);
    lstm_step_forward(z.data(), bias.data(), cp.data(), hp.data(), c.data(), tc.data(), h.data(), nullptr, 0, B, H);
    return h;
  };
  const auto best = run(false), baseline = run(true), again = run(false);
  CHECK(best == again);     // deterministic, and the switch is off again afterwards
#if defined(__OPTIMIZE__)   // an unoptimised build forms no fused multiply-adds
  CHECK(best != baseline);  // fused multiply-adds (AVX-512 clone) round differently somewhere
#endif
  CHECK(max_diff(best, baseline) < 1e-5);
}
