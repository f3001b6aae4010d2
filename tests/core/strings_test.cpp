#include "core/strings.h"

#include <cmath>

#include <catch2/catch.hpp>

using namespace caerl;

TEST_CASE("nearest suggests close candidates only", "[unit][core]") {
  const std::vector<std::string> keys = {"batch_size", "total_steps", "start_steps"};
  CHECK(nearest("batchsize", keys) == "batch_size");
  CHECK(nearest("total_step", keys) == "total_steps");
  CHECK(nearest("xyz", keys).empty());
  CHECK(edit_distance("kitten", "sitting") == 3);
  CHECK(split("a,,b", ',') == std::vector<std::string>{"a", "", "b"});
  CHECK(trim("  x y \n") == "x y");
}

TEST_CASE("one number grammar: decimal only, no hex floats, no spaces", "[unit][core]") {
  for (const std::string ok : {"1", "-0.5", "+.5", "2.", "1e-3", "-1E+9"}) {
    CAPTURE(ok);
    CHECK(is_decimal_number(ok));
    double v = 0.0;
    CHECK(parse_double(ok, v));
  }
  for (const std::string bad : {"0x0.8", "0x10", "1e", ".", "-", " 1", "1 ", "1_000", "0x1p-1", ""}) {
    CAPTURE(bad);
    CHECK_FALSE(is_decimal_number(bad));
    double v = 0.0;
    CHECK_FALSE(parse_double(bad, v));
  }
  double v = 0.0;
  CHECK(parse_double("nan", v));  // read, for callers that name non-finite values
  CHECK(std::isnan(v));
  CHECK(parse_double("-inf", v));
  CHECK(v < 0);
  CHECK_FALSE(parse_double("nanx", v));
}

TEST_CASE("printable escapes what a terminal would act on", "[unit][core]") {
  CHECK(printable("a,b 1.5") == "a,b 1.5");
  CHECK(printable("\x1b[31mred\x07") == "\\x1b[31mred\\x07");
  CHECK(printable(std::string("a\0b", 3)) == "a\\x00b");
  CHECK(printable(std::string(100, 'x'), 10) == "xxxxxxxxxx...");
}
