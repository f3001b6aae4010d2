#!/usr/bin/env bash
# End-to-end test of `caerl sweep --backend slurm` on a real one-node Slurm cluster on localhost
# (ctest label `slurm`). It installs Slurm and munge if needed, starts the cluster with
# slurm_cluster.sh, runs the sweep, waits for its job array to leave the queue, checks that every
# run finished, then `caerl sweep status` must succeed; then the same for a sweep whose runs keep
# one and two cores busy, which must submit one array per cpu count. The cluster is always
# stopped on exit.
#
# usage: slurm_sweep_test.sh CAERL_BIN WORKDIR SWEEP_FILE
#   WORKDIR/cluster  the cluster's config, state and daemon logs (wiped by `start`)
#   WORKDIR/sweep    the sweep's output (wiped here first); Slurm output in WORKDIR/sweep/slurm
# Exit 0 on success, 77 (ctest skip) when not root (the cluster needs root), 1 on failure.
# SWEEP_TIMEOUT (600) bounds the wait for the job array, in seconds.
set -euo pipefail

prog=$(basename "$0")
here=$(cd "$(dirname "$0")" && pwd)
cluster=$here/slurm_cluster.sh

[[ $# -eq 3 ]] || { echo "usage: $prog CAERL_BIN WORKDIR SWEEP_FILE" >&2; exit 2; }
caerl=$1
work=$2
sweep_file=$3
timeout=${SWEEP_TIMEOUT:-600}

say()  { echo "[$prog $(( SECONDS ))s] $*"; }
fail() { echo "[$prog] FAIL: $*" >&2; exit 1; }

if [[ $(id -u) -ne 0 ]]; then
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "[$prog] SKIP: not root and slurm-wlm/munge are not installed"
  else
    echo "[$prog] SKIP: not root (the test cluster's slurmd/slurmctld need root)"
  fi
  exit 77
fi
[[ -x $caerl ]] || fail "caerl binary '$caerl' is not executable"
[[ -f $sweep_file ]] || fail "sweep file '$sweep_file' not found"

mkdir -p "$work"
work=$(cd "$work" && pwd)
out=$work/sweep  # the sweep being checked (submit_and_check sets it)

on_exit() {
  local rc=$?
  set +e
  if [[ $rc -ne 0 && $rc -ne 77 ]]; then
    echo "[$prog] failed (exit $rc); logs: daemons in $work/cluster/log, jobs in $out/slurm" >&2
  fi
  "$cluster" stop "$work/cluster"
  exit "$rc"
}
trap on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# what the jobs printed and how far the runs got, for failure messages
dump_outputs() {
  local f
  for f in "$out"/slurm/*.out; do
    [[ -e $f ]] || continue
    echo "----- $f -----" >&2
    tail -n 40 "$f" >&2
  done
  while IFS= read -r f; do
    echo "----- $f (tail) -----" >&2
    tail -n 20 "$f" >&2
  done < <(find "$out" -mindepth 2 -maxdepth 2 -name log.txt 2>/dev/null | sort)
}

"$cluster" install
"$cluster" start "$work/cluster" >/dev/null
export SLURM_CONF=$work/cluster/slurm.conf
say "cluster up"

# submit_and_check SWEEP_FILE OUT [caerl sweep options]: submits the sweep, waits until none of its
# job arrays has a task pending or running, checks that every run finished and that `sweep
# status` succeeds
submit_and_check() {
  local file=$1
  out=$2
  shift 2
  rm -rf "$out"
  say "running: $caerl sweep $file --backend slurm --out $out $*"
  if ! "$caerl" sweep "$file" --backend slurm --out "$out" "$@"; then
    dump_outputs
    fail "'caerl sweep --backend slurm' exited non-zero"
  fi
  local ids=$out/slurm/job_ids.txt
  [[ -s $ids ]] || fail "caerl sweep did not write any job id to $ids"
  local jobs
  jobs=$(grep -E '^[0-9]+' "$ids" | cut -d';' -f1 | paste -sd, || true)
  [[ $jobs =~ ^[0-9]+(,[0-9]+)*$ ]] || fail "no job ids in $ids: '$(cat "$ids")'"
  say "submitted job(s) $jobs"

  # wait until no task of the jobs is pending or running
  local t0=$SECONDS errors=0 queue
  while :; do
    if queue=$(squeue -h -j "$jobs" -o '%i %T %R' 2>"$work/squeue.err"); then
      errors=0
      [[ -z $queue ]] && break
    elif grep -qi 'invalid job id' "$work/squeue.err"; then
      break  # already purged from slurmctld's memory: done
    else
      errors=$(( errors + 1 ))
      (( errors < 5 )) || { cat "$work/squeue.err" >&2; fail "squeue keeps failing"; }
    fi
    if (( SECONDS - t0 >= timeout )); then
      echo "----- squeue -----" >&2;                 squeue >&2 || true
      local j
      for j in ${jobs//,/ }; do
        echo "----- scontrol show job $j -----" >&2; scontrol show job "$j" >&2 || true
      done
      dump_outputs
      fail "job(s) $jobs still queued or running after ${timeout}s"
    fi
    sleep 2
  done
  say "job(s) $jobs left the queue after $(( SECONDS - t0 ))s; their tasks:"
  squeue -h -t all -j "$jobs" -o '  %i %T cpus=%C elapsed=%M' 2>/dev/null || true

  # every run finished
  local runs unfinished=() r
  mapfile -t runs < <(find "$out" -mindepth 2 -maxdepth 2 -name config.yaml -printf '%h\n' | sort)
  if (( ${#runs[@]} < 2 )); then
    ls -la "$out" >&2 || true
    dump_outputs
    fail "expected at least 2 run directories (with config.yaml) under $out, found ${#runs[@]}"
  fi
  for r in "${runs[@]}"; do
    grep -qE '^state:[[:space:]]*finished[[:space:]]*$' "$r/status.yaml" 2>/dev/null || unfinished+=("$r")
  done
  if (( ${#unfinished[@]} > 0 )); then
    for r in "${unfinished[@]}"; do
      echo "----- $r/status.yaml -----" >&2
      cat "$r/status.yaml" >&2 2>/dev/null || echo "(missing)" >&2
    done
    dump_outputs
    fail "${#unfinished[@]} of ${#runs[@]} runs did not finish: ${unfinished[*]}"
  fi
  say "all ${#runs[@]} runs finished"
  if ! "$caerl" sweep status "$file" --out "$out"; then
    fail "'caerl sweep status' exited non-zero"
  fi
}

# 1. the tiny sweep: one job array
submit_and_check "$sweep_file" "$work/sweep"
[[ -f $out/slurm/sweep.sbatch ]] || fail "$out/slurm/sweep.sbatch was not written"

# 1b. re-running while the array's tasks are still pending (held back with --begin) submits
# nothing new; a re-plan with other settings submits again (the pending tasks would refuse it)
out=$work/pending
rm -rf "$out"
"$caerl" sweep "$sweep_file" --backend slurm --out "$out" --sbatch=--begin=now+1hour > "$work/pending1.log" ||
  { cat "$work/pending1.log"; fail "submitting the held-back array failed"; }
"$caerl" sweep "$sweep_file" --backend slurm --out "$out" --sbatch=--begin=now+1hour > "$work/pending2.log" ||
  { cat "$work/pending2.log"; fail "re-running over a pending array failed"; }
grep -q "0 to submit, 0 running elsewhere, 2 queued in Slurm already" "$work/pending2.log" ||
  { cat "$work/pending2.log"; squeue >&2 || true; fail "the pending tasks' runs were submitted again"; }
(( $(grep -c . "$out/slurm/job_ids.txt") == 1 )) || fail "a second array was submitted over pending tasks"
"$caerl" sweep "$sweep_file" --backend slurm --out "$out" --sbatch=--begin=now+1hour --set eval.episodes=3 \
  > "$work/pending3.log" || { cat "$work/pending3.log"; fail "re-planning over a pending array failed"; }
grep -q "2 to submit" "$work/pending3.log" || { cat "$work/pending3.log"; fail "a re-planned sweep was not submitted"; }
scancel $(paste -sd' ' "$out/slurm/job_ids.txt") || true
say "PASS: pending tasks are not submitted twice"

# 2. runs that keep different numbers of cores busy: one array per number, each asking for its own
if (( $(nproc) < 2 )); then
  say "SKIP part 2 (one- and two-cpu arrays): this machine has $(nproc) core"
  say "PASS: slurm sweep (one array)"
  exit 0
fi
submit_and_check "$here/mixed_cores_sweep.yaml" "$work/mixed"
grep -qxF -- "#SBATCH --cpus-per-task=1" "$out/slurm/sweep_cpus1.sbatch" || fail "no one-cpu array for td3"
grep -qxF -- "#SBATCH --cpus-per-task=2" "$out/slurm/sweep_cpus2.sbatch" || fail "no two-cpu array for fw_td3"
(( $(grep -c . "$out/slurm/job_ids.txt") == 2 )) || fail "expected two job arrays in $out/slurm/job_ids.txt"
say "PASS: slurm sweeps (one array; one array per cpu count)"
