// MujocoEnv (src/envs/mujoco_env.cpp): a model must fit its env's spec; MuJoCo's errors throw.
#include "envs/mujoco_env.h"

#include <cstdio>
#include <string>

#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include "core/error.h"
#include "envs/assets.h"
#include "envs/registry.h"
#include "support/temp_dir.h"

using namespace caerl;

namespace {

// the shipped inverted_pendulum.xml with `from` replaced by `to`, written to `path`
void write_model_variant(const std::string& path, const std::string& from, const std::string& to) {
  std::FILE* in = std::fopen(envs::find_asset("inverted_pendulum.xml").c_str(), "r");
  REQUIRE(in != nullptr);
  std::string xml;
  for (int c; (c = std::fgetc(in)) != EOF;) xml.push_back(static_cast<char>(c));
  std::fclose(in);
  const auto at = xml.find(from);
  REQUIRE(at != std::string::npos);
  xml.replace(at, from.size(), to);
  std::FILE* out = std::fopen(path.c_str(), "w");
  REQUIRE(out != nullptr);
  std::fputs(xml.c_str(), out);
  std::fclose(out);
}

}  // namespace

TEST_CASE("a model that does not fit the env's spec is refused, naming the mismatch", "[unit][envs]") {
  const caerl::test::TempDir dir("mujoco_env_test");
  const std::string path = dir.path() + "/model_variant_test.xml";
  const std::string id = "InvertedPendulum-v4";
  // an extra joint: the observation would be written past its end
  write_model_variant(path, "<joint name=\"hinge\"",
                      "<joint name=\"extra\" type=\"hinge\" axis=\"1 0 0\" range=\"-90 90\"/>\n<joint name=\"hinge\"");
  CHECK_THROWS_WITH(envs::make_env_from_model(id, path),
                    Catch::Contains("InvertedPendulum-v4: model '" + path + "' has nq = 3, expected 2"));
  write_model_variant(path, "timestep=\"0.02\"", "timestep=\"0.01\"");
  CHECK_THROWS_WITH(envs::make_env_from_model(id, path),
                    Catch::Contains("gives dt = timestep 0.01 x frame_skip 2 = 0.02, expected 0.04"));
  write_model_variant(path, "ctrlrange=\"-3 3\"", "ctrlrange=\"-2 2\"");
  CHECK_THROWS_WITH(envs::make_env_from_model(id, path),
                    Catch::Contains("actuator 0 has ctrlrange [-2, 2], expected [-3, 3]"));
  // the unmodified model loads
  write_model_variant(path, "ctrlrange=\"-3 3\"", "ctrlrange=\"-3 3\"");
  CHECK_NOTHROW(envs::make_env_from_model(id, path));
}

TEST_CASE("a MuJoCo run-time error throws caerl::Error instead of waiting for Enter", "[unit][envs]") {
  // MuJoCo 2.2's default handler prints and waits for a key; ours must be in place and throw
  envs::install_mujoco_handlers();
  CHECK_THROWS_AS(mju_error("caerl test error"), Error);
  CHECK_THROWS_WITH(mju_error("caerl test error"),
                    Catch::Contains("MuJoCo error") && Catch::Contains("caerl test error"));
  // and an env built afterwards still works
  auto env = envs::make_env("InvertedPendulum-v4");
  env->reset();
  CHECK_NOTHROW(env->step(std::vector<double>{0.0}));
}
