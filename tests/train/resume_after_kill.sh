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

# kill at a random moment after the second checkpoint; a kill that lands after the last one
# (the run at its final step, its last files not yet written: a loaded or a fast machine) tests
# nothing of the resume, so that case starts over with a shorter wait (3 tries)
killed=0
for attempt in 1 2 3; do
  rm -rf "$work/killed"
  "$caerl" train "$work/cfg.yaml" --out "$work/killed" --quiet &
  pid=$!
  ready=0
  for _ in $(seq 600); do
    if [[ -f "$work/killed/checkpoints/latest.ckpt" ]] && grep -q "step: 1[4-9]" "$work/killed/status.yaml" 2>/dev/null; then
      ready=1
      break
    fi
    sleep 0.1
  done
  [[ $ready -eq 1 ]] || { kill -9 "$pid" 2>/dev/null || true; echo "FAIL: no checkpoint after 60 s (machine too slow?)"; exit 1; }
  if [[ $attempt -eq 1 ]]; then sleep "0.$((RANDOM % 9 + 1))"; else sleep "0.0$((RANDOM % 9 + 1))"; fi
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  at=$(grep step: "$work/killed/status.yaml" | head -1)
  echo "killed at: $at (attempt $attempt)"
  if ! grep -q "state: finished" "$work/killed/status.yaml" && [[ $at != "step: 4000" ]]; then
    killed=1
    break
  fi
  echo "the kill landed at the end of the run: again, sooner"
done
[[ $killed -eq 1 ]] || { echo "FAIL: three kills landed at the end of the run (machine too fast for this test?)"; exit 1; }

"$caerl" train --resume "$work/killed" --quiet
grep -q "state: finished" "$work/killed/status.yaml" || { echo "FAIL: resumed run did not finish"; exit 1; }
grep -q "step: 4000" "$work/killed/status.yaml" || { echo "FAIL: resumed run did not reach 4000 steps"; exit 1; }
cmp "$work/full/metrics.csv" "$work/killed/metrics.csv" || { echo "FAIL: metrics.csv differs"; exit 1; }
cmp "$work/full/episodes.csv" "$work/killed/episodes.csv" || { echo "FAIL: episodes.csv differs"; exit 1; }
# a resume of a finished run is a no-op (timing.yaml keeps the training session's figures)
cp -r "$work/full" "$work/finished"
"$caerl" train --resume "$work/finished" --quiet
cmp "$work/full/metrics.csv" "$work/finished/metrics.csv" || { echo "FAIL: a no-op resume changed metrics.csv"; exit 1; }
cmp "$work/full/timing.yaml" "$work/finished/timing.yaml" || { echo "FAIL: a no-op resume rewrote timing.yaml"; exit 1; }
echo "resume after kill -9: identical metrics.csv and episodes.csv"

# --resume without a checkpoint refuses and leaves the results alone
cp -r "$work/full" "$work/nockpt"
rm "$work/nockpt/checkpoints/latest.ckpt"
if "$caerl" train --resume "$work/nockpt" --quiet 2> "$work/err.txt"; then
  echo "FAIL: --resume without a checkpoint succeeded"; exit 1
fi
grep -q "nothing to resume" "$work/err.txt" || { echo "FAIL: message: $(cat "$work/err.txt")"; exit 1; }
cmp "$work/full/metrics.csv" "$work/nockpt/metrics.csv" || { echo "FAIL: metrics.csv touched"; exit 1; }
# ... and so does training another config into that directory
if "$caerl" train "$work/cfg.yaml" --set seed=4 --out "$work/nockpt" --quiet 2> "$work/err.txt"; then
  echo "FAIL: another config overwrote a run directory"; exit 1
fi
grep -q "different config" "$work/err.txt" || { echo "FAIL: message: $(cat "$work/err.txt")"; exit 1; }
cmp "$work/full/metrics.csv" "$work/nockpt/metrics.csv" || { echo "FAIL: metrics.csv touched"; exit 1; }
# ... and so does re-training the same config over a finished run whose checkpoints are gone
if "$caerl" train "$work/cfg.yaml" --out "$work/nockpt" --quiet 2> "$work/err.txt"; then
  echo "FAIL: a finished run was trained again over its results"; exit 1
fi
grep -q "holds a finished run" "$work/err.txt" || { echo "FAIL: message: $(cat "$work/err.txt")"; exit 1; }
cmp "$work/full/metrics.csv" "$work/nockpt/metrics.csv" || { echo "FAIL: metrics.csv touched"; exit 1; }
echo "no checkpoint: resume refused, another config refused, a finished run kept, results untouched"
