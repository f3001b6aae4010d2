#include "core/rng.h"

#include <cmath>

#include <catch2/catch.hpp>

using caerl::Rng;

TEST_CASE("Rng is deterministic, portable and well distributed", "[unit][core]") {
  Rng a(1), b(1), c(2);
  for (int i = 0; i < 100; ++i) {
    const auto x = a();
    CHECK(x == b());
    CHECK(x != c());
  }
  // pinned first outputs: the stream must never change silently (seeds would change meaning)
  Rng p(0);
  CHECK(p() == 0x99EC5F36CB75F2B4ULL);
  Rng u(3);
  double s = 0, s2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double v = u.uniform();
    REQUIRE(v >= 0.0);
    REQUIRE(v < 1.0);
    s += v;
    s2 += v * v;
  }
  CHECK(std::abs(s / n - 0.5) < 0.005);
  CHECK(std::abs(s2 / n - s * s / n / n - 1.0 / 12) < 0.002);
  double m = 0, m2 = 0;
  for (int i = 0; i < n; ++i) {
    const double v = u.normal();
    m += v;
    m2 += v * v;
  }
  CHECK(std::abs(m / n) < 0.02);
  CHECK(std::abs(m2 / n - 1.0) < 0.02);
  for (int i = 0; i < 1000; ++i) CHECK(u.below(7) < 7);
}

TEST_CASE("Rng state round-trips (checkpoints)", "[unit][core]") {
  Rng a(9);
  a.normal();  // leaves a cached spare
  const auto st = a.state();
  const double x = a.normal(), y = a.uniform();
  Rng b;
  b.set_state(st);
  CHECK(b.normal() == x);
  CHECK(b.uniform() == y);
}

TEST_CASE("derived seeds differ per component", "[unit][core]") {
  CHECK(caerl::derive_seed(1, "reset") != caerl::derive_seed(1, "obs"));
  CHECK(caerl::derive_seed(1, "reset") != caerl::derive_seed(2, "reset"));
  CHECK(caerl::derive_seed(1, "reset") == caerl::derive_seed(1, "reset"));
}
