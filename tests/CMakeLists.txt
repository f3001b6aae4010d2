# One Catch2 executable (the main is its own object library), registered with ctest per tag so
# that `ctest -L <label>` selects: unit, parity, behaviour, smoke, slow.
add_library(caerl_test_main OBJECT support/test_main.cpp)
target_link_libraries(caerl_test_main PUBLIC Catch2::Catch2 caerl_core PRIVATE caerl_sanitizers)

add_executable(caerl_tests
  core/rng_test.cpp
  core/strings_test.cpp
  core/read_file_test.cpp
  core/gemm_test.cpp
  core/process_setup_test.cpp
  core/version_test.cpp
  core/stop_signal_test.cpp
  envs/env_spec_test.cpp
  envs/hopper_test.cpp
  envs/walker2d_test.cpp
  envs/ant_test.cpp
  envs/inverted_pendulum_test.cpp
  envs/pendulum_test.cpp
  envs/observation_test.cpp
  envs/registry_test.cpp
  envs/model_parity_test.cpp
  envs/mujoco_env_test.cpp
  config/config_test.cpp
  buffer/replay_buffer_test.cpp
  algos/td3_core_test.cpp
  algos/rmf_test.cpp
  algos/lstm_td3_test.cpp
  algos/registry_test.cpp
  train/trainer_test.cpp
  nets/cae_test.cpp
  nets/flat_test.cpp
  nets/mlp_test.cpp
  nets/kernels/attention_test.cpp
  nets/kernels/lstm_gates_test.cpp
  nets/kernels/rnn_gates_test.cpp
  algos/param_block_test.cpp
  algos/algorithms_behaviour_test.cpp
  sweep/sweep_test.cpp
  bench/update_bench_test.cpp
  report/report_test.cpp
  cli/option_checks_test.cpp
  cli/params_cmd_test.cpp
  render/renderer_test.cpp
)
target_link_libraries(caerl_tests PRIVATE caerl_test_main caerl_gemm_interpose caerl_cli caerl_bench caerl_core mujoco::mujoco Catch2::Catch2
  caerl_warnings caerl_sanitizers)
target_include_directories(caerl_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(caerl_tests PRIVATE
  CAERL_DEFAULT_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/../shared/reference"
  CAERL_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
  CAERL_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/experiments")

# ctest entries: one per tag; the parity entry exits 77 (ctest: skipped) without ../shared
function(caerl_catch_test name tags labels)
  add_test(NAME ${name} COMMAND caerl_tests "${tags}" --order lex)
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" SKIP_RETURN_CODE 77)
endfunction()
caerl_catch_test(unit "[unit]" "unit")
caerl_catch_test(parity "[parity]" "parity")
caerl_catch_test(behaviour "[behaviour]~[slow]" "behaviour")
caerl_catch_test(behaviour_slow "[slow]" "behaviour;slow")
caerl_catch_test(algos_smoke "[smoke]" "smoke")

# every tracked C++ file laid out as .clang-format says
add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check/format.sh)
set_tests_properties(format PROPERTIES LABELS "format;unit")

# the repository's text: every relative link of README.md and docs/ resolves, no machine paths,
# no development history (scripts/check/docs.py)
add_test(NAME docs COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check/docs.py)
set_tests_properties(docs PROPERTIES LABELS "docs;unit")

# CLI smoke tests: the real binary, real files
add_test(NAME cli_smoke
  COMMAND ${CMAKE_COMMAND} -DCAERL=$<TARGET_FILE:caerl> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_smoke
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_smoke.cmake)
set_tests_properties(cli_smoke PROPERTIES LABELS "smoke")

# hostile input and faults: odd files, a huge config, a full disk (tmpfs, root), a sweep killed with kill -9
add_test(NAME hostile_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_input_test.sh $<TARGET_FILE:caerl>
          ${CMAKE_CURRENT_BINARY_DIR}/hostile_input)
set_tests_properties(hostile_input PROPERTIES LABELS "smoke;behaviour" TIMEOUT 600)

# the plotter's statistics and layout (Debian python3-matplotlib; skipped without it)
add_test(NAME plot_curves
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/plot_curves_test.py)
set_tests_properties(plot_curves PROPERTIES LABELS "unit;report" SKIP_RETURN_CODE 77)

# videos through the real binary: frame counts (ffprobe), bad input, Ctrl-C while encoding, no ffmpeg
add_test(NAME video_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render/video_cli_test.sh $<TARGET_FILE:caerl>
          ${CMAKE_CURRENT_BINARY_DIR}/video_cli)
set_tests_properties(video_cli PROPERTIES LABELS "smoke;render" TIMEOUT 600)

# kill -9 mid-run, resume, compare with an uninterrupted run
add_test(NAME resume_after_kill
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train/resume_after_kill.sh $<TARGET_FILE:caerl>
          ${CMAKE_CURRENT_BINARY_DIR}/resume_after_kill)
set_tests_properties(resume_after_kill PROPERTIES LABELS "smoke;slow" TIMEOUT 600)

# SIGTERM mid-update, again and again: every stop clean, the result identical to an uninterrupted run
add_test(NAME interrupt_storm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train/interrupt_storm.sh $<TARGET_FILE:caerl>
          ${CMAKE_CURRENT_BINARY_DIR}/interrupt_storm)
set_tests_properties(interrupt_storm PROPERTIES LABELS "smoke;slow" TIMEOUT 900)

# sweeps: the local backend end to end (failure isolation, resume, SIGINT), and the Slurm backend
# on a real one-node cluster on localhost (installs slurm-wlm and munge; needs root, else skipped)
add_test(NAME local_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/local_sweep_test.sh $<TARGET_FILE:caerl>
          ${CMAKE_CURRENT_BINARY_DIR}/local_sweep ${CMAKE_CURRENT_SOURCE_DIR}/sweep/tiny_sweep.yaml)
set_tests_properties(local_sweep PROPERTIES LABELS "smoke;sweep" TIMEOUT 600)
add_test(NAME slurm_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/slurm_sweep_test.sh $<TARGET_FILE:caerl>
          ${CMAKE_CURRENT_BINARY_DIR}/slurm_sweep ${CMAKE_CURRENT_SOURCE_DIR}/sweep/tiny_sweep.yaml)
set_tests_properties(slurm_sweep PROPERTIES LABELS "slurm;sweep" SKIP_RETURN_CODE 77 TIMEOUT 900
  RUN_SERIAL TRUE)
