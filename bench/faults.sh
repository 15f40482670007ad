#!/usr/bin/env bash
# Kill sensors at many times in the 10-sensor ADAPTIVE run (thesis §5.9.5 live) and compare the
# degraded runs' posterior error with the missing-sensor scenario's reference run
# (deploy/scenarios/thesis-5-9-5-missing.yaml, sensors 4 and 9 absent) and with the same run
# without faults. Network mode, in process.
#
#   bench/faults.sh SIM [STEP_S] [SCHEDULE] [GIVE_UP_AFTER]
#     STEP_S: kill times 0, STEP_S, … up to the fault-free run's end; SCHEDULE: sequential or
#     parallel; GIVE_UP_AFTER: faults_detection.give_up_after (default: the key's, 30)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="$1" step="${2:-100}" schedule="${3:-sequential}" give_up="${4:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
base="$work/base.yaml"
sed "s/^adaptive: {\(.*\)}/adaptive: {\1, schedule: $schedule}\nchannel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40}/; /missing:/d" \
  "$here/deploy/scenarios/thesis-5-9-5-missing.yaml" >"$base"
if [[ -n "$give_up" ]]; then echo "faults_detection: {give_up_after: $give_up}" >>"$base"; fi
"$sim" run "$here/deploy/scenarios/thesis-5-9-5-missing.yaml" --mode reference --out "$work/ref" --quiet >/dev/null
"$sim" run "$base" --mode network --out "$work/clean" --quiet >/dev/null
run() {  # NAME FAULT-LINES...
  local name="$1"
  shift
  { cat "$base"; echo "faults:"; printf '  - %s\n' "$@"; } >"$work/$name.yaml"
  "$sim" run "$work/$name.yaml" --mode network --out "$work/$name" --quiet >/dev/null || true
}
end="$(python3 -c "import json;print(int(json.load(open('$work/clean/report.json'))['runs'][0]['sim_time_s']))")"
for ((t = 0; t <= end; t += step)); do
  for s in 1 2 3 4 5 6 7 8 9 10; do run "one-$s-$t" "{kind: crash, sensor: $s, at_s: $t}"; done
  for pair in "1 2" "4 5" "4 9" "9 10"; do
    set -- $pair
    run "two-$1-$2-$t" "{kind: crash, sensor: $1, at_s: $t}" "{kind: crash, sensor: $2, at_s: $t}"
  done
done
python3 - "$work" <<'PY'
import glob, json, os, sys
work = sys.argv[1]
def run(path):
    return json.load(open(os.path.join(path, "report.json")))["runs"][0]
ref = run(os.path.join(work, "ref"))["posterior_error"]["final"]
clean = run(os.path.join(work, "clean"))
print(f"missing-sensor reference (sensors 4, 9 absent): posterior {ref:.4f}")
print(f"no faults, network mode: posterior {clean['posterior_error']['final']:.4f}, {clean['sim_time_s']:.0f} s simulated")
for kind in ("one", "two"):
    rows = [run(p) for p in sorted(glob.glob(os.path.join(work, kind + "-*"))) if os.path.isdir(p)]
    status = {}
    for r in rows:
        status[r["status"]] = status.get(r["status"], 0) + 1
    post = [r["posterior_error"]["final"] for r in rows if r["status"] == "degraded"]
    sim_s = sorted(r["sim_time_s"] for r in rows if r["status"] == "degraded")
    worse = sum(1 for p in post if p > ref)
    worse_clean = sum(1 for p in post if p > clean["posterior_error"]["final"])
    print(f"{kind} sensor(s) killed: {len(rows)} runs, status {status}; degraded posterior "
          f"min {min(post):.4f} mean {sum(post)/len(post):.4f} max {max(post):.4f}; "
          f"worse than the missing reference: {worse}; worse than no faults: {worse_clean}; "
          f"simulated s min {sim_s[0]:.0f} median {sim_s[len(sim_s) // 2]:.0f} max {sim_s[-1]:.0f}")
PY
