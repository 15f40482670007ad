#!/usr/bin/env bash
# The goals table of issue 10: wall time and peak RSS of `aquapath-sim run --mode network` on the
# scale family (bench/scale_scenario.sh: sensors 15 m apart at 10 m, V = 1, 300 b/s, range 40 m),
# measured with /usr/bin/time -v. Prints one markdown row per N and algorithm.
#
#   bench/scale_runs.sh SIM "N1 N2 ..." [ALGORITHM...]   (default: depth adaptive)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="${1:?usage: scale_runs.sh SIM \"N...\" [ALGORITHM...]}" sizes="${2:?usage: scale_runs.sh SIM \"N...\" [ALGORITHM...]}"
shift 2
algorithms=("$@")
((${#algorithms[@]})) || algorithms=(depth adaptive)
work="$(mktemp -d "${TMPDIR:-/tmp}/aquapath-scale.XXXXXX")"
trap 'rm -rf "$work"' EXIT
echo "| sensors | algorithm | wall (s) | CPU (s) | peak RSS (MB) | frames sent |"
echo "|---:|---|---:|---:|---:|---:|"
for n in $sizes; do
  "$here/bench/scale_scenario.sh" "$n" >"$work/scale-$n.yaml"
  for a in "${algorithms[@]}"; do
    /usr/bin/time -v -o "$work/time.txt" "$sim" run "$work/scale-$n.yaml" --mode network --algorithm "$a" \
      --out "$work/out" --quiet >/dev/null 2>"$work/err.txt" || { echo "| $n | $a | failed: $(tail -1 "$work/err.txt") | | | |"; continue; }
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, t, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + t[i]; print s}' "$work/time.txt")
    cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.2f", s}' "$work/time.txt")
    rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$work/time.txt")
    frames=$(awk -F': ' '/"frames_sent"/ {gsub(/[^0-9]/, "", $2); print $2; exit}' "$work/out/report.json")
    echo "| $n | $a | $wall | $cpu | $rss | $frames |"
  done
done
