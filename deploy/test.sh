#!/usr/bin/env bash
# CI: sets up, runs every test through ctest (Release build), then the sanitizer build: the
# non-system tests under ASan+UBSan and each libFuzzer target for a bounded time (deploy/fuzz.sh).
#   deploy/test.sh            (env AQUAPATH_FUZZ_SECONDS: seconds per fuzz target, default 10;
#                              AQUAPATH_SANITIZERS=0 skips the sanitizer build)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/deploy/setup.sh"
# setup.sh installed Cyclone DDS: here its interop test must run, not be skipped.
export AQUAPATH_REQUIRE_INTEROP=1
(cd "$here/build" && ctest --output-on-failure -j 2 --timeout 600)
if [[ "${AQUAPATH_SANITIZERS:-1}" != 0 ]]; then
  "$here/deploy/fuzz.sh" --tests --fuzz "${AQUAPATH_FUZZ_SECONDS:-10}"
fi
