#!/usr/bin/env bash
# The unit tests under AddressSanitizer and UndefinedBehaviorSanitizer (the asan preset: Debug,
# -fsanitize=address,undefined), as CI runs them after the test command. Any report fails the run.
# Leak checking is off: LibTorch's and MuJoCo's process-lifetime singletons are never freed.
#   scripts/check/asan.sh [extra ctest args]
set -euo pipefail
cd "$(dirname "$0")/../.."
./scripts/setup.sh
cmake --preset asan >/dev/null
cmake --build --preset asan -j "${CAERL_JOBS:-$(nproc)}" --target caerl caerl_tests
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:halt_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --preset asan -L unit "$@"
