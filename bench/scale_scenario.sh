#!/usr/bin/env bash
# Writes the scale scenario family of issue 10 (deploy/scenarios/scale-50.yaml and scale-200.yaml
# are two of them): N sensors 15 m apart at 10 m depth, V waypoints per gap, the 300 b/s modem
# with 40 m range, the robot from x = 0 to x = 15 (N + 1) at 10 m. Beyond 435 sensors the robot's
# end is past the decimetre wire's 6553.5 m: the scenario then sets channel.x_quantum_m to the
# finest of 0.2, 0.25, 0.5, 1, 2, 2.5, 5, 10 m that carries it (docs/network.md, "Positions on
# the wire"). SCHEDULE (sequential, synchronous, parallel) sets adaptive.schedule.
#
#   bench/scale_scenario.sh N [V] [SCHEDULE] > scale-N.yaml
set -euo pipefail
n="${1:?usage: scale_scenario.sh N [V] [SCHEDULE]}" v="${2:-1}" schedule="${3:-}"
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "scale_scenario.sh: N = '$n': must be a positive integer" >&2; exit 2; }
[[ "$v" =~ ^[0-9]+$ ]] || { echo "scale_scenario.sh: V = '$v': must be a non-negative integer" >&2; exit 2; }
[[ -z "$schedule" || "$schedule" =~ ^(sequential|synchronous|parallel)$ ]] ||
  { echo "scale_scenario.sh: SCHEDULE = '$schedule': must be sequential, synchronous or parallel" >&2; exit 2; }
depths="10"
for ((i = 1; i < n; ++i)); do depths+=", 10"; done
end=$((15 * (n + 1)))
quantum=""
if ((end * 10 > 65535)); then
  for q in 0.2 0.25 0.5 1 2 2.5 5 10; do
    if awk -v e="$end" -v q="$q" 'BEGIN { exit !(e / q <= 65535) }'; then quantum="$q"; break; fi
  done
  [[ -n "$quantum" ]] || { echo "scale_scenario.sh: N = $n: x = $end m needs a quantum beyond 10 m" >&2; exit 2; }
fi
cat <<YAML
# Scale test (issue 10): $n sensors 15 m apart, V = $v, on the 300 b/s modem with 40 m range.
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors:
  spacing_m: 15
  depths_m: [$depths]
robot_waypoints: {per_gap: $v, depths_m: 10}
algorithm: adaptive
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300${schedule:+, schedule: $schedule}}
robot:
  start: {x_m: 0, z_m: 10}
  end: {x_m: $end, z_m: 10}
channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40${quantum:+, x_quantum_m: $quantum}}
YAML
