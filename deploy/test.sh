#!/usr/bin/env bash
# Sets up, then runs every test through ctest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/deploy/setup.sh"
cd "$here/build"
ctest --output-on-failure -j 2 --timeout 600
