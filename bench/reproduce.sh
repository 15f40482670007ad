#!/usr/bin/env bash
# Times issue 12's two goals on this machine: the 1 000-layout §5.10 sweep (three planners,
# V = 1, 2, 3) and the whole `reproduce`, both with --jobs 2. Prints wall and CPU time and the
# load average before each (other work on the machine slows the wall time, not the CPU time).
#   bench/reproduce.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}" out="${2:-${TMPDIR:-/tmp}/aquapath-bench-reproduce}"
sim="$build/sim/aquapath-sim"
measure() {
  local name="$1"; shift
  local load; load="$(cut -d' ' -f1 /proc/loadavg)"
  local start end user sys times="$out/time.txt"
  mkdir -p "$out"
  start="$(date +%s.%N)"
  /usr/bin/env time -f '%U %S' -o "$times" "$@" >/dev/null 2>&1
  end="$(date +%s.%N)"
  read -r user sys <"$times"
  printf '%-34s wall %7.1f s   cpu %7.1f s (user %.1f + sys %.1f)   load before %s\n' "$name" \
    "$(echo "$end - $start" | bc)" "$(echo "$user + $sys" | bc)" "$user" "$sys" "$load"
}
measure "sweep 5.10, 1000 layouts, --jobs 2" "$sim" sweep "$here/deploy/scenarios/thesis-5-10.yaml" --layouts 1000 \
  --jobs 2 --out "$out/sweep"
measure "reproduce (everything), --jobs 2" "$sim" reproduce --experiments "$here/deploy/experiments" --jobs 2 \
  --out "$out/reproduce"
