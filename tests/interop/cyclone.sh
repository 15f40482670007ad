#!/usr/bin/env bash
# Interop with Eclipse Cyclone DDS (ctest -R interop.cyclone): during a distributed run
# (deploy/run.sh, the 5-sensor scenario of the system tests, ADAPTIVE), two Cyclone DDS
# participants built with idlc (tests/interop/CMakeLists.txt) subscribe:
#   aquapath-cyclone          idl/aquapath.idl: aquapath/<run>/modem/tx/DepthUpdate, the results on
#                             aquapath/<run>/truth/*Result, and two probe writers offering XCDR1 / XCDR2;
#   aquapath-cyclone-swapped  tests/interop/swapped.idl (seq and iteration swapped): matches by
#                             type name and reads the swapped fields (docs/dds.md states the limit).
# Then `aquapath-cyclone compare` checks every frame count and byte count per node against the
# report's ledger, every result against report.json, and the mismatched reader as above.
#   cyclone.sh BUILD_DIR SOURCE_DIR     cyclone.sh --absent (Cyclone DDS not found at configure time)
set -uo pipefail
if [[ "${1:-}" == --absent ]]; then
  if [[ "${AQUAPATH_REQUIRE_INTEROP:-0}" == 1 ]]; then
    echo "FAIL: Cyclone DDS was not found when the build was configured, and AQUAPATH_REQUIRE_INTEROP=1 (CI)"
    exit 1
  fi
  echo "SKIP: Cyclone DDS not found (apt-get install cyclonedds-dev cyclonedds-tools, or deploy/setup.sh; then reconfigure)"
  exit 0
fi
build="$1" src="$2"
tools="$build/tests/interop"
work="$(mktemp -d)"
run="interop$$"
domain=$(( ($$ % 50) + 110 ))
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
[[ -n "${AQUAPATH_KEEP_WORK:-}" ]] && trap 'for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; echo "kept $work"' EXIT
fail() {
  echo "FAIL: $*"
  local f
  for f in "$work"/*.err "$work"/dds/logs/channel.log; do [[ -f "$f" ]] && { echo "--- $f"; tail -n 5 "$f"; }; done
  exit 1
}

# Cyclone DDS on loopback: the interface named (it picks a non-loopback one otherwise), multicast
# forced on (lo has no MULTICAST flag), and 127.0.0.1 as a unicast peer announced to every 200 ms:
# aquapath's participants send no multicast and announce themselves only to participant ids
# 0 .. participants of the run, so Cyclone must find them (the discovery ports of ids 0 .. 31 on
# 127.0.0.1) and take none of those ids itself (ParticipantIndex none: a port of its own; with
# "auto" the listeners took ids 0 and 1 and the run's own discovery failed: a sensor never got its
# first step). A node's writers deliver their history to a reader that matches before they go;
# --real-time 150 keeps the run's processes up for at least 583.4 s / 150 = 3.9 s (the same
# results, ctest -R system.realtime), time enough for the listeners to find them all.
export CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces></General><Discovery><Peers><Peer Address="127.0.0.1"/></Peers><ParticipantIndex>none</ParticipantIndex><MaxAutoParticipantIndex>31</MaxAutoParticipantIndex><SPDPInterval>200ms</SPDPInterval></Discovery></Domain></CycloneDDS>'

cp "$src/tests/system/small.yaml" "$work/small.yaml"

listen() {  # listen TOOL NAME ARGS...: starts TOOL listen in the background, waits until its readers exist
  local tool="$1" name="$2"; shift 2
  "$tools/$tool" listen --run "$run" --domain "$domain" --out "$work/$name.json" "$@" >"$work/$name.out" 2>"$work/$name.err" &
  pids+=($!)
  local i
  for i in $(seq 100); do grep -q ready "$work/$name.out" 2>/dev/null && return 0; kill -0 $! 2>/dev/null || break; sleep 0.05; done
  fail "$tool did not start"
}
# The run has 5 sensors and the robot: 6 results. The listeners end once those are in and every
# writer of the run has gone, or after 120 s (then the comparison fails and says so).
listen aquapath-cyclone full --results 6 --timeout ${AQUAPATH_INTEROP_TIMEOUT:-120} --probe-writers
full=${pids[-1]}
listen aquapath-cyclone-swapped swapped --timeout ${AQUAPATH_INTEROP_TIMEOUT:-120}

start=$(date +%s%N)
AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/small.yaml" --algorithm adaptive --run "$run" \
  --domain "$domain" --real-time 150 --out "$work/dds" >/dev/null 2>"$work/run.err" || fail "run.sh exited $?"
echo "run.sh took $(( ($(date +%s%N) - start) / 1000000 )) ms"
# The full reader ends by itself (bounded by its --timeout); the others are then told to.
wait "$full" || fail "aquapath-cyclone listen exited $?"
for p in "${pids[@]:1}"; do kill -INT "$p" 2>/dev/null; done
for p in "${pids[@]:1}"; do wait "$p" || fail "a listener exited $?"; done
pids=()
"$tools/aquapath-cyclone" compare "$work/full.json" "$work/dds/report.json" --swapped "$work/swapped.json" \
  --frame-overhead 8 || fail "what Cyclone DDS read differs from report.json"
echo "PASS: interop.cyclone"
