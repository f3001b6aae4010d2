#!/usr/bin/env bash
# kill -9 at an arbitrary moment, then `caerl train --resume`: the resumed run finishes with the
# full step count and its metrics.csv equals that of an uninterrupted run, bit for bit.
# usage: resume_after_kill.sh CAERL WORKDIR
set -euo pipefail
caerl=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
cat > "$work/cfg.yaml" <<'YAML'
seed: 3
env: {id: Pendulum-v1, obs: position}
algo: {name: fw_td3, hidden: [64, 64]}
train: {total_steps: 4000, start_steps: 500, batch_size: 64, checkpoint_every: 700, log_every: 500}
eval: {every: 1000, episodes: 2}
YAML

"$caerl" train "$work/cfg.yaml" --out "$work/full" --quiet

"$caerl" train "$work/cfg.yaml" --out "$work/killed" --quiet &
pid=$!
# wait for the second checkpoint to exist, then kill at a random later moment
for _ in $(seq 600); do
  if [[ -f "$work/killed/checkpoints/latest.ckpt" ]] && grep -q "step: 1[4-9]" "$work/killed/status.yaml" 2>/dev/null; then
    break
  fi
  sleep 0.1
done
sleep "0.$((RANDOM % 9 + 1))"
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
echo "killed at: $(grep step: "$work/killed/status.yaml" | head -1)"
if grep -q "state: finished" "$work/killed/status.yaml"; then
  echo "FAIL: the run finished before it could be killed (machine too fast for this test?)"; exit 1
fi

"$caerl" train --resume "$work/killed" --quiet
grep -q "state: finished" "$work/killed/status.yaml" || { echo "FAIL: resumed run did not finish"; exit 1; }
grep -q "step: 4000" "$work/killed/status.yaml" || { echo "FAIL: resumed run did not reach 4000 steps"; exit 1; }
cmp "$work/full/metrics.csv" "$work/killed/metrics.csv" || { echo "FAIL: metrics.csv differs"; exit 1; }
cmp "$work/full/episodes.csv" "$work/killed/episodes.csv" || { echo "FAIL: episodes.csv differs"; exit 1; }
# a second resume of a finished run is a no-op
"$caerl" train --resume "$work/killed" --quiet
cmp "$work/full/metrics.csv" "$work/killed/metrics.csv"
echo "resume after kill -9: identical metrics.csv and episodes.csv"
