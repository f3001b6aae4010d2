// Pendulum-v1 against ENV_SPEC 3 and 7.
#include <cmath>

#include <catch2/catch.hpp>

#include "envs/agent_env.h"
#include "support/env_helpers.h"

using namespace caerl;
using Catch::Matchers::WithinAbs;

TEST_CASE("Pendulum-v1 reproduces the ENV_SPEC regression numbers", "[unit][envs][pendulum]") {
  auto env = envs::make_env("Pendulum-v1");
  env->reset_to_state({1.0, 0.0});
  double ret = 0;
  envs::StepResult r;
  for (int t = 0; t < 200; ++t) {
    const double u = 2.0 * std::sin(0.1 * t);
    r = env->step(&u, 1);
    if (t == 0) {
      CHECK_THAT(r.reward, WithinAbs(-1.0, 1e-10));
      const auto& o = env->observation();
      CHECK_THAT(o[0], WithinAbs(0.5134850, 5e-8));
      CHECK_THAT(o[1], WithinAbs(0.8580986, 5e-8));
      CHECK_THAT(o[2], WithinAbs(0.6311032, 5e-8));
    }
    ret += r.reward;
    REQUIRE_FALSE(r.terminated);
    REQUIRE(r.truncated == (t == 199));
  }
  const auto& o = env->observation();
  // Gymnasium's float32 observation, to the digits printed in ENV_SPEC
  CHECK_THAT(o[0], WithinAbs(-0.3555700, 5e-8));
  CHECK_THAT(o[1], WithinAbs(-0.9346496, 5e-8));
  CHECK_THAT(o[2], WithinAbs(-6.0200815, 5e-7));
  CHECK(static_cast<double>(static_cast<float>(o[2])) == o[2]);  // float32-representable
  CHECK_THAT(ret, WithinAbs(-1153.9615360576, 1e-8));
}

TEST_CASE("Pendulum-v1 clips the torque, then the velocity, before integrating the angle", "[unit][envs][pendulum]") {
  auto env = envs::make_env("Pendulum-v1");
  // torque 5 is clipped to 2: the cost uses the clipped torque
  env->reset_to_state({0.5, 0.0});
  const double u = 5.0;
  auto r = env->step(&u, 1);
  CHECK_THAT(r.reward, WithinAbs(-(0.25 + 0.001 * 4.0), 1e-12));
  // a velocity that would exceed 8 is clipped, and the angle moves by the clipped velocity
  env->reset_to_state({1.0, 7.9});
  const double zero = 0.0;
  env->step(&zero, 1);
  const auto s = env->state();
  CHECK(s[1] == 8.0);
  CHECK_THAT(s[0], WithinAbs(1.0 + 8.0 * 0.05, 1e-15));
  // the angle cost wraps to [-pi, pi): theta = 2 pi + 0.1 costs like 0.1
  env->reset_to_state({2 * M_PI + 0.1, 0.0});
  r = env->step(&zero, 1);
  CHECK_THAT(r.reward, WithinAbs(-0.01, 1e-12));
  env->reset_to_state({-2 * M_PI - 0.1, 0.0});
  r = env->step(&zero, 1);
  CHECK_THAT(r.reward, WithinAbs(-0.01, 1e-12));
}

TEST_CASE("Pendulum-v1 truncates at 200 steps and never terminates", "[unit][envs][pendulum]") {
  auto env = envs::make_env("Pendulum-v1");
  env->seed(3);
  env->reset();
  const double u = 0.0;
  for (int t = 1; t <= 200; ++t) {
    const auto r = env->step(&u, 1);
    CHECK_FALSE(r.terminated);
    CHECK(r.truncated == (t == 200));
  }
  CHECK_THROWS_WITH(env->step(&u, 1), Catch::Contains("after the episode ended"));
}

TEST_CASE("Pendulum-v1 resets uniformly over theta in [-pi, pi) and theta_dot in [-1, 1)", "[unit][envs][pendulum]") {
  auto env = envs::make_env("Pendulum-v1");
  env->seed(11);
  std::vector<double> th, thd;
  for (int k = 0; k < 5000; ++k) {
    env->reset();
    th.push_back(env->state()[0]);
    thd.push_back(env->state()[1]);
  }
  const auto a = testing::moments(th);
  const auto b = testing::moments(thd);
  CHECK(a.min >= -M_PI);
  CHECK(a.max < M_PI);
  CHECK(a.max > 3.1);
  CHECK_THAT(a.var, WithinAbs(M_PI * M_PI / 3.0, 0.1 * M_PI * M_PI / 3.0));
  CHECK(b.min >= -1.0);
  CHECK(b.max < 1.0);
  CHECK_THAT(b.var, WithinAbs(1.0 / 3.0, 0.1 / 3.0));
}
