// Walker2d-v4 against ENV_SPEC 2.2 and 7.
#include <catch2/catch.hpp>

#include "envs/rules.h"
#include "support/env_helpers.h"

using namespace caerl;
using Catch::Matchers::WithinAbs;

TEST_CASE("Walker2d-v4 reproduces the ENV_SPEC regression numbers", "[unit][envs][walker2d]") {
  const auto r = testing::spec_rollout("Walker2d-v4");
  CHECK_THAT(r.rewards[0], WithinAbs(0.9783974954, 1e-9));
  const double obs1[] = {1.2497069925, -0.0007385932, -0.0014763015, 0.0011410106, 0.0216212279};
  for (int i = 0; i < 5; ++i) CHECK_THAT(r.obs[0][static_cast<std::size_t>(i)], WithinAbs(obs1[i], 1e-9));
  CHECK_THAT(testing::sum_first(r.rewards, 10), WithinAbs(5.1067975808, 1e-9));
  CHECK(r.terminated);
  CHECK(r.steps == 26);
  CHECK_THAT(r.ret, WithinAbs(0.9949421178, 1e-9));
}

TEST_CASE("Walker2d-v4 health bounds are strict on both sides", "[unit][envs][walker2d]") {
  double qpos[9] = {0, 1.25, 0, 0, 0, 0, 0, 0, 0};
  CHECK(envs::rules::walker2d_healthy(qpos));
  for (double z : {0.8, 2.0}) {
    qpos[1] = z;
    CHECK_FALSE(envs::rules::walker2d_healthy(qpos));
  }
  qpos[1] = std::nextafter(2.0, 0.0);
  CHECK(envs::rules::walker2d_healthy(qpos));
  qpos[1] = std::nextafter(0.8, 2.0);
  CHECK(envs::rules::walker2d_healthy(qpos));
  qpos[1] = 1.25;
  for (double a : {1.0, -1.0}) {
    qpos[2] = a;
    CHECK_FALSE(envs::rules::walker2d_healthy(qpos));
  }
  qpos[2] = std::nextafter(1.0, 0.0);
  CHECK(envs::rules::walker2d_healthy(qpos));
  qpos[2] = std::nextafter(-1.0, 0.0);
  CHECK(envs::rules::walker2d_healthy(qpos));
}

TEST_CASE("Walker2d-v4 pays the healthy reward on the terminating step", "[unit][envs][walker2d]") {
  auto env = envs::make_env("Walker2d-v4");
  std::vector<double> state(18, 0.0);
  state[1] = 0.82;    // z, falling through the 0.8 bound
  state[10] = -10.0;  // z velocity
  env->reset_to_state(state);
  const double x0 = env->state()[0];
  const auto r = env->step(std::vector<double>(6, 0.0));
  REQUIRE(r.terminated);
  CHECK(env->state()[1] < 0.8);
  CHECK_THAT(r.reward, WithinAbs((env->state()[0] - x0) / 0.008 + 1.0, 1e-12));
}

TEST_CASE("Walker2d-v4 observation layout and reset noise", "[unit][envs][walker2d]") {
  auto env = envs::make_env("Walker2d-v4");
  std::vector<double> state(18, 0.0);
  state[1] = 1.25;
  state[9] = -20.0;  // x velocity clipped in the observation
  env->reset_to_state(state);
  const auto& o = env->observation();
  REQUIRE(o.size() == 17);
  CHECK(o[0] == 1.25);
  CHECK(o[8] == -10.0);

  const auto samples = testing::reset_noise_samples("Walker2d-v4", 2000);
  REQUIRE(samples.size() == 18);
  for (const auto& s : samples) {
    const auto m = testing::moments(s);
    CHECK(m.min >= -0.005);
    CHECK(m.max < 0.005);
    CHECK_THAT(m.var, WithinAbs(0.01 * 0.01 / 12.0, 0.12 * 0.01 * 0.01 / 12.0));
  }
}
