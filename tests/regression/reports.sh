#!/usr/bin/env bash
# Records every output of every shipped scenario (both modes, the scenario's own algorithm and
# `all`, plus lossy and multi-hop variants of the default) into DIR, so that a refactor can prove
# it changed nothing: record before, record after, `diff -r`.
#
#   tests/regression/reports.sh SIM DIR [SCENARIO...]   (default: deploy/scenarios/*.yaml)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
sim="$1" dir="$2"; shift 2
scenarios=("$@")
if ((${#scenarios[@]} == 0)); then
  scenarios=("$here"/deploy/scenarios/*.yaml)
  variants="${TMPDIR:-/tmp}/aquapath-regression-variants"  # a fixed path: reports name their scenario
  mkdir -p "$variants"
  # The default over a lossy channel and over a shorter range: retries, collisions, multi-hop.
  sed 's/loss: {model: none, probability: 0.0}/loss: {model: fixed, probability: 0.1}/' \
    "$here/deploy/scenarios/default.yaml" >"$variants/default-loss10.yaml"
  sed 's/range_m: 40/range_m: 25/' "$here/deploy/scenarios/default.yaml" >"$variants/default-range25.yaml"
  sed 's/loss: {model: none, probability: 0.0}/loss: {model: snr, probability: 0.0}/; s/range_m: 40/range_m: 200/' \
    "$here/deploy/scenarios/default.yaml" >"$variants/default-snr200.yaml"
  # The parallel schedule over a lossy channel: heartbeats, repeated Finals, robot retries.
  sed 's/loss: {model: none, probability: 0.0}/loss: {model: fixed, probability: 0.1}/' \
    "$here/deploy/scenarios/default-parallel.yaml" >"$variants/default-parallel-loss10.yaml"
  scenarios+=("$variants"/*.yaml)
fi
for s in "${scenarios[@]}"; do
  name="$(basename "$s" .yaml)"
  modes=(reference network)
  # Reference mode computes the posterior error every iteration: minutes for 200 sensors.
  [[ "$name" == scale-* ]] && modes=(network)
  for mode in "${modes[@]}"; do
    for alg in "" all; do
      out="$dir/$name/$mode-${alg:-own}"
      mkdir -p "$out"
      "$sim" run "$s" --mode "$mode" ${alg:+--algorithm "$alg"} --out "$out" --quiet >"$out/stdout.txt" 2>"$out/stderr.txt" ||
        echo "exit $?" >>"$out/stdout.txt"
    done
  done
done
