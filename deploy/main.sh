#!/usr/bin/env bash
# Sets up, then runs the main job on the default scenario. Usage: deploy/main.sh [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/deploy/setup.sh"
exec "$here/build/sim/aquapath-sim" run "$here/deploy/scenarios/default.yaml" --algorithm all --out "${1:-$here/out}" --quiet
