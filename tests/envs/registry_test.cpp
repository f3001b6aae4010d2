#include "envs/registry.h"

#include <cstdlib>

#include <catch2/catch.hpp>

#include "envs/assets.h"

using namespace caerl;

TEST_CASE("the registry lists Gymnasium's ids verbatim", "[unit][envs]") {
  const std::vector<std::string> gym = {"Hopper-v4", "Walker2d-v4", "Ant-v4", "InvertedPendulum-v4", "Pendulum-v1"};
  const auto ids = envs::env_ids();  // (test toys may be registered after these)
  REQUIRE(ids.size() >= gym.size());
  CHECK(std::vector<std::string>(ids.begin(), ids.begin() + 5) == gym);
  for (const auto& id : gym) {
    auto env = envs::make_env(id);
    CHECK(env->id() == id);
    CHECK(env->reset().size() == static_cast<std::size_t>(env->spec().obs_dim));
  }
}

TEST_CASE("an unknown env id lists the known ones", "[unit][envs]") {
  CHECK_THROWS_WITH(envs::make_env("hopper-v4"),
                    Catch::Contains("unknown env id 'hopper-v4'; did you mean 'Hopper-v4'?") &&
                        Catch::Contains("known: Hopper-v4, Walker2d-v4, Ant-v4, InvertedPendulum-v4, Pendulum-v1"));
  CHECK_THROWS_WITH(envs::register_env(envs::env_spec("Ant-v4"), nullptr), Catch::Contains("exists already"));
  CHECK_THROWS_WITH(envs::make_env("Humanoid-v4"), Catch::Contains("known: Hopper-v4"));
}

TEST_CASE("a missing asset names the path tried", "[unit][envs]") {
  envs::EnvOptions o;
  o.asset_dir = "/nonexistent/assets";
  CHECK_THROWS_WITH(envs::make_env("Ant-v4", o), Catch::Contains("asset 'ant.xml' not found; tried:") &&
                                                     Catch::Contains("/nonexistent/assets/ant.xml"));
  // Pendulum has no asset
  CHECK_NOTHROW(envs::make_env("Pendulum-v1", o));
  ::setenv("CAERL_ASSETS", "/also/missing", 1);
  CHECK_THROWS_WITH(envs::make_env("Hopper-v4"), Catch::Contains("/also/missing/hopper.xml"));
  ::unsetenv("CAERL_ASSETS");
  CHECK_NOTHROW(envs::make_env("Hopper-v4"));
}

TEST_CASE("a broken model file is a clear error, not a hang", "[unit][envs]") {
  const std::string path = "broken_model_test.xml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("<mujoco><worldbody><body><geom type='nosuchtype'/></body></worldbody></mujoco>", f);
    std::fclose(f);
  }
  CHECK_THROWS_WITH(envs::make_env_from_model("Hopper-v4", path),
                    Catch::Contains("loading MuJoCo model 'broken_model_test.xml'"));
  std::remove(path.c_str());
}
