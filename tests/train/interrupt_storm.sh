#!/usr/bin/env bash
# SIGTERM a training run again and again at arbitrary moments (mostly inside an update), resuming
# it each time: every stop must be the clean one (checkpoint written, exit 1) and the finished run's
# metrics.csv must equal an uninterrupted run's, bit for bit. A signal handler running on the
# computing thread corrupted memory inside oneDNN's sgemm (src/core/stop_signal.h); this is its
# regression test. RMF, because its update is the longest run of GEMMs.
# usage: interrupt_storm.sh CAERL WORKDIR [STOPS]
set -euo pipefail
caerl=$1
work=$2
stops=${3:-8}
rm -rf "$work"
mkdir -p "$work"
cat > "$work/cfg.yaml" <<'YAML'
seed: 5
env: {id: Pendulum-v1, obs: position}
algo: {name: rmf}
train: {total_steps: 700, start_steps: 200, checkpoint_every: 100, log_every: 100}
eval: {every: 350, episodes: 1}
YAML

"$caerl" train "$work/cfg.yaml" --out "$work/full" --quiet

RANDOM=7  # the same moments every time
done_stops=0
args=("$work/cfg.yaml" --out "$work/stormed")
for i in $(seq "$stops"); do
  "$caerl" train "${args[@]}" --quiet > "$work/stop$i.log" 2>&1 &
  pid=$!
  args=(--resume "$work/stormed")
  # wait until this process is in its loop and updating (past the random start steps; the
  # previous stop left "interrupted"), then a little longer
  ready=0
  for _ in $(seq 600); do
    if grep -q "state: running" "$work/stormed/status.yaml" 2>/dev/null &&
      grep -qE "step: [2-9][0-9]{2}" "$work/stormed/status.yaml"; then
      ready=1
      break
    fi
    sleep 0.1
  done
  if [[ $ready -ne 1 ]]; then
    kill -9 "$pid" 2>/dev/null || true
    echo "FAIL: stop $i: the run was not updating after 60 s (machine too slow?). Its log:"
    cat "$work/stop$i.log"
    exit 1
  fi
  sleep "$((RANDOM % 3)).$((RANDOM % 10))"
  kill -TERM "$pid" 2>/dev/null || true
  rc=0
  wait "$pid" || rc=$?
  if grep -q "state: finished" "$work/stormed/status.yaml"; then
    echo "stop $i: the run had finished"
    break
  fi
  if [[ $rc -ne 1 ]] || ! grep -q "interrupted at step" "$work/stop$i.log"; then
    echo "FAIL: stop $i ended with exit status $rc, not the clean interrupt. Its log:"
    cat "$work/stop$i.log"
    exit 1
  fi
  echo "stop $i: $(tail -n 1 "$work/stop$i.log" | cut -c1-60)"
  done_stops=$i
done

"$caerl" train --resume "$work/stormed" --quiet
grep -q "state: finished" "$work/stormed/status.yaml" || { echo "FAIL: the stormed run did not finish"; exit 1; }
cmp "$work/full/metrics.csv" "$work/stormed/metrics.csv" || { echo "FAIL: metrics.csv differs"; exit 1; }
cmp "$work/full/episodes.csv" "$work/stormed/episodes.csv" || { echo "FAIL: episodes.csv differs"; exit 1; }
[[ $done_stops -ge 4 ]] || { echo "FAIL: only $done_stops stops before the run finished (machine too fast for this test?)"; exit 1; }
echo "$done_stops SIGTERMs: every stop clean, metrics.csv and episodes.csv identical to the uninterrupted run"
