cmake_minimum_required(VERSION 3.25)
project(caerl VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# NDEBUG in every build type: Debian's LibTorch is built with it, and some of its classes change
# layout without it (at::RecordFunction gains a member), so a Debug unit would read LibTorch's
# objects at the wrong offsets. The project's own checks (CAERL_CHECK) do not depend on it.
if(NOT CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  add_compile_definitions(NDEBUG)
endif()

option(CAERL_WERROR "Treat warnings as errors" OFF)
option(CAERL_BUILD_TESTS "Build the Catch2 tests" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(CaerlDependencies)
include(CaerlWarnings)
include(GNUInstallDirs)

add_subdirectory(src)
if(CAERL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# cross-check tools, built on request only (docs/results/learning/README.md):
#   cmake --build --preset release --target env_pipe
add_executable(env_pipe EXCLUDE_FROM_ALL scripts/crosscheck/env_pipe.cpp)
target_link_libraries(env_pipe PRIVATE caerl_core caerl_warnings)
target_include_directories(env_pipe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
