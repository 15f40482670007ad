#!/usr/bin/env bash
# Sets up, then runs the main job: the default scenario distributed — every sensor, the robot and
# the planner a separate DDS process, every frame through the channel emulator — on the thesis'
# token sweep (OUT_DIR/report.json), then on the parallel protocol with packed frames
# (OUT_DIR/parallel/report.json), and prints both comparison tables.
# Usage: deploy/main.sh [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$here/out}"
"$here/deploy/setup.sh"
echo "== sequential schedule (the thesis' token sweep), CDR frames: deploy/scenarios/default.yaml"
"$here/deploy/run.sh" "$here/deploy/scenarios/default.yaml" --algorithm all --out "$out"
echo
echo "== parallel schedule (spatial-reuse TDMA, local termination), packed frames: deploy/scenarios/default-parallel.yaml"
exec "$here/deploy/run.sh" "$here/deploy/scenarios/default-parallel.yaml" --algorithm all --out "$out/parallel"
