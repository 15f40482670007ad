#!/usr/bin/env bash
# System tests of how a node process knows the channel emulator is alive (ctest -R system.liveness):
#   liveness.sh CASE BUILD_DIR SOURCE_DIR
# Silence is not death: a node waits for its turn as long as DDS shows the run's emulator (its
# RunOrder writer matched); it gives up, exit 4 with a message naming why, when the emulator never
# appears (--idle-timeout) or is gone (unmatched: it ended, or its participant's lease expired) for
# --gone-timeout. The participants here use a 2 s lease (a copy of deploy/fastdds_profiles.xml), so
# that a SIGKILLed emulator is found gone in seconds.
# gone:   a node idle for 4x its --idle-timeout while the emulator waits (for nodes that never come)
#         keeps running; the emulator SIGKILLed, the node exits 4 within the lease + --gone-timeout
#         (+ a bound for a loaded machine), saying the emulator is gone
# server: the same through a discovery server (fast-discovery-server; SKIP without it): the server
#         finds the killed emulator's lease expired and unmatches it at the node
# never:  a node with no emulator exits 4 after --idle-timeout, saying none appeared
set -uo pipefail
case_name="$1" build="$2" src="$3"
work="$(mktemp -d)"
run="live${case_name}$$"
domain=$(( ($$ % 60) + 100 ))
mine=()  # pids this script started
cleanup() {
  local p
  for p in "${mine[@]}"; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for l in "$work"/*.log; do [[ -f "$l" ]] && { echo "== $l"; tail -n 8 "$l"; }; done; exit 1; }
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
wait_log() {  # wait_log FILE PATTERN SECONDS
  for _ in $(seq $(( $3 * 10 ))); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
  fail "'$2' did not appear in $1 within $3 s"
}
# A 2 s lease, announced every 0.5 s (the shipped profile: 20 s and 3 s).
sed -e 's#<leaseDuration><sec>20</sec></leaseDuration>#<leaseDuration><sec>2</sec></leaseDuration>#' \
  -e 's#<leaseAnnouncement><sec>3</sec></leaseAnnouncement>#<leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>#' \
  "$src/deploy/fastdds_profiles.xml" >"$work/profiles.xml"
grep -q '<sec>2</sec></leaseDuration>' "$work/profiles.xml" || fail "could not shorten the lease in the profile copy"
export FASTRTPS_DEFAULT_PROFILES_FILE="$work/profiles.xml"
cp "$src/tests/system/small.yaml" "$work/small.yaml"
common=(--scenario "$work/small.yaml" --run "$run" --domain "$domain")
idle=2 gone=1
# A loaded 2-core machine (parallel builds): discovery and the lease check may lag.
bound_ms=8000

case "$case_name" in
  gone | server)
    if [[ $case_name == server ]]; then
      command -v fast-discovery-server >/dev/null || { echo "SKIP: fast-discovery-server not installed"; exit 0; }
      port=$(( 21000 + domain * 7 ))
      # UDPv4 only: a server on the default transports leaves its shared-memory files behind.
      "$src/deploy/discovery_server_xml.sh" 127.0.0.1 "$port" >"$work/server.xml"
      fast-discovery-server -x "aquapath_discovery_server@$work/server.xml" >"$work/server.log" 2>&1 &
      mine+=("$!")
      wait_log "$work/server.log" "Server is running" 20
      export AQUAPATH_DISCOVERY_SERVER="127.0.0.1:$port"
    fi
    # The emulator waits (up to its start-up timeout) for the hellos of small.yaml's five sensors;
    # only sensors 1-3 come, so it stays alive and silent to them.
    "$build/channel_emulator/aquapath-channel" "${common[@]}" --algorithm depth --claim-window 1 \
      --startup-timeout 300 --out "$work/ch" >/dev/null 2>"$work/channel.log" &
    emulator=$!; mine+=("$emulator")
    wait_log "$work/channel.log" "waiting for" 60
    "$build/node/aquapath-node" "${common[@]}" --sensors 1-3 --idle-timeout "$idle" --gone-timeout "$gone" \
      2>"$work/node.log" &
    node=$!; mine+=("$node")
    wait_log "$work/node.log" "up:" 60
    # Silent for 4x the idle timeout (the old rule gave up after --idle-timeout of silence).
    sleep $(( 4 * idle ))
    kill -0 "$node" 2>/dev/null || fail "the node gave up while the emulator was alive"
    kill -0 "$emulator" 2>/dev/null || fail "the emulator ended before it was killed: the test proves nothing"
    grep -q "giving up" "$work/node.log" && fail "the node says it gives up while the emulator is alive"
    t0=$(now_ms)
    kill -KILL "$emulator"
    wait "$node"
    rc=$?
    elapsed=$(( $(now_ms) - t0 ))
    wait "$emulator" 2>/dev/null
    echo "node: exit $rc ${elapsed} ms after the emulator was SIGKILLed (lease 2 s, --gone-timeout $gone s)"
    [[ $rc -eq 4 ]] || fail "the node exited $rc after its emulator was killed, expected 4"
    (( elapsed >= gone * 1000 )) || fail "the node gave up ${elapsed} ms after the kill, before its ${gone} s --gone-timeout"
    (( elapsed < 2000 + gone * 1000 + bound_ms )) ||
      fail "the node took ${elapsed} ms to give up (lease 2 s + --gone-timeout ${gone} s + ${bound_ms} ms)"
    grep -q "channel emulator of run '$run' is gone" "$work/node.log" || fail "the node does not say the emulator is gone"
    ;;
  never)
    t0=$(now_ms)
    "$build/node/aquapath-node" "${common[@]}" --sensors 1-3 --idle-timeout "$idle" --gone-timeout "$gone" \
      2>"$work/node.log"
    rc=$?
    elapsed=$(( $(now_ms) - t0 ))
    echo "node without an emulator: exit $rc after ${elapsed} ms (--idle-timeout $idle s)"
    [[ $rc -eq 4 ]] || fail "a node without an emulator exited $rc, expected 4"
    (( elapsed >= idle * 1000 )) || fail "the node gave up after ${elapsed} ms, before its ${idle} s --idle-timeout"
    (( elapsed < idle * 1000 + bound_ms )) || fail "the node took ${elapsed} ms to give up (bound ${idle} s + ${bound_ms} ms)"
    grep -q "no channel emulator of run '$run' appeared on domain $domain in" "$work/node.log" ||
      fail "the node does not say that no emulator appeared"
    ;;
  *) fail "unknown case '$case_name'" ;;
esac
echo "PASS: liveness $case_name"
