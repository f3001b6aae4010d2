#!/usr/bin/env bash
# `caerl sweep` with the local backend, for real: a run that fails does not stop the others and
# makes the sweep exit non-zero with its log tail; re-running skips finished runs; SIGINT stops
# every run with a checkpoint (exit 130) and re-running resumes them to completion; `sweep
# status` and `caerl report` read the result.
# usage: local_sweep_test.sh CAERL_BIN WORKDIR SWEEP_FILE
set -euo pipefail
caerl=$1
work=$2
sweep_file=$3
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. failure isolation: the second run points at a missing asset directory (Hopper needs its MJCF)
cat > "$work/failing.yaml" <<YAML
experiment: failing
env: {id: Hopper-v4, obs: position}
train: {total_steps: 300, start_steps: 100, batch_size: 32, checkpoint_every: 300, log_every: 100}
eval: {every: 300, episodes: 1}
sweep:
  seeds: [0]
  axes:
    env.assets: ["", /nonexistent-assets]
YAML
set +e
"$caerl" sweep "$work/failing.yaml" --out "$work/failing" --refresh 600 > "$work/failing.log" 2>&1
rc=$?
set -e
cat "$work/failing.log"
[[ $rc -eq 1 ]] || fail "a sweep with a failing run exited $rc, expected 1"
grep -q "failed (exit 1); the other runs go on" "$work/failing.log" || fail "no failure report"
grep -q "nonexistent-assets/hopper.xml" "$work/failing.log" || fail "the failure report lacks the log tail"
grep -q "1/2 runs done, 1 failed" "$work/failing.log" || fail "the other run did not finish"

# 2. a sweep that finishes; re-running skips every run
"$caerl" sweep "$sweep_file" --out "$work/tiny" --refresh 600 > "$work/tiny.log" 2>&1 || { cat "$work/tiny.log"; fail "tiny sweep failed"; }
grep -q "2/2 runs done, 0 failed" "$work/tiny.log" || { cat "$work/tiny.log"; fail "tiny sweep did not finish"; }
"$caerl" sweep "$sweep_file" --out "$work/tiny" > "$work/again.log" 2>&1
grep -q "2 done before, 0 to run" "$work/again.log" || { cat "$work/again.log"; fail "re-running did not skip"; }

# 3. SIGINT: both runs stop with a checkpoint; re-running resumes and finishes them
"$caerl" sweep "$sweep_file" --out "$work/int" --set train.total_steps=200000 --set train.checkpoint_every=1000000 \
  --refresh 600 > "$work/int.log" 2>&1 &
pid=$!
for _ in $(seq 1 100); do
  [[ $(grep -c ": running at step" "$work/int.log" || true) -ge 2 ]] && break
  sleep 0.2
done
sleep 1
kill -INT $pid
set +e
wait $pid
rc=$?
set -e
cat "$work/int.log"
[[ $rc -eq 130 ]] || fail "an interrupted sweep exited $rc, expected 130"
[[ $(grep -c ": interrupted at step" "$work/int.log") -eq 2 ]] || fail "both runs should be interrupted"
for d in "$work"/int/Pendulum-v1__*; do
  [[ -f $d/checkpoints/latest.ckpt ]] || fail "$d: no checkpoint after the interrupt"
  grep -q "state: interrupted" "$d/status.yaml" || fail "$d: status is not interrupted"
done
"$caerl" sweep status "$sweep_file" --out "$work/int" --set train.total_steps=200000 \
  --set train.checkpoint_every=1000000 | tee "$work/status.log"
grep -q "0/2 done" "$work/status.log" || fail "status should show 0/2 done"
"$caerl" sweep "$sweep_file" --out "$work/int" --set train.total_steps=3000 --set train.checkpoint_every=1000000 \
  --refresh 600 > "$work/resume.log" 2>&1 || { cat "$work/resume.log"; fail "resume failed"; }
grep -q "queued (resumes)" "$work/resume.log" || { cat "$work/resume.log"; fail "runs did not resume"; }
grep -q "2/2 runs done" "$work/resume.log" || { cat "$work/resume.log"; fail "resumed runs did not finish"; }

# 4. the report of the finished sweep
"$caerl" report "$work/tiny" --out "$work/report" --no-plots
grep -q "| fw_td3 |" "$work/report/results.md" || fail "the report lacks the fw_td3 row"
grep -q "Pendulum-v1__td3__s0 | done | 400/400" "$work/report/results.md" || fail "the report lacks the run list"
# 4b. the same sweep with another setting into the same root: refused before anything runs (the
# finished runs were trained with the old one), and `sweep status` says which
if "$caerl" sweep "$sweep_file" --out "$work/tiny" --set algo.tau=0.01 > "$work/conflict.log" 2>&1; then
  cat "$work/conflict.log"; fail "a sweep with another config ran into the old root"
fi
grep -q "hold runs of another config" "$work/conflict.log" || { cat "$work/conflict.log"; fail "no conflict message"; }
grep -q "(algo.tau: run 0.005, sweep 0.01)" "$work/conflict.log" || { cat "$work/conflict.log"; fail "the differing key is not named"; }
"$caerl" sweep status "$sweep_file" --out "$work/tiny" --set algo.tau=0.01 > "$work/conflict_status.log"
grep -q "other config" "$work/conflict_status.log" || { cat "$work/conflict_status.log"; fail "status does not flag the other config"; }
# 5. the Slurm job script without Slurm (--no-submit): flags override the file's sweep.slurm
"$caerl" sweep "$sweep_file" --backend slurm --no-submit --out "$work/sbatch" --partition long \
  --account proj42 --time 12:00:00 --mem 3G --sbatch=--qos=high > "$work/sbatch.log"
script=$work/sbatch/slurm/sweep.sbatch
for line in "#SBATCH --array=0-1" "#SBATCH --partition=long" "#SBATCH --account=proj42" \
            "#SBATCH --time=12:00:00" "#SBATCH --mem=3G" "#SBATCH --cpus-per-task=1" "#SBATCH --qos=high" \
            "#SBATCH --signal=B:TERM@120"; do
  grep -qxF -- "$line" "$script" || { cat "$script"; fail "the job script lacks '$line'"; }
done
grep -q "not submitted (--no-submit)" "$work/sbatch.log" || fail "--no-submit should say so"
# ... and a flag value that would break the script's #SBATCH lines is refused before anything is written
if "$caerl" sweep "$sweep_file" --backend slurm --no-submit --out "$work/sbatch bad" --mem "4 G" 2> "$work/sbatch_bad.err"; then
  fail "a --mem with a space was written into the job script"
fi
grep -q "sweep.slurm.mem (--mem): expected a non-empty value without spaces or line breaks, got '4 G'" \
  "$work/sbatch_bad.err" || { cat "$work/sbatch_bad.err"; fail "bad --mem message"; }
grep -q "the sweep directory (--out), written into #SBATCH --output: a path with spaces" "$work/sbatch_bad.err" ||
  { cat "$work/sbatch_bad.err"; fail "bad --out message"; }
[[ ! -e "$work/sbatch bad" ]] || fail "the refused sweep wrote its directory"
# 5b. a task still pending when another invocation re-plans its run with other settings: the
# task (here run by hand as the script runs it, with the plan it was submitted with) refuses to
# train the rewritten config
run0=$(sed -n '/^runs=(/{n;p;}' "$script" | tr -d " '")
plan0=$(sed -n '/^plans=(/{n;p;}' "$script" | tr -d ' ')
[[ -n $run0 && ${#plan0} -eq 16 ]] || { cat "$script"; fail "no run / plan id in the job script"; }
"$caerl" sweep "$sweep_file" --backend slurm --no-submit --out "$work/sbatch" --set eval.episodes=3 > /dev/null
if "$caerl" train "$work/sbatch/configs/$run0.yaml" --out "$work/sbatch/$run0" --quiet --plan "$plan0" \
     2> "$work/plan.err"; then
  fail "a pending task trained a config rewritten after it was submitted"
fi
grep -q "no longer holds the settings its sweep planned" "$work/plan.err" || { cat "$work/plan.err"; fail "plan message"; }
[[ ! -e $work/sbatch/$run0/metrics.csv ]] || fail "the refused task wrote results"
plan_now=$(sed -n '/^plans=(/{n;p;}' "$script" | tr -d ' ')
[[ $plan_now != "$plan0" ]] || fail "the re-planned script kept the old plan id"
# 5c. the same locally: while the first of two runs trains (--jobs 1), another invocation
# re-plans both; the queued second one is not started by this sweep, and is labelled so
rm -rf "$work/replan"
"$caerl" sweep "$sweep_file" --out "$work/replan" --jobs 1 --refresh 600 > "$work/replan.log" 2>&1 &
sweep_pid=$!
for _ in $(seq 1 300); do
  compgen -G "$work/replan/*/status.yaml" > /dev/null && break
  sleep 0.1
done
"$caerl" sweep "$sweep_file" --backend slurm --no-submit --out "$work/replan" --only '*fw_td3*' \
  --set eval.episodes=3 > "$work/replan2.log" 2>&1 || { cat "$work/replan2.log"; fail "re-planning the queued run failed"; }
wait $sweep_pid || true
if grep -q "Pendulum-v1__fw_td3__s0: starting" "$work/replan.log" && ! grep -q "superseded" "$work/replan.log"; then
  # the second run had started before the re-plan (its config was rewritten under a started run)
  echo "note: the queued run started before the re-plan (timing); the superseded path was not exercised"
else
  grep -q "superseded (re-planned by another invocation)" "$work/replan.log" ||
    { cat "$work/replan.log"; fail "the re-planned queued run is not labelled superseded"; }
  grep -q "1/2 runs done, 0 failed" "$work/replan.log" || { cat "$work/replan.log"; fail "a superseded run counted as failed"; }
  [[ ! -e $work/replan/Pendulum-v1__fw_td3__s0/metrics.csv ]] || fail "the superseded run trained"
fi
echo "local sweep test: OK"
