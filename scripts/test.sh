#!/usr/bin/env bash
# The test command (README, CI): set-up, build, then every ctest entry. Extra arguments go to ctest,
# e.g. ./scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
ctest --preset release "$@"
