// The command-line option checks (cli/option_checks.h): readable messages (no 309-digit bound),
// NaN and inf rejected; and their use by `caerl bench` and `caerl report`.
#include "cli/option_checks.h"

#include <algorithm>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <catch2/catch.hpp>

#include "cli/commands.h"

using namespace caerl;

namespace {

// parses `args` (no program name) and returns the error message, "" when it parses
std::string parse_error(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

// one option checked by `check`, given `value`
std::string check_value(const CLI::Validator& check, const std::string& value) {
  CLI::App app;
  std::string v;
  app.add_option("--x", v)->check(check);
  return parse_error(app, {"--x=" + value});  // "=": "-inf" would read as a short option
}

}  // namespace

TEST_CASE("option checks: integers", "[unit][cli]") {
  CHECK(check_value(cli::positive_integer(), "0") == "--x: expected a positive integer, got 0");
  CHECK(check_value(cli::positive_integer(), "-3") == "--x: expected a positive integer, got -3");
  CHECK(check_value(cli::positive_integer(), "1.5") == "--x: expected a positive integer, got 1.5");
  CHECK(check_value(cli::positive_integer(), "abc") == "--x: expected a positive integer, got abc");
  CHECK(check_value(cli::positive_integer(), "nan") == "--x: expected a positive integer, got nan");
  CHECK(check_value(cli::positive_integer(), "1") == "");
  CHECK(check_value(cli::positive_integer(), "256") == "");
  CHECK(check_value(cli::non_negative_integer(), "-1") == "--x: expected an integer >= 0, got -1");
  CHECK(check_value(cli::non_negative_integer(), "0") == "");
  // decimal only, and within the int every count is held in
  CHECK(check_value(cli::positive_integer(), "0x10") == "--x: expected a positive integer, got 0x10");
  CHECK(check_value(cli::positive_integer(), "1e3") == "--x: expected a positive integer, got 1e3");
  CHECK(check_value(cli::positive_integer(), "99999999999999999999") ==
        "--x: expected a positive integer up to 1000000000, got 99999999999999999999");
  CHECK(check_value(cli::positive_integer(), "-99999999999999999999") ==
        "--x: expected a positive integer, got -99999999999999999999");
  CHECK(check_value(cli::positive_integer(), "123456789012345678901") ==
        "--x: expected a positive integer up to 1000000000, got 123456789012345678901");
  CHECK(check_value(cli::positive_integer(), "010") ==
        "--x: expected a positive integer, got 010 (a leading 0 would "
        "read as octal)");
  CHECK(check_value(cli::non_negative_integer(), "0") == "");
  CHECK(check_value(cli::positive_integer(), "3000000000") ==
        "--x: expected a positive integer up to 1000000000, got 3000000000");
  CHECK(check_value(cli::positive_integer(), "1000000000") == "");
  CHECK(check_value(cli::positive_integer(), "+7") == "");
  CHECK(check_value(cli::positive_integer(), "-") == "--x: expected a positive integer, got -");
  // seeds take the config's whole range, [0, 2^63 - 1]
  CHECK(check_value(cli::seed_integer(), "9223372036854775807") == "");
  CHECK(check_value(cli::seed_integer(), "3000000000") == "");
  CHECK(check_value(cli::seed_integer(), "9223372036854775808") ==
        "--x: expected an integer >= 0 up to 9223372036854775807, got 9223372036854775808");
  CHECK(check_value(cli::seed_integer(), "-1") == "--x: expected an integer >= 0, got -1");
}

TEST_CASE("option checks: numbers, NaN and inf rejected", "[unit][cli]") {
  for (const char* bad : {"0", "-1", "nan", "NaN", "inf", "-inf", "1e999", "x"}) {
    INFO(bad);
    CHECK(check_value(cli::positive_number(), bad) == std::string("--x: expected a finite number > 0, got ") + bad);
  }
  CHECK(check_value(cli::positive_number(), "1e-3") == "");
  for (const char* bad : {"nan", "inf", "-inf", "0", "0.001", "1.5", "x"}) {
    INFO(bad);
    CHECK(check_value(cli::number_in(0.01, 1.0), bad) ==
          std::string("--x: expected a number in [0.01, 1], got ") + bad);
  }
  CHECK(check_value(cli::number_in(0.01, 1.0), "0.01") == "");
  CHECK(check_value(cli::number_in(0.01, 1.0), "1") == "");
  CHECK(check_value(cli::number_in(0.01, 1.0), "0.2") == "");
}

TEST_CASE("option checks: one of a list of ids, with a suggestion", "[unit][cli]") {
  const auto check = cli::one_of({"td3", "fw_td3", "rmf"});
  CHECK(check_value(check, "td4") == "--x: unknown value 'td4'; did you mean 'td3'? known: td3, fw_td3, rmf");
  CHECK(check_value(check, "rmf") == "");
}

TEST_CASE("bench: --batch, --updates, --rounds, --steps must be positive; --algo and --env known", "[unit][cli]") {
  const auto bench_error = [](std::vector<std::string> args) {
    CLI::App app;
    cli::add_bench_command(app);
    args.insert(args.begin(), "bench");
    return parse_error(app, args);
  };
  CHECK(bench_error({"update", "--batch", "0"}) == "--batch: expected a positive integer, got 0");
  CHECK(bench_error({"update", "--batch", "-3"}) == "--batch: expected a positive integer, got -3");
  CHECK(bench_error({"update", "--updates", "0"}) == "--updates: expected a positive integer, got 0");
  CHECK(bench_error({"update", "--rounds", "-1"}) == "--rounds: expected a positive integer, got -1");
  CHECK(bench_error({"env", "--steps", "0"}) == "--steps: expected a positive integer, got 0");
  CHECK(bench_error({"env", "--rounds", "0"}) == "--rounds: expected a positive integer, got 0");
  CHECK(bench_error({"buffer", "--steps", "-5"}) == "--steps: expected a positive integer, got -5");
  CHECK_THAT(bench_error({"update", "--algo", "td4"}),
             Catch::StartsWith("--algo: unknown value 'td4'; did you mean 'td3'? known: "));
  CHECK_THAT(bench_error({"update", "--env", "Pendulum-v2"}),
             Catch::StartsWith("--env: unknown value 'Pendulum-v2'; did you mean 'Pendulum-v1'? known: "));
  CHECK_THAT(bench_error({"env", "--env", "Foo-v1"}), Catch::StartsWith("--env: unknown value 'Foo-v1'"));
}

TEST_CASE("report: --final-fraction must be a finite number in [0.01, 1], --smooth a positive integer", "[unit][cli]") {
  const auto report_error = [](const std::vector<std::string>& flags) {
    CLI::App app;
    cli::add_report_command(app);
    std::vector<std::string> args = {"report", "no_such_dir"};
    args.insert(args.end(), flags.begin(), flags.end());
    return parse_error(app, args);
  };
  for (const char* bad : {"nan", "inf", "0", "1.5", "-0.2"}) {
    INFO(bad);
    CHECK(report_error({"--final-fraction", bad}) ==
          std::string("--final-fraction: expected a number in [0.01, 1], got ") + bad);
  }
  CHECK(report_error({"--smooth", "0"}) == "--smooth: expected a positive integer, got 0");
}

TEST_CASE("option checks: observation models, and the commands that take --obs", "[unit][cli]") {
  CHECK(check_value(cli::observation_model(), "position+noise:0.1") == "");
  CHECK(check_value(cli::observation_model(), "xx").rfind("--x: unknown base 'xx'", 0) == 0);
  // named after the option, not after a --set the user never typed
  const std::vector<std::vector<std::string>> commands = {{"params", "--obs", "full+bad"},
                                                          {"rollout", "--env", "Hopper-v4", "--obs", "full+bad"},
                                                          {"bench", "update", "--obs", "full+bad"}};
  for (const auto& args : commands) {
    CAPTURE(args[0]);
    CLI::App app;
    cli::add_params_command(app);
    cli::add_rollout_command(app);
    cli::add_bench_command(app);
    CHECK(parse_error(app, args).rfind("--obs: ", 0) == 0);
  }
}
