#!/usr/bin/env bash
# End-to-end test of `caerl sweep --backend slurm` on a real one-node Slurm cluster on localhost
# (ctest label `slurm`). It installs Slurm and munge if needed, starts the cluster with
# slurm_cluster.sh, runs the sweep, waits for its job array to leave the queue, checks that every
# run finished, then `caerl sweep status` must succeed. The cluster is always stopped on exit.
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
out=$work/sweep
rm -rf "$out"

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

# --- submit -----------------------------------------------------------------------------------
say "running: $caerl sweep $sweep_file --backend slurm --out $out"
if ! "$caerl" sweep "$sweep_file" --backend slurm --out "$out"; then
  dump_outputs
  fail "'caerl sweep --backend slurm' exited non-zero"
fi
ids=$out/slurm/job_ids.txt
[[ -s $ids ]] || fail "caerl sweep did not write any job id to $ids"
job=$(grep -E '^[0-9]+' "$ids" | tail -n 1 | cut -d';' -f1 || true)
[[ $job =~ ^[0-9]+$ ]] || fail "no job id in the last line of $ids: '$(tail -n 1 "$ids")'"
[[ -f $out/slurm/sweep.sbatch ]] || fail "$out/slurm/sweep.sbatch was not written"
say "submitted job $job"

# --- wait until no task of the job is pending or running ----------------------------------------
t0=$SECONDS
errors=0
while :; do
  if queue=$(squeue -h -j "$job" -o '%i %T %R' 2>"$work/squeue.err"); then
    errors=0
    [[ -z $queue ]] && break
  elif grep -qi 'invalid job id' "$work/squeue.err"; then
    break  # already purged from slurmctld's memory: done
  else
    errors=$(( errors + 1 ))
    (( errors < 5 )) || { cat "$work/squeue.err" >&2; fail "squeue keeps failing"; }
  fi
  if (( SECONDS - t0 >= timeout )); then
    echo "----- squeue -----" >&2;                squeue >&2 || true
    echo "----- scontrol show job $job -----" >&2; scontrol show job "$job" >&2 || true
    dump_outputs
    fail "job $job still queued or running after ${timeout}s"
  fi
  sleep 2
done
say "job $job left the queue after $(( SECONDS - t0 ))s; its tasks:"
squeue -h -t all -j "$job" -o '  %i %T elapsed=%M' 2>/dev/null || true

# --- every run finished -------------------------------------------------------------------------
mapfile -t runs < <(find "$out" -mindepth 2 -maxdepth 2 -name config.yaml -printf '%h\n' | sort)
if (( ${#runs[@]} < 2 )); then
  ls -la "$out" >&2 || true
  dump_outputs
  fail "expected at least 2 run directories (with config.yaml) under $out, found ${#runs[@]}"
fi
unfinished=()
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

# --- sweep status -------------------------------------------------------------------------------
if ! "$caerl" sweep status "$sweep_file" --out "$out"; then
  fail "'caerl sweep status' exited non-zero"
fi
say "PASS: slurm sweep of ${#runs[@]} runs"
