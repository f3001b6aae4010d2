#!/usr/bin/env bash
# The main job (README): set-up, release build, then the quickstart experiment: CAE-TD3 against
# FW-TD3 on Pendulum-v1 with position-only observations, 2 seeds each, 20,000 steps per run,
# two runs at a time (~7 minutes on 2 cores once built), then the report: the results table is printed and
# the learning-curve plot written. Re-running skips finished runs and resumes interrupted ones.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
caerl=build/release/src/caerl
$caerl sweep experiments/quickstart.yaml --out runs/quickstart
$caerl report runs/quickstart --out runs/quickstart/report
echo "full report: runs/quickstart/report/results.md (protocol, cost table, every run)"
if [[ -f runs/quickstart/report/curves_position.png ]]; then
  echo "learning curves: runs/quickstart/report/curves_position.png (and .pdf)"
fi
