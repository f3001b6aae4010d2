# Every dependency is a Debian package; a missing one fails configure with the package to install.
# Why each one is here: docs/dependencies.md.

macro(caerl_require package apt_package)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR
      "caerl: dependency '${package}' not found. Install it with:\n"
      "  sudo apt-get install ${apt_package}\n"
      "or run ./scripts/setup.sh, which installs every dependency.")
  endif()
endmacro()

caerl_require(Torch libtorch-dev)
caerl_require(mujoco "libmujoco-dev libqhull-dev")
caerl_require(yaml-cpp libyaml-cpp-dev)
caerl_require(spdlog libspdlog-dev)
caerl_require(CLI11 libcli11-dev)
caerl_require(Threads build-essential)
if(CAERL_BUILD_TESTS)
  caerl_require(Catch2 catch2)
endif()

if(Torch_VERSION AND Torch_VERSION VERSION_LESS 1.13)
  message(FATAL_ERROR "caerl: LibTorch >= 1.13 required, found ${Torch_VERSION} (apt-get install libtorch-dev)")
endif()

# All dependencies are IMPORTED targets, so CMake passes their include directories as -isystem:
# warnings apply to our code only.
