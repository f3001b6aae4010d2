#!/usr/bin/env bash
# Every algorithm's update on Hopper-v4 position-only (the paper's Table 3 setting), one after the
# other in one invocation: updates/s next to the Python reference, GFLOP of matrix products and
# the achieved share of the measured sgemm rate, and the projected hours for 1,000,000 training
# steps (one update per step; training adds ~3% for env steps, acting, sampling and evaluation,
# docs/performance.md) next to the paper's Table 3 V100 hours.
#   scripts/bench/family.sh [caerl-binary] [extra `caerl bench update` args, e.g. --updates 100]
# PAUSE_PIDS="pid ..." are sent SIGSTOP for the measurement and SIGCONT after (e.g. background
# training runs sharing the machine).
set -euo pipefail
cd "$(dirname "$0")/../.."
caerl=${1:-build/release/src/caerl}
shift || true
if [[ -n ${PAUSE_PIDS:-} ]]; then
  kill -STOP $PAUSE_PIDS
  trap 'kill -CONT $PAUSE_PIDS' EXIT
fi
out=$(mktemp)
outputs=$(mktemp -d)  # each algorithm's full output, kept for reading
printf "%-11s %14s %14s %8s %16s %14s %12s   %s\n" algorithm "updates/s" "python" ratio "GFLOP (% peak)" "h per 1M" "paper (V100)" \
  "| OpenBLAS variables unset: updates/s, python, ratio, h per 1M"
for algo in td3 fw_td3 cae_td3 cae_td3_fo lstm_td3 rmf; do
  "$caerl" bench update --algo "$algo" --env Hopper-v4 --obs position "$@" > "$out" 2>&1 || { cat "$out"; exit 1; }
  ups=$(sed -n "s/^caerl $algo: \([0-9.]*\) updates\/s.*/\1/p" "$out" | head -1)
  py=$(sed -n "s/^python [a-z0-9_]*: \([0-9.]*\) updates\/s.*/\1/p" "$out" | head -1)
  gf=$(sed -n "s/^matrix products: \([0-9.]*\) GFLOP.* = \([0-9]*\)% of.*/\1 (\2%)/p" "$out" | head -1)
  # the second measurement of the same command, with OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE unset
  ups_u=$(sed -n "s/^  caerl $algo: \([0-9.]*\) updates\/s.*/\1/p" "$out" | head -1)
  py_u=$(sed -n "s/^  python [a-z0-9_]*: \([0-9.]*\) updates\/s.*/\1/p" "$out" | head -1)
  case $algo in cae_td3) paper=6.48 ;; lstm_td3) paper=4.92 ;; fw_td3) paper=1.83 ;; rmf) paper=7.78 ;; *) paper=- ;; esac
  awk -v a="$algo" -v u="$ups" -v p="${py:-0}" -v g="$gf" -v pp="$paper" -v uu="${ups_u:-0}" -v pu="${py_u:-0}" 'BEGIN {
    r = (p > 0) ? sprintf("%.2fx", u / p) : "-"; pys = (p > 0) ? sprintf("%.1f", p) : "-";
    unset = "-";
    if (uu > 0) unset = sprintf("%.1f, %s, %s, %.2f", uu, (pu > 0) ? sprintf("%.1f", pu) : "-",
                                (pu > 0) ? sprintf("%.2fx", uu / pu) : "-", 1e6 / uu / 3600 * 1.03);
    printf "%-11s %14.1f %14s %8s %16s %14.2f %12s   | %s\n", a, u, pys, r, g, 1e6 / u / 3600 * 1.03, pp, unset }'
  cp "$out" "$outputs/$algo.txt"
done
rm -f "$out"
echo "(full outputs: $outputs/<algo>.txt; unset-OpenBLAS-variables figures are in them)"
