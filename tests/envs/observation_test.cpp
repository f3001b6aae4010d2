// Observation models: layouts of ENV_SPEC 2.5 and the LSTM-TD3 corruptions.
#include "envs/observation.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "envs/agent_env.h"
#include "envs/registry.h"
#include "support/env_helpers.h"

using namespace caerl;
using Catch::Matchers::WithinAbs;
using envs::ObsModel;

TEST_CASE("position and velocity models select the ENV_SPEC indices", "[unit][envs][obs]") {
  struct Row {
    const char* id;
    int full, pos, vel;
  };
  for (const Row& r : {Row{"Hopper-v4", 11, 5, 6}, Row{"Walker2d-v4", 17, 8, 9}, Row{"Ant-v4", 27, 13, 14},
                       Row{"InvertedPendulum-v4", 4, 2, 2}, Row{"Pendulum-v1", 3, 2, 1}}) {
    INFO(r.id);
    const auto& spec = envs::env_spec(r.id);
    const auto full = ObsModel::parse("full", spec);
    const auto pos = ObsModel::parse("position", spec);
    const auto vel = ObsModel::parse("velocity", spec);
    CHECK(full.dim() == r.full);
    CHECK(pos.dim() == r.pos);
    CHECK(vel.dim() == r.vel);
    for (int i = 0; i < r.pos; ++i) CHECK(pos.indices()[static_cast<std::size_t>(i)] == i);
    for (int i = 0; i < r.vel; ++i) CHECK(vel.indices()[static_cast<std::size_t>(i)] == r.pos + i);

    envs::AgentEnv full_env(envs::make_env(r.id), full, 9);
    envs::AgentEnv pos_env(envs::make_env(r.id), pos, 9);
    const auto o_full = full_env.reset();
    const auto o_pos = pos_env.reset();
    for (int i = 0; i < r.pos; ++i) CHECK(o_pos[static_cast<std::size_t>(i)] == o_full[static_cast<std::size_t>(i)]);
  }
}

TEST_CASE("observation model errors name the spec and the bad part", "[unit][envs][obs]") {
  const auto& spec = envs::env_spec("Hopper-v4");
  CHECK_THROWS_WITH(ObsModel::parse("positon", spec),
                    Catch::Contains("observation model 'positon': unknown base 'positon'; did you mean 'position'?"));
  CHECK_THROWS_WITH(ObsModel::parse("position+nois:0.1", spec),
                    Catch::Contains("unknown corruption 'nois'; did you mean 'noise'?"));
  CHECK_THROWS_WITH(ObsModel::parse("full+flicker", spec), Catch::Contains("'flicker' needs a value"));
  CHECK_THROWS_WITH(ObsModel::parse("full+flicker:1.5", spec),
                    Catch::Contains("flicker probability must be in [0, 1], got 1.5"));
  CHECK_THROWS_WITH(ObsModel::parse("full+noise:-1", spec), Catch::Contains("must be >= 0"));
  CHECK_THROWS_WITH(ObsModel::parse("full+missing:abc", spec), Catch::Contains("expected a number"));
}

TEST_CASE("corruptions have the stated statistics", "[unit][envs][obs]") {
  const auto& spec = envs::env_spec("Walker2d-v4");
  const std::vector<double> full(17, 1.0);
  std::vector<double> out;
  Rng rng(42);
  const int n = 20000;

  SECTION("flicker zeroes the whole observation with probability p") {
    const auto m = ObsModel::parse("full+flicker:0.2", spec);
    int zeroed = 0;
    for (int k = 0; k < n; ++k) {
      m.apply(full, out, rng);
      double sum = 0;
      for (double v : out) sum += v;
      CHECK((sum == 0.0 || sum == 17.0));
      zeroed += sum == 0.0;
    }
    CHECK_THAT(zeroed / double(n), WithinAbs(0.2, 0.015));
  }
  SECTION("missing zeroes each entry independently") {
    const auto m = ObsModel::parse("position+missing:0.1", spec);
    int zeros = 0, all_zero = 0;
    for (int k = 0; k < n; ++k) {
      m.apply(full, out, rng);
      REQUIRE(out.size() == 8);
      int z = 0;
      for (double v : out) z += v == 0.0;
      zeros += z;
      all_zero += z == 8;
    }
    CHECK_THAT(zeros / double(8 * n), WithinAbs(0.1, 0.01));
    CHECK(all_zero < 5);  // independent, not whole-vector
  }
  SECTION("noise adds N(0, sigma^2) to every entry") {
    const auto m = ObsModel::parse("full+noise:0.1", spec);
    std::vector<double> d;
    for (int k = 0; k < n / 17; ++k) {
      m.apply(full, out, rng);
      for (double v : out) d.push_back(v - 1.0);
    }
    const auto mo = testing::moments(d);
    CHECK_THAT(mo.mean, WithinAbs(0.0, 0.005));
    CHECK_THAT(std::sqrt(mo.var), WithinAbs(0.1, 0.005));
  }
  SECTION("corruptions compose in the order written") {
    const auto m = ObsModel::parse("velocity+flicker:1+noise:0.5", spec);
    m.apply(full, out, rng);
    REQUIRE(out.size() == 9);
    int nonzero = 0;
    for (double v : out) nonzero += v != 0.0;
    CHECK(nonzero == 9);  // zeroed first, then noise on top
    const auto m2 = ObsModel::parse("velocity+noise:0.5+flicker:1", spec);
    m2.apply(full, out, rng);
    for (double v : out) CHECK(v == 0.0);
  }
}

TEST_CASE("observation randomness is seeded by the run seed", "[unit][envs][obs]") {
  const auto& spec = envs::env_spec("Hopper-v4");
  auto trace = [&](std::uint64_t seed) {
    envs::AgentEnv env(envs::make_env("Hopper-v4"), ObsModel::parse("position+noise:0.1+missing:0.2", spec), seed);
    std::vector<double> all = env.reset();
    for (int t = 0; t < 20; ++t) {
      env.step(std::vector<double>{0.1, 0.2, 0.3});
      all.insert(all.end(), env.observation().begin(), env.observation().end());
    }
    return all;
  };
  CHECK(trace(1) == trace(1));
  CHECK(trace(1) != trace(2));
}
