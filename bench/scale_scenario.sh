#!/usr/bin/env bash
# Writes the scale scenario family of issue 10 (deploy/scenarios/scale-50.yaml and scale-200.yaml
# are two of them): N sensors 15 m apart at 10 m depth, V waypoints per gap, the 300 b/s modem
# with 40 m range, the robot from x = 0 to x = 15 (N + 1) at 10 m.
#
#   bench/scale_scenario.sh N [V] > scale-N.yaml
set -euo pipefail
n="${1:?usage: scale_scenario.sh N [V]}" v="${2:-1}"
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "scale_scenario.sh: N = '$n': must be a positive integer" >&2; exit 2; }
[[ "$v" =~ ^[0-9]+$ ]] || { echo "scale_scenario.sh: V = '$v': must be a non-negative integer" >&2; exit 2; }
depths="10"
for ((i = 1; i < n; ++i)); do depths+=", 10"; done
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
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300}
robot:
  start: {x_m: 0, z_m: 10}
  end: {x_m: $((15 * (n + 1))), z_m: 10}
channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40}
YAML
