// core/version: the source commit compiled into the binary (cmake/version.cmake).
#include "core/version.h"

#include <regex>
#include <string>

#include <catch2/catch.hpp>

TEST_CASE("build_commit names the source commit: an abbreviated hash, maybe -dirty, or unknown", "[unit][core]") {
  const std::string commit = caerl::build_commit();
  INFO("build_commit() = '" << commit << "'");
  CHECK((commit == "unknown" || std::regex_match(commit, std::regex("[0-9a-f]{7,40}(-dirty)?"))));
}
