// Checks for command-line options that say what they expect. CLI11's own PositiveNumber and
// NonNegativeNumber print their bounds with std::to_string, so the open upper bound reads as a
// 309-digit number, and CLI::Range lets NaN through (every comparison with NaN is false):
//   --episodes: expected a positive integer, got 0
//   --final-fraction: expected a number in [0.01, 1], got nan
//   --algo: unknown value 'td4'; did you mean 'td3'? known: td3, fw_td3, ...
// Header-only (CLI11 is header-only too); the tests use it directly.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "config/checks.h"
#include "core/strings.h"

namespace caerl::cli {

namespace checks_detail {

// "0.01", "1", "1e+20": the shortest %g spelling that reads back
inline std::string bound_text(double v) {
  char buf[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// an integer check: `ok(v)` on the parsed value, `expected` in the message. Decimal digits only,
// at most `max`: 1e9 by default, since every count of the command line (episodes, steps,
// updates) is an int inside. CLI11 converts with strtoll(s, 0), which reads 0x10 as 16 and 010
// as octal 8 (and a check cannot rewrite the text it converts), so a leading 0 is refused
template <class Ok>
CLI::Validator integer_check(Ok ok, const std::string& expected, const std::string& name,
                             std::int64_t max = 1'000'000'000) {
  return CLI::Validator(
      [ok, expected, max](std::string& s) -> std::string {
        const std::size_t first = !s.empty() && (s[0] == '-' || s[0] == '+') ? 1 : 0;  // after a sign
        const bool digits = s.size() > first && s.find_first_not_of("0123456789", first) == std::string::npos;
        errno = 0;
        const std::int64_t v = digits ? std::strtoll(s.c_str(), nullptr, 10) : 0;
        const bool overflow = errno == ERANGE;
        const std::string plain = "expected " + expected + ", got " + s;
        const std::string up_to = "expected " + expected + " up to " + std::to_string(max) + ", got " + s;
        if (!digits) return plain;
        if (s.size() > first + 1 && s[first] == '0') return plain + " (a leading 0 would read as octal)";
        if (overflow) return s[0] == '-' ? plain : up_to;
        if (!ok(v)) return plain;
        return v > max ? up_to : "";
      },
      name, name);
}

}  // namespace checks_detail

// an integer >= 1
inline CLI::Validator positive_integer() {
  return checks_detail::integer_check([](std::int64_t v) { return v >= 1; }, "a positive integer", "POSITIVE");
}

// an integer >= 0
inline CLI::Validator non_negative_integer() {
  return checks_detail::integer_check([](std::int64_t v) { return v >= 0; }, "an integer >= 0", "NONNEGATIVE");
}

// a seed: an integer in [0, 2^63 - 1], the range of the config's `seed`
inline CLI::Validator seed_integer() {
  return checks_detail::integer_check([](std::int64_t v) { return v >= 0; }, "an integer >= 0", "SEED",
                                      std::numeric_limits<std::int64_t>::max());
}

// a finite number > 0 (NaN and inf rejected)
inline CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        double v = 0.0;
        if (!is_decimal_number(s) || !parse_double(s, v) || !std::isfinite(v) || v <= 0.0) {
          return "expected a finite number > 0, got " + printable(s);
        }
        return "";
      },
      "POSITIVE", "POSITIVE");
}

// a finite number in [lo, hi] (NaN rejected)
inline CLI::Validator number_in(double lo, double hi) {
  const std::string range = "[" + checks_detail::bound_text(lo) + ", " + checks_detail::bound_text(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& s) -> std::string {
        double v = 0.0;
        if (!is_decimal_number(s) || !parse_double(s, v) || !std::isfinite(v) || v < lo || v > hi) {
          return "expected a number in " + range + ", got " + printable(s);
        }
        return "";
      },
      "in " + range, "RANGE");
}

// one of `ids` (an algorithm or env id), with the nearest one suggested
inline CLI::Validator one_of(std::vector<std::string> ids) {
  return CLI::Validator(
      [ids](std::string& s) -> std::string {
        for (const auto& id : ids) {
          if (s == id) return "";
        }
        return "unknown value '" + s + "'; " + did_you_mean(s, ids);
      },
      "", "ONE_OF");
}

// an observation model (full|position|velocity[+flicker:P][+noise:S][+missing:P]), checked as
// env.obs is in a config file, so the error names the option rather than a --set
inline CLI::Validator observation_model() {
  return CLI::Validator([](std::string& s) { return config::observation_model()(s); }, "", "OBS_MODEL");
}

// a path: not empty (an empty --out would mean "the default" to some code paths and "." to others)
inline CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& s) -> std::string { return s.empty() ? "expected a path, got an empty string" : ""; }, "",
      "PATH");
}

}  // namespace caerl::cli
