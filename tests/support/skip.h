// Catch2 v2 has no SKIP: a test that cannot run says so with WARN and exits the process with 77,
// which ctest reports as "Skipped" (SKIP_RETURN_CODE) - visible, never a silent pass.
#pragma once

#include <cstdlib>
#include <string>

#include <catch2/catch.hpp>

#define CAERL_SKIP(reason)         \
  do {                             \
    WARN("SKIPPED: " << (reason)); \
    std::exit(77);                 \
  } while (false)
