// The test main, compiled once: installs the MuJoCo handlers (never the default one that waits for
// Enter) and quiets logging below warnings.
#define CATCH_CONFIG_RUNNER
#include <spdlog/spdlog.h>

#include <catch2/catch.hpp>

#include "envs/mujoco_env.h"

int main(int argc, char* argv[]) {
  caerl::envs::install_mujoco_handlers();
  spdlog::set_level(spdlog::level::warn);
  return Catch::Session().run(argc, argv);
}
