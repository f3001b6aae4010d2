// `caerl params` (cli/params_cmd.cpp): an unknown --algo blames --algo; a --set that changes the
// algorithm, env or observation a row is labelled with is an error naming the --set and the
// option it conflicts with.
#include <algorithm>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <catch2/catch.hpp>

#include "cli/commands.h"
#include "core/error.h"

using namespace caerl;

namespace {

// runs `caerl params ARGS...` and returns the error message, "" when it succeeds
std::string params_error(std::vector<std::string> args) {
  CLI::App app;
  cli::add_params_command(app);
  args.insert(args.begin(), "params");
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("params: an unknown --algo or --env is blamed on that option", "[unit][cli]") {
  const std::string e = params_error({"--env", "Pendulum-v1", "--algo", "td4"});
  CHECK_THAT(e, Catch::StartsWith("--algo: unknown value 'td4'; did you mean 'td3'? known: td3, "));
  CHECK_THAT(e, !Catch::Contains("--set"));
  CHECK_THAT(params_error({"--env", "Pendulum-v2"}),
             Catch::StartsWith("--env: unknown value 'Pendulum-v2'; did you mean 'Pendulum-v1'?"));
}

TEST_CASE("params: a --set changing the algorithm, env or observation conflicts with the options", "[unit][cli]") {
  CHECK(params_error({"--env", "Pendulum-v1", "--algo", "td3", "--set", "env.id=Hopper-v4"}) ==
        "--set env.id=Hopper-v4: env.id Hopper-v4 conflicts with --env Pendulum-v1; choose it with "
        "--env Hopper-v4 "
        "instead");
  // --env not given: its default is named as such
  CHECK(params_error({"--algo", "td3", "--set", "env.id=Pendulum-v1"}) ==
        "--set env.id=Pendulum-v1: env.id Pendulum-v1 conflicts with --env Hopper-v4 (the "
        "default); choose it with "
        "--env Pendulum-v1 instead");
  CHECK(params_error({"--env", "Pendulum-v1", "--algo", "td3", "--set", "env.obs=full"}) ==
        "--set env.obs=full: env.obs full conflicts with --obs position (the default); choose it "
        "with --obs full "
        "instead");
  CHECK(params_error({"--env", "Pendulum-v1", "--algo", "td3", "--set", "algo.name=rmf"}) ==
        "--set algo.name=rmf: algo.name rmf conflicts with --algo td3; choose the algorithm with "
        "--algo only");
  // through the section's map
  CHECK(params_error({"--env", "Pendulum-v1", "--algo", "td3", "--set", "algo={name: rmf}"}) ==
        "--set algo={name: rmf}: algo.name rmf conflicts with --algo td3; choose the algorithm "
        "with --algo only");
  // without --algo every algorithm is listed: the --set cannot pick one
  CHECK(params_error({"--env", "Pendulum-v1", "--set", "algo.name=rmf"}) ==
        "--set algo.name=rmf: algo.name rmf: choose the algorithm with --algo rmf (without --algo, "
        "params lists "
        "every algorithm)");
}

TEST_CASE("params: a --set repeating the options' values, or tuning the algorithm, is fine", "[unit][cli]") {
  CHECK(params_error({"--env", "Pendulum-v1", "--algo", "td3", "--set", "env.id=Pendulum-v1", "--set", "algo.name=td3",
                      "--set", "algo.hidden=[32, 32]"}) == "");
}
