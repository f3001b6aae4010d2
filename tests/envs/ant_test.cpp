// Ant-v4 against ENV_SPEC 2.3 and 7.
#include <limits>

#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include "envs/mujoco_env.h"
#include "envs/rules.h"
#include "support/env_helpers.h"

using namespace caerl;
using Catch::Matchers::WithinAbs;

TEST_CASE("Ant-v4 reproduces the ENV_SPEC regression numbers", "[unit][envs][ant]") {
  const auto r = testing::spec_rollout("Ant-v4");
  CHECK_THAT(r.rewards[0], WithinAbs(0.5827157414, 1e-9));
  const double obs1[] = {0.7732504018, 0.9999982562, 0.0011012093, -0.0012378574, 0.0008617618};
  for (int i = 0; i < 5; ++i) CHECK_THAT(r.obs[0][static_cast<std::size_t>(i)], WithinAbs(obs1[i], 1e-9));
  CHECK_THAT(testing::sum_first(r.rewards, 10), WithinAbs(1.4413859631, 1e-9));
  CHECK_FALSE(r.terminated);
  CHECK(r.truncated);  // survives to the time limit
  CHECK(r.steps == 1000);
  CHECK_THAT(r.ret, WithinAbs(484.3581854101, 1e-8));
}

TEST_CASE("Ant-v4 health: finite state and inclusive z bounds", "[unit][envs][ant]") {
  std::vector<double> qpos(15, 0.0), qvel(14, 0.0);
  qpos[2] = 0.75;
  qpos[3] = 1.0;
  CHECK(envs::rules::ant_healthy(qpos.data(), 15, qvel.data(), 14));
  for (double z : {0.2, 1.0}) {
    qpos[2] = z;
    CHECK(envs::rules::ant_healthy(qpos.data(), 15, qvel.data(), 14));
  }
  qpos[2] = std::nextafter(0.2, 0.0);
  CHECK_FALSE(envs::rules::ant_healthy(qpos.data(), 15, qvel.data(), 14));
  qpos[2] = std::nextafter(1.0, 2.0);
  CHECK_FALSE(envs::rules::ant_healthy(qpos.data(), 15, qvel.data(), 14));
  qpos[2] = 0.5;
  qvel[13] = std::numeric_limits<double>::infinity();
  CHECK_FALSE(envs::rules::ant_healthy(qpos.data(), 15, qvel.data(), 14));
}

TEST_CASE("Ant-v4 x velocity comes from the torso body position, not qpos", "[unit][envs][ant]") {
  auto env = envs::make_env("Ant-v4");
  env->set_reset_noise(false);
  env->reset();
  const auto* m = dynamic_cast<envs::MujocoEnv*>(env.get());
  REQUIRE(m != nullptr);
  const int torso = mj_name2id(m->model(), mjOBJ_BODY, "torso");
  const std::vector<double> a = {0.5, -0.5, 0.25, -0.25, 0.125, -0.125, 1.0, -1.0};
  double sq = 0;
  for (double v : a) sq += v * v;
  for (int t = 0; t < 5; ++t) {
    const double before = m->data()->xpos[3 * torso];
    const auto r = env->step(a);
    const double after = m->data()->xpos[3 * torso];
    CHECK_THAT(r.reward, WithinAbs((after - before) / 0.05 + 1.0 - 0.5 * sq, 1e-12));
  }
  // observation: qpos[2:] then unclipped qvel
  const auto s = env->state();
  const auto& o = env->observation();
  REQUIRE(o.size() == 27);
  for (std::size_t i = 0; i < 13; ++i) CHECK(o[i] == s[i + 2]);
  for (std::size_t i = 0; i < 14; ++i) CHECK(o[13 + i] == s[15 + i]);
}

TEST_CASE("Ant-v4 pays the healthy reward on the terminating step", "[unit][envs][ant]") {
  auto env = envs::make_env("Ant-v4");
  std::vector<double> state(29, 0.0);
  state[2] = 0.95;  // torso z, rising through the 1.0 bound
  state[3] = 1.0;   // identity quaternion
  state[17] = 10.0;
  env->reset_to_state(state);
  const auto* m = dynamic_cast<envs::MujocoEnv*>(env.get());
  REQUIRE(m != nullptr);
  const int torso = mj_name2id(m->model(), mjOBJ_BODY, "torso");
  const double before = m->data()->xpos[3 * torso];
  const auto r = env->step(std::vector<double>(8, 0.0));
  REQUIRE(r.terminated);
  CHECK(env->state()[2] > 1.0);
  CHECK_THAT(r.reward, WithinAbs((m->data()->xpos[3 * torso] - before) / 0.05 + 1.0, 1e-12));
}

TEST_CASE("Ant-v4 reset noise: uniform qpos, Gaussian qvel, quaternion renormalised", "[unit][envs][ant]") {
  const auto samples = testing::reset_noise_samples("Ant-v4", 4000);
  REQUIRE(samples.size() == 29);
  // x, y and the hinges: Uniform(-0.1, 0.1); (z shifts by the same noise; quaternion entries
  // are renormalised by mj_forward on MuJoCo 2.2, so they are not uniform any more)
  for (std::size_t i : {0u, 1u, 2u, 7u, 10u, 14u}) {
    const auto m = testing::moments(samples[i]);
    CHECK(m.min >= -0.1);
    CHECK(m.max < 0.1);
    CHECK_THAT(m.var, WithinAbs(0.04 / 12.0, 0.1 * 0.04 / 12.0));
  }
  for (std::size_t i = 15; i < 29; ++i) {
    const auto m = testing::moments(samples[i]);
    CHECK_THAT(m.mean, WithinAbs(0.0, 4 * 0.1 / std::sqrt(4000.0)));
    CHECK_THAT(m.var, WithinAbs(0.01, 0.1 * 0.01));
    CHECK((m.max > 0.25 || m.min < -0.25));  // unbounded tails (uniform noise would stay in 0.1)
  }
  auto env = envs::make_env("Ant-v4");
  env->seed(7);
  env->reset();
  const auto s = env->state();
  CHECK_THAT(s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6], WithinAbs(1.0, 1e-12));
}
