#!/usr/bin/env bash
# Runs each libFuzzer target for a bounded time from its seed corpus (tests/fuzz/corpus/TARGET,
# regression inputs of past defects included); new inputs go to a scratch folder, never into the
# repository. A crash, a sanitizer report, a leak, an input slower than 10 s or above 2 GB fails.
#
#   tests/fuzz/run.sh BUILD_DIR SECONDS [TARGET...]     (default: every target; BUILD_DIR from deploy/fuzz.sh)
#   tests/fuzz/run.sh BUILD_DIR --seed                  re-record the agent and wire seeds (make_seeds)
#   AQUAPATH_FUZZ_RUNS=N tests/fuzz/run.sh BUILD_DIR SECONDS ...   also stop each target after N inputs
#     (whichever bound comes first; the campaign of docs/faults.md's "Fuzzing" figures)
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$1" seconds="$2"; shift 2
targets=("$@")
((${#targets[@]})) || targets=(fuzz_scenario fuzz_wire fuzz_sensor fuzz_robot fuzz_planner)
if [[ "$seconds" == --seed ]]; then
  exec "$build/tests/fuzz/make_seeds" "$here/corpus"
fi
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz/run.sh: SECONDS must be a positive whole number, not '$seconds'" >&2; exit 2; }
runs=()
if [[ -n "${AQUAPATH_FUZZ_RUNS:-}" ]]; then
  [[ "$AQUAPATH_FUZZ_RUNS" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz/run.sh: AQUAPATH_FUZZ_RUNS must be a positive whole number, not '$AQUAPATH_FUZZ_RUNS'" >&2; exit 2; }
  runs=(-runs="$AQUAPATH_FUZZ_RUNS")
fi
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
failed=()
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/$t"
  [[ -x "$exe" ]] || { echo "fuzz/run.sh: $exe not built (deploy/fuzz.sh builds it)" >&2; exit 2; }
  mkdir -p "$scratch/$t" "$here/corpus/$t"
  artifacts="${AQUAPATH_FUZZ_ARTIFACTS:-$PWD/fuzz-artifacts}/$t/"
  mkdir -p "$artifacts"
  echo "== $t: ${seconds} s${runs:+ or ${AQUAPATH_FUZZ_RUNS} inputs} from $(ls "$here/corpus/$t" | wc -l) seeds" >&2
  if ! "$exe" -max_total_time="$seconds" "${runs[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts" "$scratch/$t" "$here/corpus/$t" 2>"$scratch/$t.log"; then
    failed+=("$t")
    tail -n 40 "$scratch/$t.log" >&2
  fi
  grep -E "^stat::(number_of_executed_units|new_units_added)|^#[0-9]+.*DONE" "$scratch/$t.log" | sed "s/^/  /" >&2
done
if ((${#failed[@]})); then
  echo "fuzz/run.sh: failed: ${failed[*]} (inputs in ${AQUAPATH_FUZZ_ARTIFACTS:-$PWD/fuzz-artifacts})" >&2
  exit 1
fi
echo "fuzz/run.sh: every target ran ${seconds} s${runs:+ (or ${AQUAPATH_FUZZ_RUNS} inputs)} without a failure" >&2
