#!/usr/bin/env bash
# Configures and builds the release preset (RelWithDebInfo) after making sure dependencies exist.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "${CAERL_JOBS:-$(nproc)}"
