#!/usr/bin/env bash
# Memory of one distributed run (issue 10, bounded memory): runs deploy/run.sh and samples, every
# PERIOD seconds, the proportional set size (PSS, /proc/PID/smaps_rollup) of every process of the
# run (the processes listed in OUT/logs/pids). Prints the run's wall time, the peak of the sum
# over its processes, and for the channel emulator and the largest node process their PSS at the
# first and the last sample (flat memory: last ≈ first).
#
#   bench/pss_run.sh PERIOD RUN_SH SCENARIO [run.sh options...]   (do not pass --out)
set -euo pipefail
period="${1:?usage: pss_run.sh PERIOD RUN_SH SCENARIO [options]}" run_sh="${2:?}"
shift 2
work="$(mktemp -d "${TMPDIR:-/tmp}/aquapath-pss.XXXXXX")"
trap 'rm -rf "$work"' EXIT
pss_kb() { awk '/^Pss:/ {print $2; exit}' "/proc/$1/smaps_rollup" 2>/dev/null || true; }
start=$(date +%s.%N)
"$run_sh" "$@" --out "$work/out" >/dev/null 2>"$work/run.log" &
runner=$!
: >"$work/samples"
while kill -0 "$runner" 2>/dev/null; do
  if [[ -f "$work/out/logs/pids" ]]; then
    t=$(echo "$(date +%s.%N) - $start" | bc)
    total=0 line=""
    while read -r pid name; do
      kb=$(pss_kb "$pid")
      [[ -n "$kb" ]] || continue
      total=$((total + kb))
      line+=" ${name// /_}=$kb"
    done <"$work/out/logs/pids"
    ((total > 0)) && echo "$t $total$line" >>"$work/samples"
  fi
  sleep "$period"
done
wait "$runner" && rc=0 || rc=$?
wall=$(echo "$(date +%s.%N) - $start" | bc)
((rc == 0)) || { echo "pss_run.sh: run.sh exited $rc:" >&2; tail -n 3 "$work/run.log" >&2; }
[[ -s "$work/samples" ]] || { echo "pss_run.sh: no sample (run.sh exited $rc)" >&2; tail -3 "$work/run.log" >&2; exit 1; }
peak=$(awk '{if ($2 > m) m = $2} END {printf "%.0f", m / 1024}' "$work/samples")
n=$(wc -l <"$work/samples")
first_last() {  # the PSS (MB) of process NAME at its first and last sample
  awk -v name="$1" '{for (i = 3; i <= NF; ++i) {split($i, kv, "="); if (kv[1] == name) {if (f == "") f = kv[2]; l = kv[2]}}}
    END {if (f != "") printf "%.1f -> %.1f MB", f / 1024, l / 1024; else printf "-"}' "$work/samples"
}
# (|| true: when every node process has ended by the last sample, grep finds none.)
biggest=$(tail -1 "$work/samples" | tr ' ' '\n' | { grep '^aquapath-node' || true; } | sort -t= -k2 -n | tail -1 | cut -d= -f1)
printf 'run.sh exit %s; wall %.1f s; %s samples; peak PSS of all processes %s MB; channel %s; %s %s\n' \
  "$rc" "$wall" "$n" "$peak" "$(first_last aquapath-channel)" "${biggest:-node}" "$(first_last "${biggest:-none}")"
grep -h "mean occupancy" "$work/out/logs/channel.log" 2>/dev/null | sed 's/^.*\] //' || true
# The report's own verdict on each run (its status, iterations, simulated time, frames).
[[ -f "$work/out/report.json" ]] && python3 -c '
import json, sys
for r in json.load(open(sys.argv[1]))["runs"]:
    print("report: %s %s, %s iterations, %.1f s simulated, %d frames, %d bytes" % (r["algorithm"], r["status"],
          r.get("iterations"), r.get("sim_time_s", 0.0), r["ledger"]["frames_sent"], r["ledger"]["bytes_sent"]))
' "$work/out/report.json" || true
