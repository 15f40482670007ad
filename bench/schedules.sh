#!/usr/bin/env bash
# The schedules side by side as the network grows: sequential (the thesis' token sweep) and
# parallel (spatial-reuse TDMA, local termination), CDR and packed frames, for Alg. 1 and
# ADAPTIVE, in network mode over the thesis' modem (300 b/s, 8-byte overhead, 40 m range, no
# loss). Sensors 15 m apart at 10 m, V = 1, α 0.1, k 2000, hops 1 (the scale-*.yaml family).
# Usage: bench/schedules.sh [SIM] [N ...]   (default: build/sim/aquapath-sim 10 50 200)
# Prints a Markdown table; needs python3 to read the reports.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="${1:-$here/build/sim/aquapath-sim}"
shift || true
sizes=("$@")
((${#sizes[@]})) || sizes=(10 50 200)
command -v python3 >/dev/null || { echo "schedules.sh: needs python3 (apt-get install python3)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

scenario() {  # N SCHEDULE CODEC
  local n=$1 depths
  depths=$(printf '10, %.0s' $(seq "$n")); depths=${depths%, }
  cat <<YAML
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors: {spacing_m: 15, depths_m: [$depths]}
robot_waypoints: {per_gap: 1, depths_m: 10}
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300, schedule: $2}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: $((15 * (n + 1))), z_m: 10}}
channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40, codec: $3}
YAML
}

echo "| sensors | algorithm | schedule | codec | status | iterations / rounds | bytes | frames | collisions | sim time (s) | posterior | wall (s) |"
echo "|---:|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|"
for n in "${sizes[@]}"; do
  for algorithm in depth adaptive; do
    for combo in "sequential cdr" "parallel cdr" "parallel packed"; do
      read -r schedule codec <<<"$combo"
      name="$work/$n-$algorithm-$schedule-$codec"
      scenario "$n" "$schedule" "$codec" >"$name.yaml"
      start=$(date +%s.%N)
      "$sim" run "$name.yaml" --algorithm "$algorithm" --mode network --out "$name" >/dev/null 2>&1 || true
      wall=$(echo "$(date +%s.%N) - $start" | bc)
      python3 - "$name/report.json" "$n" "$algorithm" "$schedule" "$codec" "$wall" <<'PY'
import json, sys
path, n, algorithm, schedule, codec, wall = sys.argv[1:]
try:
    r = json.load(open(path))["runs"][0]
except Exception as e:
    print(f"| {n} | {algorithm} | {schedule} | {codec} | no report | | | | | | | {float(wall):.1f} |"); sys.exit()
l = r["ledger"]
print(f"| {n} | {algorithm} | {schedule} | {codec} | {r['status']} | {r['iterations']} | {l['bytes_sent']:,} | "
      f"{l['frames_sent']:,} | {l['frames_collided']} | {r['sim_time_s']:,.0f} | {r['posterior_error']['final']:.4f} | {float(wall):.1f} |")
PY
    done
  done
done
