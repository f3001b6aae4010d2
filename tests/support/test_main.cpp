// The test main, compiled once: installs the MuJoCo handlers (never the default one that waits for
// Enter), keeps freed memory as caerl does, and quiets logging below warnings.
#define CATCH_CONFIG_RUNNER
#include <cstdio>
#include <exception>

#include <catch2/catch.hpp>
#include <spdlog/spdlog.h>

#include "core/gemm.h"
#include "core/process_setup.h"
#include "envs/mujoco_env.h"

int main(int argc, char* argv[]) {
  caerl::keep_freed_memory();  // as caerl does
  caerl::envs::install_mujoco_handlers();
  try {
    caerl::gemm::check_environment();  // as caerl does: an unusable CAERL_GEMM is an error
  } catch (const std::exception& e) {
    std::fprintf(stderr, "caerl_tests: %s\n", e.what());
    return 2;
  }
  spdlog::set_level(spdlog::level::warn);
  return Catch::Session().run(argc, argv);
}
