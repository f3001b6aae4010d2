// Hopper-v4 against ENV_SPEC 2.1 and the regression numbers of ENV_SPEC 7.
#include <algorithm>

#include <catch2/catch.hpp>

#include "envs/rules.h"
#include "support/env_helpers.h"

using namespace caerl;
using Catch::Matchers::WithinAbs;

TEST_CASE("Hopper-v4 reproduces the ENV_SPEC regression numbers", "[unit][envs][hopper]") {
  const auto r = testing::spec_rollout("Hopper-v4");
  CHECK_THAT(r.rewards[0], WithinAbs(1.0115879227, 1e-9));
  const double obs1[] = {1.2496261754, 0.0002387968, -0.0000864645, 0.0004889203, 0.0025781614};
  for (int i = 0; i < 5; ++i) CHECK_THAT(r.obs[0][static_cast<std::size_t>(i)], WithinAbs(obs1[i], 1e-9));
  CHECK_THAT(testing::sum_first(r.rewards, 10), WithinAbs(10.8339885066, 1e-9));
  CHECK(r.terminated);
  CHECK_FALSE(r.truncated);
  CHECK(r.steps == 42);
  CHECK_THAT(r.ret, WithinAbs(40.9002132675, 1e-9));
}

TEST_CASE("Hopper-v4 health bounds are strict", "[unit][envs][hopper]") {
  double qpos[6] = {0, 1.25, 0, 0, 0, 0};
  double qvel[6] = {0, 0, 0, 0, 0, 0};
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[1] = 0.7;  // z must be > 0.7
  CHECK_FALSE(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[1] = std::nextafter(0.7, 1.0);
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[1] = 1e6;  // no upper bound on z
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[1] = 1.25;
  qpos[2] = 0.2;
  CHECK_FALSE(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[2] = -0.2;
  CHECK_FALSE(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[2] = std::nextafter(0.2, 0.0);
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[2] = std::nextafter(-0.2, 0.0);
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[2] = 0;
  // the raw (unclipped) velocities count, strictly inside (-100, 100); qpos[0] (x) does not
  qvel[0] = 100.0;
  CHECK_FALSE(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qvel[0] = std::nextafter(100.0, 0.0);
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qvel[0] = -100.0;
  CHECK_FALSE(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qvel[0] = std::nextafter(-100.0, 0.0);
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[0] = 1e9;
  CHECK(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
  qpos[4] = -100.0;
  CHECK_FALSE(envs::rules::hopper_healthy(qpos, 6, qvel, 6));
}

TEST_CASE("Hopper-v4 reward decomposes into forward, healthy and control terms", "[unit][envs][hopper]") {
  auto env = envs::make_env("Hopper-v4");
  std::vector<double> state = {0.3, 1.2, 0.05, -0.1, -0.2, 0.1, 0.7, -0.3, 0.2, 0.1, -0.4, 0.5};
  env->reset_to_state(state);
  const std::vector<double> a = {0.25, -0.5, 1.0};
  const double x_before = env->state()[0];
  const auto r = env->step(a);
  const double x_after = env->state()[0];
  const double expected = (x_after - x_before) / 0.008 + 1.0 - 1e-3 * (0.0625 + 0.25 + 1.0);
  CHECK_THAT(r.reward, WithinAbs(expected, 1e-12));
  // observation layout: qpos[1:], then qvel clipped to [-10, 10]
  const auto s = env->state();
  const auto& o = env->observation();
  REQUIRE(o.size() == 11);
  for (int i = 0; i < 5; ++i) CHECK(o[static_cast<std::size_t>(i)] == s[static_cast<std::size_t>(i + 1)]);
  for (int i = 0; i < 6; ++i) {
    CHECK(o[static_cast<std::size_t>(5 + i)] == std::clamp(s[static_cast<std::size_t>(6 + i)], -10.0, 10.0));
  }
}

TEST_CASE("Hopper-v4 clips observed velocities but the control cost sees the raw action", "[unit][envs][hopper]") {
  auto env = envs::make_env("Hopper-v4");
  std::vector<double> state(12, 0.0);
  state[1] = 1.25;
  state[6] = 50.0;  // x velocity far above the clip
  env->reset_to_state(state);
  CHECK(env->observation()[5] == 10.0);
  // out-of-range action: MuJoCo clamps for physics, the cost uses the raw value
  auto env2 = envs::make_env("Hopper-v4");
  env2->set_reset_noise(false);
  env2->reset();
  const double x0 = env2->state()[0];
  const auto r = env2->step(std::vector<double>{3.0, 0.0, 0.0});
  const double x1 = env2->state()[0];
  CHECK_THAT(r.reward, WithinAbs((x1 - x0) / 0.008 + 1.0 - 1e-3 * 9.0, 1e-12));
}

TEST_CASE("Hopper-v4 pays the healthy reward on the terminating step", "[unit][envs][hopper]") {
  auto env = envs::make_env("Hopper-v4");
  std::vector<double> state(12, 0.0);
  state[1] = 1.25;
  state[2] = 0.19;  // pitching through the 0.2 bound
  state[8] = 10.0;
  env->reset_to_state(state);
  const double x0 = env->state()[0];
  const auto r = env->step(std::vector<double>{0, 0, 0});
  CHECK(r.terminated);
  CHECK_THAT(r.reward, WithinAbs((env->state()[0] - x0) / 0.008 + 1.0, 1e-12));
}

TEST_CASE("Hopper-v4 reset noise is Uniform(-0.005, 0.005) on every qpos and qvel", "[unit][envs][hopper]") {
  const auto samples = testing::reset_noise_samples("Hopper-v4", 4000);
  REQUIRE(samples.size() == 12);
  for (const auto& s : samples) {
    const auto m = testing::moments(s);
    CHECK(m.min >= -0.005);
    CHECK(m.max < 0.005);
    CHECK(m.max > 0.0049);
    CHECK(m.min < -0.0049);
    CHECK_THAT(m.mean, WithinAbs(0.0, 4 * 0.005 / std::sqrt(3.0 * 4000)));
    CHECK_THAT(m.var, WithinAbs(0.01 * 0.01 / 12.0, 0.1 * 0.01 * 0.01 / 12.0));
  }
}
