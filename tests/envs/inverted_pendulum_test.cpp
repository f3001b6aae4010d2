// InvertedPendulum-v4 against ENV_SPEC 2.4 and 7.
#include <limits>

#include <catch2/catch.hpp>

#include "envs/agent_env.h"
#include "envs/rules.h"
#include "support/env_helpers.h"

using namespace caerl;
using Catch::Matchers::WithinAbs;

TEST_CASE("InvertedPendulum-v4 reproduces the ENV_SPEC regression numbers", "[unit][envs][inverted_pendulum]") {
  const auto r = testing::spec_rollout("InvertedPendulum-v4");
  CHECK(r.rewards[0] == 1.0);
  const double obs1[] = {-0.0000037821, 0.0000389472, -0.0001872291, 0.0019288722};
  for (int i = 0; i < 4; ++i) CHECK_THAT(r.obs[0][static_cast<std::size_t>(i)], WithinAbs(obs1[i], 1e-9));
  CHECK(r.terminated);
  CHECK(r.steps == 7);
  CHECK(r.ret == 7.0);  // +1 on the terminating step too
}

TEST_CASE("InvertedPendulum-v4 terminates strictly beyond |angle| 0.2 or on non-finite obs",
          "[unit][envs][inverted_pendulum]") {
  double o[4] = {0, 0.2, 0, 0};
  CHECK_FALSE(envs::rules::inverted_pendulum_terminated(o));
  o[1] = -0.2;
  CHECK_FALSE(envs::rules::inverted_pendulum_terminated(o));
  o[1] = std::nextafter(0.2, 1.0);
  CHECK(envs::rules::inverted_pendulum_terminated(o));
  o[1] = 0;
  o[3] = std::numeric_limits<double>::quiet_NaN();
  CHECK(envs::rules::inverted_pendulum_terminated(o));
}

TEST_CASE("InvertedPendulum-v4 maps agent actions in [-1, 1] to +-3", "[unit][envs][inverted_pendulum]") {
  const auto& spec = envs::env_spec("InvertedPendulum-v4");
  double out = 0;
  for (double a : {-1.0, -0.5, 0.0, 0.25, 1.0}) {
    envs::scale_action(spec, &a, &out);
    CHECK(out == 3.0 * a);
  }
  const double beyond = 7.0;
  envs::scale_action(spec, &beyond, &out);
  CHECK(out == 3.0);  // clipped to the box
}

TEST_CASE("InvertedPendulum-v4 reset noise is Uniform(-0.01, 0.01)", "[unit][envs][inverted_pendulum]") {
  const auto samples = testing::reset_noise_samples("InvertedPendulum-v4", 4000);
  REQUIRE(samples.size() == 4);
  for (const auto& s : samples) {
    const auto m = testing::moments(s);
    CHECK(m.min >= -0.01);
    CHECK(m.max < 0.01);
    CHECK_THAT(m.var, WithinAbs(0.0004 / 12.0, 0.1 * 0.0004 / 12.0));
  }
}
