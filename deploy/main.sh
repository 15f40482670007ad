#!/usr/bin/env bash
# Sets up, then runs the main job: the default scenario distributed — every sensor, the robot and
# the planner a separate DDS process, every frame through the channel emulator — and prints the
# comparison table. Usage: deploy/main.sh [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/deploy/setup.sh"
exec "$here/deploy/run.sh" "$here/deploy/scenarios/default.yaml" --algorithm all --out "${1:-$here/out}"
