#!/usr/bin/env bash
# Sets up, then runs the main job: the default scenario distributed — every sensor, the robot and
# the planner a separate DDS process, every frame through the channel emulator — on the thesis'
# token sweep (OUT_DIR/report.json), then on the parallel protocol with packed frames
# (OUT_DIR/parallel/report.json), and prints both comparison tables.
# The two runs go at the same time (each its own run name, domain and discovery server: run.sh
# derives them from its pid); the second's output is held back and printed, in full, after the
# first's, so the output reads as if they had run one after the other. Exit code: the first run's
# if it failed, else the second's. A SIGINT/SIGTERM is passed on to both.
# Usage: deploy/main.sh [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$here/out}"
"$here/deploy/setup.sh"
mkdir -p "$out/parallel"
held="$(mktemp -d "${TMPDIR:-/tmp}/aquapath-main.XXXXXX")"
"$here/deploy/run.sh" "$here/deploy/scenarios/default-parallel.yaml" --algorithm all --out "$out/parallel" \
  >"$held/stdout" 2>"$held/stderr" &
second=$!
trap 'kill -INT "$second" 2>/dev/null' INT
trap 'kill -TERM "$second" 2>/dev/null' TERM
echo "== sequential schedule (the thesis' token sweep), CDR frames: deploy/scenarios/default.yaml"
first_rc=0
"$here/deploy/run.sh" "$here/deploy/scenarios/default.yaml" --algorithm all --out "$out" || first_rc=$?
second_rc=0
wait "$second" || second_rc=$?
echo
echo "== parallel schedule (spatial-reuse TDMA, local termination), packed frames: deploy/scenarios/default-parallel.yaml"
cat "$held/stderr" >&2
cat "$held/stdout"
rm -rf "$held"
((first_rc == 0)) || exit "$first_rc"
exit "$second_rc"
