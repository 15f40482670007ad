#!/usr/bin/env bash
# The goals table of issue 10: wall time, CPU time and peak RSS of `aquapath-sim run --mode
# network` on the scale family (bench/scale_scenario.sh: sensors 15 m apart at 10 m, V = 1,
# 300 b/s, range 40 m; beyond 435 sensors with the coarser channel.x_quantum_m it sets), measured
# with /usr/bin/time -v, and the report's status, iterations, simulated time, frames and bytes.
# Prints one markdown row per N and algorithm. An algorithm may name a schedule:
# `adaptive:parallel`, `depth:parallel` (default: the scenario's, sequential).
#
#   bench/scale_runs.sh SIM "N1 N2 ..." [ALGORITHM[:SCHEDULE]...]   (default: depth adaptive)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="${1:?usage: scale_runs.sh SIM \"N...\" [ALGORITHM[:SCHEDULE]...]}"
sizes="${2:?usage: scale_runs.sh SIM \"N...\" [ALGORITHM[:SCHEDULE]...]}"
shift 2
algorithms=("$@")
((${#algorithms[@]})) || algorithms=(depth adaptive)
work="$(mktemp -d "${TMPDIR:-/tmp}/aquapath-scale.XXXXXX")"
trap 'rm -rf "$work"' EXIT
echo "| sensors | algorithm | wall (s) | CPU (s) | peak RSS (MB) | status | iterations | simulated (s) | frames sent | bytes sent |"
echo "|---:|---|---:|---:|---:|---|---:|---:|---:|---:|"
for n in $sizes; do
  for spec in "${algorithms[@]}"; do
    a="${spec%%:*}" schedule=""
    [[ "$spec" == *:* ]] && schedule="${spec#*:}"
    scenario="$work/scale-$n${schedule:+-$schedule}.yaml"
    "$here/bench/scale_scenario.sh" "$n" 1 $schedule >"$scenario"
    /usr/bin/time -v -o "$work/time.txt" "$sim" run "$scenario" --mode network --algorithm "$a" \
      --out "$work/out" --quiet >/dev/null 2>"$work/err.txt" || { echo "| $n | $spec | failed: $(tail -1 "$work/err.txt") | | | | | | | |"; continue; }
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, t, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + t[i]; print s}' "$work/time.txt")
    cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.2f", s}' "$work/time.txt")
    rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$work/time.txt")
    # The run record's own fields (the first run of the report, before its per-node breakdown).
    row=$(python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))["runs"][0]
l = r["ledger"]
print("| %s | %s | %.1f | %d | %d |" % (r["status"], r["iterations"], r["sim_time_s"], l["frames_sent"], l["bytes_sent"]))
' "$work/out/report.json")
    echo "| $n | $spec | $wall | $cpu | $rss $row"
  done
done
