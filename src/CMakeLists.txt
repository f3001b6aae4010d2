# The paper's reference values (report/paper_reference.yaml), compiled into the core library as a
# string; editing the YAML re-runs this step.
file(READ report/paper_reference.yaml CAERL_PAPER_REFERENCE_YAML)
configure_file(report/paper_reference.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_reference.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS report/paper_reference.yaml)

# The source commit, caerl::build_commit() (core/version.h): regenerated at every build, rewritten
# only when the commit (or the tree's dirty state) changes.
set(CAERL_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(caerl_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CAERL_VERSION_CPP} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CAERL_VERSION_CPP}
  COMMENT "caerl: the source commit"
  VERBATIM)

# caerl_core: everything but the CLI, compiled once, linked by `caerl` and the tests.
add_library(caerl_core STATIC
  ${CAERL_VERSION_CPP}
  core/strings.cpp
  core/read_file.cpp
  core/gemm.cpp
  core/process_setup.cpp
  core/stop_signal.cpp
  envs/env.cpp
  envs/mujoco_env.cpp
  envs/hopper.cpp
  envs/walker2d.cpp
  envs/ant.cpp
  envs/inverted_pendulum.cpp
  envs/pendulum.cpp
  envs/observation.cpp
  envs/agent_env.cpp
  envs/assets.cpp
  envs/registry.cpp
  render/renderer.cpp
  render/video_writer.cpp
  render/env_video.cpp
  config/checks.cpp
  config/schema.cpp
  config/algo_traits.cpp
  config/compose.cpp
  config/yaml_reader.cpp
  config/yaml_writer.cpp
  buffer/replay_buffer.cpp
  train/checkpoint.cpp
  train/run_dir.cpp
  train/evaluator.cpp
  train/trainer.cpp
  train/run_lock.cpp
  sweep/sweep.cpp
  sweep/status.cpp
  sweep/local.cpp
  sweep/slurm.cpp
  report/paper.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_reference.cpp
  report/collect.cpp
  report/model.cpp
  report/render.cpp
  report/report.cpp
  # the kernel layer: torch-free, raw pointers (nets/kernels/)
  nets/kernels/attention.cpp
  nets/kernels/lstm_gates.cpp
  nets/kernels/rnn_gates.cpp
  # torch translation units (keep them few: ~15 s each to compile)
  nets/mlp.cpp
  nets/flat.cpp
  algos/param_block.cpp
  algos/td3_learner.cpp
  algos/td3_core.cpp
  algos/twin_executor.cpp
  algos/td3.cpp
  algos/fw_td3.cpp
  nets/lstm_td3.cpp
  algos/lstm_td3.cpp
  nets/cae.cpp
  algos/cae_td3.cpp
  algos/cae_td3_fo.cpp
  nets/rmf.cpp
  algos/rmf.cpp
  algos/registry.cpp
  algos/torch_runtime.cpp
)
add_dependencies(caerl_core caerl_version)
target_include_directories(caerl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(caerl_core PRIVATE
  CAERL_SOURCE_ASSET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/envs/assets")
target_link_libraries(caerl_core
  PUBLIC spdlog::spdlog
  PUBLIC torch
  PRIVATE mujoco::mujoco yaml-cpp Threads::Threads caerl_warnings caerl_sanitizers
  PUBLIC ${CMAKE_DL_LIBS})
# The process-wide choices, opted into by executables (the caerl binary and the tests), never by
# the library: core/gemm_interpose.cpp defines and exports the BLAS symbol sgemm_ that LibTorch
# calls for every float matrix product, so that they reach core/gemm.h's backend choice.
add_library(caerl_gemm_interpose OBJECT core/gemm_interpose.cpp)
target_link_libraries(caerl_gemm_interpose PRIVATE caerl_warnings caerl_sanitizers)
target_include_directories(caerl_gemm_interpose PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_options(caerl_gemm_interpose INTERFACE "LINKER:--export-dynamic-symbol=sgemm_")

# the benchmarks (`caerl bench`): a library of their own on top of the core, linked by the
# subcommands and the tests
add_library(caerl_bench STATIC bench/env_bench.cpp bench/update_bench.cpp bench/buffer_bench.cpp
  bench/module_bench.cpp bench/render_bench.cpp)
target_link_libraries(caerl_bench PUBLIC caerl_core PRIVATE mujoco::mujoco caerl_warnings caerl_sanitizers)

# the subcommands (cli/*.cpp but main), compiled once: linked by `caerl` and by the tests that
# check the real option wiring
add_library(caerl_cli STATIC cli/video_options.cpp cli/rollout.cpp cli/bench.cpp cli/train_cmd.cpp cli/params_cmd.cpp
  cli/config_cmd.cpp cli/sweep_cmd.cpp cli/report_cmd.cpp)
target_link_libraries(caerl_cli PUBLIC caerl_core caerl_bench CLI11::CLI11 PRIVATE caerl_warnings caerl_sanitizers)
target_compile_definitions(caerl_cli PRIVATE CAERL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CAERL_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}")

add_executable(caerl cli/main.cpp)
target_link_libraries(caerl PRIVATE caerl_cli caerl_gemm_interpose caerl_warnings caerl_sanitizers)

install(TARGETS caerl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY envs/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/caerl/assets FILES_MATCHING PATTERN "*.xml")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/report/plot_curves.py ${PROJECT_SOURCE_DIR}/scripts/report/plot_attention.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/caerl/scripts)
