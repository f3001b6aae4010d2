#!/usr/bin/env bash
# The main job (README): set-up, release build, then a short real experiment: TD3 on Pendulum-v1
# (full observation, 20,000 steps, ~2-3 minutes on 2 cores), evaluated from its checkpoint, plus
# an environment smoke run and the env-step benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
caerl=build/release/src/caerl
$caerl envs
$caerl train experiments/benchmarks/td3_pendulum_full.yaml --out runs/main/td3_pendulum
$caerl eval runs/main/td3_pendulum --episodes 10
echo "metrics: runs/main/td3_pendulum/metrics.csv, log: runs/main/td3_pendulum/log.txt"
mkdir -p runs/smoke
$caerl rollout --env Hopper-v4 --obs position --policy random --seed 0 --episodes 5 \
  --out runs/smoke/hopper_position_random.csv
echo "rollout: $(($(wc -l < runs/smoke/hopper_position_random.csv) - 1)) steps written to runs/smoke/hopper_position_random.csv"
$caerl bench env --steps 20000 --rounds 5
