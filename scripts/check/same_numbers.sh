#!/usr/bin/env bash
# Short training runs of every algorithm (the CAE-TD3 appendix variants and two critic threads
# included) with one binary, their metrics.csv collected in one folder: run it with the binary
# before and after a change that must not change any number, then compare the two folders.
#   scripts/check/same_numbers.sh CAERL OUT_DIR [STEPS]      # STEPS per run, default 2400
#   diff -r OUT_A OUT_B && echo identical
# ONLY=REGEX runs only the runs whose name matches (e.g. ONLY='^cae_td3').
# Each run: Hopper-v4 position-only, 1,000 random steps then updates, an evaluation every 200
# steps (2 episodes) and a checkpoint halfway, resumed from it for the second half (the resume
# path is part of what must stay exact).
set -euo pipefail
caerl=$(realpath "$1")
out=$(realpath -m "$2")
steps=${3:-2400}
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
runs=(
  "td3:algo.name=td3"
  "fw_td3:algo.name=fw_td3"
  "cae_td3:algo.name=cae_td3"
  "cae_td3_v1:algo.name=cae_td3 algo.cae.variant=1"
  "cae_td3_v2:algo.name=cae_td3 algo.cae.variant=2"
  "cae_td3_v3:algo.name=cae_td3 algo.cae.variant=3"
  "cae_td3_2threads:algo.name=cae_td3 train.critic_threads=2"
  "cae_td3_fo:algo.name=cae_td3_fo"
  "lstm_td3:algo.name=lstm_td3"
  "rmf:algo.name=rmf"
)
half=$((steps / 2))
echo "experiment: same_numbers" > "$work/base.yaml"
for entry in "${runs[@]}"; do
  name=${entry%%:*}
  if [[ -n ${ONLY:-} && ! $name =~ $ONLY ]]; then continue; fi
  sets=()
  for kv in ${entry#*:} env.id=Hopper-v4 env.obs=position train.start_steps=1000 train.total_steps=$half \
            train.checkpoint_every=$half eval.every=200 eval.episodes=2 train.log_every=200; do
    sets+=(--set "$kv")
  done
  "$caerl" train "$work/base.yaml" "${sets[@]}" --out "$work/$name" --quiet
  "$caerl" train "$work/base.yaml" "${sets[@]}" --set train.total_steps=$steps --out "$work/$name" --quiet
  cp "$work/$name/metrics.csv" "$out/$name.csv"
  echo "$name: $(($(wc -l < "$out/$name.csv") - 1)) rows"
done
