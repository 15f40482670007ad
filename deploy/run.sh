#!/usr/bin/env bash
# Runs a scenario as separate DDS processes: the channel emulator (time master), the planner,
# the robot and the sensor nodes; writes the same report as `aquapath-sim run --mode network`.
#
#   deploy/run.sh SCENARIO [--algorithm NAME] [--out DIR] [--per-process K] [--run NAME] [--domain D]
#                 [--step-timeout S] [--real-time SCALE] [--discovery-server]
#
# --per-process K hosts K sensor agents in each node process (default 1: one process per sensor).
# Every process it starts is stopped on exit, Ctrl-C or failure; logs go to DIR/logs/.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${AQUAPATH_BIN:-$here/build}"

usage() { sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 2; }
[[ $# -ge 1 ]] || usage
scenario="$1"; shift
algorithm="" out="$here/out" per_process=1 run="aq$$" domain=$(( $$ % 100 + 100 )) step_timeout=30 real_time=0 discovery_server=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --algorithm) algorithm="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --per-process) per_process="$2"; shift 2 ;;
    --run) run="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --step-timeout) step_timeout="$2"; shift 2 ;;
    --real-time) real_time="$2"; shift 2 ;;
    --discovery-server) discovery_server=1; shift ;;
    -h|--help) usage ;;
    *) echo "run.sh: unknown option '$1'" >&2; usage ;;
  esac
done
[[ -f "$scenario" ]] || { echo "run.sh: no scenario file '$scenario'" >&2; exit 2; }
[[ "$per_process" =~ ^[1-9][0-9]*$ ]] || { echo "run.sh: --per-process must be a positive integer, not '$per_process'" >&2; exit 2; }
for b in aquapath-channel aquapath-node aquapath-robot aquapath-planner aquapath-sim; do
  [[ -x "$(find "$bin" -name "$b" -type f | head -1)" ]] || { echo "run.sh: $b not built in $bin (run deploy/setup.sh)" >&2; exit 2; }
done
exe() { find "$bin" -name "$1" -type f | head -1; }

mapfile -t ids < <("$(exe aquapath-sim)" sensor-ids "$scenario") || { echo "run.sh: cannot read the scenario" >&2; exit 2; }
[[ ${#ids[@]} -gt 0 ]] || { echo "run.sh: the scenario has no sensors" >&2; exit 2; }
# The processes the run needs: the same answer the channel emulator waits for (core/run/roles.h).
roles_text="$("$(exe aquapath-sim)" roles "$scenario" ${algorithm:+--algorithm "$algorithm"})" ||
  { echo "run.sh: cannot tell the roles of the scenario's run" >&2; exit 2; }
mapfile -t roles <<<"$roles_text"
needs() { local r; for r in "${roles[@]}"; do [[ "$r" == "$1" ]] && return 0; done; return 1; }

mkdir -p "$out/logs"
rm -f "$out/report.json"
pids=()
cleanup() {
  trap - EXIT INT TERM
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [[ $alive -eq 0 ]] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  wait 2>/dev/null
}
trap 'cleanup; exit 130' INT TERM
trap cleanup EXIT

common=(--scenario "$scenario" --run "$run" --domain "$domain")
# Every participant announces itself only to as many participant ids as the run starts (plus a
# few spare; dds/initial_peers.h), not to all 256 of the domain.
participants=1  # the channel emulator
needs sensor && participants=$((participants + (${#ids[@]} + per_process - 1) / per_process))
needs planner && participants=$((participants + 1))
needs robot && participants=$((participants + 1))
((participants <= 256)) || participants=256
export AQUAPATH_PARTICIPANTS="$participants"
if [[ $discovery_server -eq 1 ]]; then
  # fastdds-tools' discovery server on loopback; every participant becomes its client.
  command -v fast-discovery-server >/dev/null || { echo "run.sh: --discovery-server needs fastdds-tools (deploy/setup.sh installs it)" >&2; exit 2; }
  ds_port=$(( 20000 + domain * 7 ))
  # UDPv4 on 127.0.0.1 only: no shared-memory transport (nothing left in /dev/shm), no traffic off the host.
  cat >"$out/logs/discovery-server.xml" <<XML
<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="aquapath_discovery_server" is_default_profile="true">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address><port>$ds_port</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <userTransports><transport_id>loopback_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
XML
  fast-discovery-server -x "aquapath_discovery_server@$out/logs/discovery-server.xml" >"$out/logs/discovery.log" 2>&1 & pids+=("$!")
  export AQUAPATH_DISCOVERY_SERVER="127.0.0.1:$ds_port"
  sleep 0.5
fi
"$(exe aquapath-channel)" "${common[@]}" ${algorithm:+--algorithm "$algorithm"} --out "$out" --step-timeout "$step_timeout" --real-time "$real_time" >"$out/logs/channel.out" 2>"$out/logs/channel.log" &
channel=$!
pids+=("$channel")
if needs planner; then
  "$(exe aquapath-planner)" "${common[@]}" 2>"$out/logs/planner.log" & pids+=("$!")
fi
if needs robot; then
  "$(exe aquapath-robot)" "${common[@]}" 2>"$out/logs/robot.log" & pids+=("$!")
fi
if needs sensor; then
  for ((i = 0; i < ${#ids[@]}; i += per_process)); do
    group=$(IFS=,; echo "${ids[*]:i:per_process}")
    "$(exe aquapath-node)" "${common[@]}" --sensors "$group" 2>"$out/logs/node-${group//,/_}.log" & pids+=("$!")
  done
fi
echo "run.sh: run '$run' on domain $domain: ${#pids[@]} processes (channel pid $channel); logs in $out/logs" >&2

wait "$channel"
rc=$?
cat "$out/logs/channel.out"
if [[ $rc -ne 0 && $rc -ne 3 ]]; then
  echo "run.sh: the channel emulator failed (exit $rc):" >&2
  tail -5 "$out/logs/channel.log" >&2
fi
exit $rc
