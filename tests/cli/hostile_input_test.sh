#!/usr/bin/env bash
# Hostile input and faults, with the real binary: files that are no regular files, a config far
# over the value budget, a start that fails on a full disk (a tmpfs mount: needs root, skipped
# visibly otherwise), odd actions CSVs, eval without a checkpoint, an empty --out, and a sweep
# killed with kill -9 (its runs must not train on as orphans).
# usage: hostile_input_test.sh CAERL_BIN WORKDIR
set -euo pipefail
caerl=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
work=$2
rm -rf "$work"
mkdir -p "$work"
cd "$work"
REFUSE_TIMEOUT=30
# shellcheck source=../support/cli_helpers.sh
source "$here/../support/cli_helpers.sh"

cat > base.yaml <<'YAML'
experiment: hostile
env: {id: Pendulum-v1, obs: position}
algo: {name: fw_td3}
train: {total_steps: 300, start_steps: 100, batch_size: 16, checkpoint_every: 300, log_every: 100}
eval: {every: 300, episodes: 1}
YAML
"$caerl" train base.yaml --out r --quiet

# 1. a checkpoint that is no regular file: refused at once (it hung on a FIFO, grew without
#    bound on /dev/zero)
mkfifo fifo
refuses "checkpoint fifo: not a regular file" "$caerl" eval r --checkpoint fifo
refuses "checkpoint /dev/zero: not a regular file" "$caerl" eval r --checkpoint /dev/zero

# 2. a config just under the byte cap, far over the value budget: refused early, in little memory
python3 -c "open('w.yaml','w').write('algo:\n  hidden: ['+'[1, [2, [3]]], '*1048576+'1]\n')"
set +e
/usr/bin/time -f '%M' -o rss.txt "$caerl" print-config w.yaml > /dev/null 2> err.txt
set -e
grep -q "w.yaml:2:[0-9]*: more than 100000 values; a config is far smaller" err.txt || { cat err.txt; fail "w.yaml"; }
rss_kb=$(tail -1 rss.txt)
(( rss_kb < 1000000 )) || fail "reading w.yaml took ${rss_kb} KB (the budget must bite before the cost)"

# 6. actions CSV: row k drives step k (no blank line skipped), decimal numbers only, bad bytes escaped
printf '0.1\n\n0.2\n' > blank.csv
refuses "blank.csv:2: a blank line between actions" "$caerl" rollout --env Pendulum-v1 --actions blank.csv --out x.csv
printf '0x0.8\n' > hex.csv
refuses "hex.csv:1: column 1: '0x0.8' is not a decimal number" "$caerl" rollout --env Pendulum-v1 --actions hex.csv --out x.csv
printf '0.\x1b[31m\n' > esc.csv
refuses "esc.csv:1: column 1: '0.\\\\x1b\\[31m' is not a decimal number" "$caerl" rollout --env Pendulum-v1 --actions esc.csv --out x.csv
! grep -q $'\x1b' err.txt || fail "an escape byte was echoed raw"
printf '0.1\n0.2\n\n\n' > trailing.csv  # blank lines at the end are fine
"$caerl" rollout --env Pendulum-v1 --actions trailing.csv --out x.csv
[[ $(wc -l < x.csv) -eq 3 ]] || fail "trailing.csv: expected header + 2 steps"

# 7. eval of a run without a checkpoint says so, and what to do
"$caerl" train base.yaml --set train.checkpoint_every=100000 --out nockpt --quiet
rm nockpt/checkpoints/latest.ckpt
refuses "nockpt: the run has no checkpoint yet .*caerl train --resume nockpt" "$caerl" eval nockpt

# 8. an empty --out is refused (it trained into ./runs/default/...)
refuses "^caerl: error: --out: expected a path, got an empty string" "$caerl" train base.yaml --out ""
[[ ! -e runs ]] || fail "--out '' trained somewhere"

# 3. a start that fails on a full disk leaves nothing the same command refuses
if [[ $(id -u) -eq 0 ]] && mkdir -p t && mount -t tmpfs -o size=8k tmpfs t 2>/dev/null; then
  trap 'umount "$work/t" 2>/dev/null || true' EXIT
  refuses "write failed \(disk full\?\)" "$caerl" train base.yaml --out t/run --quiet
  ! ls t/run/*.tmp > /dev/null 2>&1 || fail "a temporary file was left behind: $(ls t/run)"
  refuses "t/run: not a run directory .* start it again with the command that started it" "$caerl" train --resume t/run
  mount -o remount,size=20m t
  "$caerl" train base.yaml --out t/run --quiet || fail "the same command did not recover the run directory"
  grep -q "state: finished" t/run/status.yaml || fail "the recovered run did not finish"
  umount t
  trap - EXIT
else
  echo "SKIP: full-disk case (needs root and a tmpfs mount)"
fi

# 9. a sweep killed with kill -9: its run stops with a checkpoint (no orphan), and a re-run with
#    --jobs 1 never trains two runs at once; a sweep that could not finish every run exits non-zero
cat > sw.yaml <<'YAML'
experiment: killed
env: {id: Pendulum-v1, obs: position}
algo: {name: fw_td3}
train: {total_steps: 3000, start_steps: 100, batch_size: 16, checkpoint_every: 1000, log_every: 100}
eval: {every: 1000, episodes: 1}
sweep:
  seeds: [0, 1]
YAML
"$caerl" sweep sw.yaml --jobs 1 --out ks > sweep1.log 2>&1 &
sweep_pid=$!
for _ in $(seq 1 100); do
  grep -q "state: running" ks/Pendulum-v1__fw_td3__s0/status.yaml 2>/dev/null && break
  sleep 0.2
done
kill -9 $sweep_pid
wait $sweep_pid 2>/dev/null || true
for _ in $(seq 1 100); do
  pgrep -f "caerl train .*ks/configs" > /dev/null || break
  sleep 0.2
done
! pgrep -f "caerl train .*ks/configs" > /dev/null || fail "the killed sweep's run trains on as an orphan"
grep -q "state: interrupted" ks/Pendulum-v1__fw_td3__s0/status.yaml || fail "the run did not stop with a checkpoint"
# another process holds s0: a sweep with --jobs 1 waits for it before it starts s1
"$caerl" train --resume ks/Pendulum-v1__fw_td3__s0 --quiet &
holder=$!
sleep 1
# a sweep with nothing to run but a run another process holds: not done, and says so
set +e
"$caerl" sweep sw.yaml --jobs 1 --only '*__s0' --out ks > sweep_busy.log 2>&1
rc=$?
set -e
[[ $rc -eq 3 ]] || { cat sweep_busy.log; fail "a sweep whose run another process holds exited $rc, expected 3"; }
grep -q "1 run(s) not done" sweep_busy.log || fail "the sweep did not say its run is not done"
"$caerl" sweep sw.yaml --jobs 1 --out ks > sweep2.log 2>&1 &
sweep_pid=$!
overlap=0
while kill -0 $holder 2> /dev/null; do
  grep -q "state: running" ks/Pendulum-v1__fw_td3__s1/status.yaml 2>/dev/null && overlap=1
  sleep 0.2
done
wait $holder
set +e
wait $sweep_pid
rc=$?
set -e
cat sweep2.log
[[ $overlap -eq 0 ]] || fail "--jobs 1 started s1 while another process trained s0"
[[ $rc -eq 0 ]] || fail "the sweep exited $rc once both runs were done"
grep -q "2/2 runs done" sweep2.log || fail "both runs should be done"
echo "hostile input: all checks passed"
