#include "core/strings.h"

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
