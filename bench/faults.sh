#!/usr/bin/env bash
# Kill sensors at many times in the 10-sensor ADAPTIVE run (thesis §5.9.5 live) and compare the
# degraded runs' posterior error with (a) each killed set's own missing-sensor reference (the same
# network in reference mode with those sensors crashed at 0 s, i.e. never there: §5.9.5), (b) the
# shipped missing-sensor scenario's reference run (deploy/scenarios/thesis-5-9-5-missing.yaml,
# sensors 4 and 9 absent) and (c) the same run without faults. Network mode, in process.
#
#   bench/faults.sh SIM [STEP_S] [SCHEDULE] [GIVE_UP_AFTER] [MODE]
#     STEP_S: kill times 0, STEP_S, … up to the fault-free run's end; SCHEDULE: sequential or
#     parallel; GIVE_UP_AFTER: faults_detection.give_up_after (default: the key's, 30);
#     MODE: network (default), or reference: the kills are crashes at iterations 2, 2 + STEP, …
#     up to the fault-free run's iterations (sequential only: reference mode has no clock)
#
# Per comparison it prints how many runs are worse / better and the worst margin (the largest
# amount by which a run is worse), for every kill and split at the fault-free run's convergence
# (a kill after it finds the network stopped: see docs/faults.md, "re-opening the adaptation"),
# then against the own reference per kill time, and names the runs worse than their own reference
# (one-SENSOR-T, two-A-B-T).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="$1" step="${2:-100}" schedule="${3:-sequential}" give_up="${4:-}" mode="${5:-network}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
base="$work/base.yaml"
sed "s/^adaptive: {\(.*\)}/adaptive: {\1, schedule: $schedule}\nchannel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40}/; /missing:/d" \
  "$here/deploy/scenarios/thesis-5-9-5-missing.yaml" >"$base"
if [[ -n "$give_up" ]]; then echo "faults_detection: {give_up_after: $give_up}" >>"$base"; fi
"$sim" run "$here/deploy/scenarios/thesis-5-9-5-missing.yaml" --mode reference --out "$work/ref" --quiet >/dev/null
"$sim" run "$base" --mode network --out "$work/clean" --quiet >/dev/null
run() {  # MODE NAME FAULT-LINES...
  local mode="$1" name="$2"
  shift 2
  { cat "$base"; echo "faults:"; printf '  - %s\n' "$@"; } >"$work/$name.yaml"
  "$sim" run "$work/$name.yaml" --mode "$mode" --out "$work/$name" --quiet >/dev/null || true
}
pairs=("1 2" "4 5" "4 9" "9 10")
# Each killed set's own missing-sensor reference: crashed at 0 in reference mode.
for s in 1 2 3 4 5 6 7 8 9 10; do run reference "ref-one-$s" "{kind: crash, sensor: $s, at_s: 0}"; done
for pair in "${pairs[@]}"; do
  set -- $pair
  run reference "ref-two-$1-$2" "{kind: crash, sensor: $1, at_s: 0}" "{kind: crash, sensor: $2, at_s: 0}"
done
if [[ "$mode" == reference ]]; then
  "$sim" run "$base" --mode reference --out "$work/clean" --quiet >/dev/null
  end="$(python3 -c "import json;print(json.load(open('$work/clean/report.json'))['runs'][0]['iterations'])")"
  first=2 at=at_iteration
else
  end="$(python3 -c "import json;print(int(json.load(open('$work/clean/report.json'))['runs'][0]['sim_time_s']))")"
  first=0 at=at_s
fi
for ((t = first; t <= end; t += step)); do
  for s in 1 2 3 4 5 6 7 8 9 10; do run "$mode" "one-$s-$t" "{kind: crash, sensor: $s, $at: $t}"; done
  for pair in "${pairs[@]}"; do
    set -- $pair
    run "$mode" "two-$1-$2-$t" "{kind: crash, sensor: $1, $at: $t}" "{kind: crash, sensor: $2, $at: $t}"
  done
done
python3 - "$work" "$mode" <<'PY'
import glob, json, os, re, sys
work, mode = sys.argv[1], sys.argv[2]
def run(path):
    return json.load(open(os.path.join(path, "report.json")))["runs"][0]
ref = run(os.path.join(work, "ref"))["posterior_error"]["final"]
clean = run(os.path.join(work, "clean"))
clean_post = clean["posterior_error"]["final"]
# Reference mode has no clock: its kills are at iterations, split at the fault-free run's last.
converged_s = clean["iterations"] if mode == "reference" else clean["sim_time_converged_s"]
unit = "" if mode == "reference" else " s"
when_word = "iteration " if mode == "reference" else ""

own_ref = {}
for p in glob.glob(os.path.join(work, "ref-*")):
    if os.path.isdir(p):
        own_ref[os.path.basename(p)[4:]] = run(p)["posterior_error"]["final"]
print(f"missing-sensor reference (sensors 4, 9 absent): posterior {ref:.4f}")
if mode == "reference":
    print(f"no faults, reference mode: posterior {clean_post:.4f}, {converged_s} iterations")
else:
    print(f"no faults, network mode: posterior {clean_post:.4f}, converged at {converged_s:.0f} s, "
          f"{clean['sim_time_s']:.0f} s simulated")
print("own missing-sensor references (crashed at 0, reference mode): " +
      ", ".join(f"{k} {v:.4f}" for k, v in sorted(own_ref.items(), key=lambda kv: [int(x) for x in kv[0].split('-')[1:]])))
def compare(label, pairs):  # pairs: (posterior, reference)
    if not pairs:
        return f"{label}: no runs"
    worse = sum(1 for p, r in pairs if p > r)
    better = sum(1 for p, r in pairs if p < r)
    margin = max(p - r for p, r in pairs)
    return f"{label}: worse {worse}, better {better}, worst margin {margin:+.4f}"
for kind in ("one", "two"):
    rows = []
    for p in sorted(glob.glob(os.path.join(work, kind + "-*"))):
        if not os.path.isdir(p):
            continue
        name = os.path.basename(p)
        killed, t = name.rsplit("-", 1)
        rows.append((run(p), own_ref[killed], int(t), name))
    status = {}
    for r, *_ in rows:
        status[r["status"]] = status.get(r["status"], 0) + 1
    deg = [(r, own, t) for r, own, t, _ in rows if r["status"] == "degraded"]
    worse = [(n, r["posterior_error"]["final"] - own) for r, own, _, n in rows
             if r["status"] == "degraded" and r["posterior_error"]["final"] > own]
    post = [r["posterior_error"]["final"] for r, _, _ in deg]
    sim_s = sorted(r.get("sim_time_s", 0.0) for r, _, _ in deg)
    print(f"{kind} sensor(s) killed: {len(rows)} runs, status {status}; degraded posterior "
          f"min {min(post):.4f} mean {sum(post)/len(post):.4f} max {max(post):.4f}; "
          f"simulated s min {sim_s[0]:.0f} median {sim_s[len(sim_s) // 2]:.0f} max {sim_s[-1]:.0f}")
    for when, sel in (("all kills", lambda t: True),
                      (f"kills before {when_word}{converged_s:.0f}{unit}", lambda t: t < converged_s),
                      (f"kills from {when_word}{converged_s:.0f}{unit}", lambda t: t >= converged_s)):
        part = [(r["posterior_error"]["final"], own) for r, own, t in deg if sel(t)]
        if not part:
            continue
        print(f"  {when} ({len(part)}): " + "; ".join([
            compare("vs own reference", part),
            compare(f"vs 4-and-9 reference {ref:.4f}", [(p, ref) for p, _ in part]),
            compare(f"vs no faults {clean_post:.4f}", [(p, clean_post) for p, _ in part])]))
    # Per kill time, against each run's own reference only.
    for t in sorted({t for _, _, t in deg}):
        print(f"    kills at {when_word}{t}{unit} ({sum(1 for *_, u in deg if u == t)}): " +
              compare("vs own reference", [(r["posterior_error"]["final"], own) for r, own, u in deg if u == t]))
    print("  worse than own reference: " + (", ".join(f"{n} ({m:+.4f})" for n, m in worse) or "none"))
PY
