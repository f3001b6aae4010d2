#!/usr/bin/env bash
# The main job (README): set-up, release build, then a short real run. Until training lands this is
# an environment smoke run: a position-only Hopper-v4 rollout and the env-step benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
caerl=build/release/src/caerl
mkdir -p runs/smoke
$caerl envs
$caerl rollout --env Hopper-v4 --obs position --policy random --seed 0 --episodes 5 \
  --out runs/smoke/hopper_position_random.csv
echo "rollout: $(($(wc -l < runs/smoke/hopper_position_random.csv) - 1)) steps written to runs/smoke/hopper_position_random.csv"
$caerl bench env --steps 20000 --rounds 5
