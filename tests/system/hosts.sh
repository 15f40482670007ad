#!/usr/bin/env bash
# Several hosts (issue 11 items 2, 3, 6 and docs/dds.md's checklist), emulated by Linux network
# namespaces: four "hosts" (emu, agents, s1, s2; case server adds ds) with one veth pair each to a bridge in a fifth
# namespace (the switch). Nothing else is connected to them, and nothing is created outside them.
# Everything is removed on exit, also on failure (trap). Needs root (CI runs as root); where
# `ip netns add` is not permitted it prints SKIP and passes.
#   hosts.sh CASE BUILD_DIR SOURCE_DIR
# hosts: run.sh --hosts places the emulator on emu, robot and planner on agents, the sensors on
#        s1 and s2; the report equals `aquapath-sim run --mode network`; the traffic went over the
#        links; prints the wall time against the same run on one host.
# server: the same through a discovery server on a fifth host, ds (--discovery-server HOST:PORT).
# tool:  an adaptive run on emu with --interface, --peers, --profiles (lease 7 s) and --ros2 (domain from
#        ROS_DOMAIN_ID), watched from agents as a DDS tool would: aquapath-probe discovers the
#        participants with the profile's lease and the ROS 2 topic and type names, and a tshark
#        capture with docs/dds.md's display filter lists the same names; the report is unchanged.
set -uo pipefail
case_name="$1" build="$2" src="$3"
sim="$build/sim/aquapath-sim"
work="$(mktemp -d)"
tag="aq$$"  # prefix of every namespace and link this test makes
run="sys${case_name}$$"
domain=$(( ($$ % 60) + 160 ))
namespaces=()
pids_started=()
shm_before=$(ls /dev/shm | wc -l)
cleanup() {
  local p ns
  for p in "${pids_started[@]}"; do kill -KILL "$p" 2>/dev/null; done
  [[ -f "$work/dds/logs/pids" ]] && while read -r p _; do kill -KILL "$p" 2>/dev/null; done <"$work/dds/logs/pids"
  for ns in "${namespaces[@]}"; do ip netns del "$ns" 2>/dev/null; done
  [[ -n "${AQUAPATH_TEST_KEEP:-}" ]] && echo "kept $work" || rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; [[ -d "$work/dds/logs" ]] && tail -n 5 "$work"/dds/logs/*.log; exit 1; }

if [[ $(id -u) -ne 0 ]] || ! ip netns add "${tag}sw" 2>/dev/null; then
  echo "SKIP: ip netns not permitted here (needs root and network namespaces); the multi-host test did not run"
  exit 0
fi
namespaces+=("${tag}sw")
ip -n "${tag}sw" link add br0 type bridge && ip -n "${tag}sw" link set br0 up || fail "cannot make the bridge"
hosts=(emu agents s1 s2)
[[ "$case_name" == server ]] && hosts+=(ds)  # 10.77.0.5: the discovery server's host, no aquapath process
for i in "${!hosts[@]}"; do
  ns="${tag}${hosts[$i]}"
  ip netns add "$ns" || fail "cannot add namespace $ns"
  namespaces+=("$ns")
  ip link add "${tag}v$i" netns "$ns" type veth peer name "p$i" netns "${tag}sw" || fail "cannot make a veth pair"
  ip -n "$ns" link set "${tag}v$i" name eth0
  ip -n "$ns" addr add "10.77.0.$((i + 1))/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set lo up  # the host's own address is delivered through lo
  ip -n "${tag}sw" link set "p$i" master br0
  ip -n "${tag}sw" link set "p$i" up
done

cp "$src/tests/system/small.yaml" "$work/small.yaml"
cat >"$work/hosts.txt" <<EOF2
# NAME  ADDRESS    ROLES          LAUNCHER
emu     10.77.0.1  channel        ip netns exec ${tag}emu
agents  10.77.0.2  robot,planner  ip netns exec ${tag}agents
s1      10.77.0.3  sensors        ip netns exec ${tag}s1
s2      10.77.0.4  sensors        ip netns exec ${tag}s2
EOF2
algorithm=voronoi  # every role: sensors, robot and planner
[[ "$case_name" == tool ]] && algorithm=adaptive  # the depth controller's DepthUpdate traffic
"$sim" run "$work/small.yaml" --algorithm "$algorithm" --mode network --quiet --out "$work/sim" >/dev/null ||
  fail "aquapath-sim failed"
ms() { echo $(( $(date +%s%N) / 1000000 )); }
# Packets each host's link carried (the switch's side of its veth pair).
link_packets() { ip -n "${tag}sw" -s link show "p$1" | awk '/RX:/ { getline; rx = $2 } /TX:/ { getline; tx = $2 } END { print rx + tx }'; }

case "$case_name" in
  hosts|server)
    extra=()
    if [[ "$case_name" == server ]]; then
      port=$(( 21000 + domain ))
      # As docs/dds.md says: UDPv4 on the host's address only (no shared-memory segments left behind).
      "$src/deploy/discovery_server_xml.sh" 10.77.0.5 "$port" >"$work/server.xml"
      ip netns exec "${tag}ds" fast-discovery-server -x "aquapath_discovery_server@$work/server.xml" >"$work/server.log" 2>&1 &
      pids_started+=($!)
      for _ in $(seq 50); do grep -q "Server is running" "$work/server.log" && break; sleep 0.1; done
      grep -q "Server is running" "$work/server.log" || fail "the discovery server did not start: $(cat "$work/server.log")"
      server_pid=$!
      extra=(--discovery-server "10.77.0.5:$port")
    else
      # the same run on one host, for the wall time
      t0=$(ms)
      AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/small.yaml" --algorithm "$algorithm" --run "${run}l" \
        --domain "$domain" --out "$work/local" >/dev/null 2>"$work/local.err" || fail "run.sh on one host exited $?"
      single_ms=$(( $(ms) - t0 ))
      "$sim" compare-reports "$work/local/report.json" "$work/sim/report.json" || fail "the one-host report differs"
    fi
    for i in "${!hosts[@]}"; do before[$i]=$(link_packets "$i"); done
    t0=$(ms)
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/small.yaml" --algorithm "$algorithm" --run "$run" \
      --domain "$domain" --hosts "$work/hosts.txt" "${extra[@]}" --out "$work/dds" >/dev/null 2>"$work/run.err" ||
      { rc=$?; cat "$work/run.err"; fail "run.sh --hosts exited $rc"; }
    multi_ms=$(( $(ms) - t0 ))
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the multi-host report differs"
    # Each process ran on its host: run.sh names it so, and its log is here.
    grep -q "aquapath-channel on emu" "$work/dds/logs/pids" || fail "the emulator was not on emu"
    grep -q "aquapath-robot on agents" "$work/dds/logs/pids" || fail "the robot was not on agents"
    grep -q "aquapath-planner on agents" "$work/dds/logs/pids" || fail "the planner was not on agents"
    [[ $(grep -c "aquapath-node .* on s1" "$work/dds/logs/pids") -eq 3 && $(grep -c "aquapath-node .* on s2" "$work/dds/logs/pids") -eq 2 ]] ||
      fail "the sensors were not spread over s1 and s2: $(cat "$work/dds/logs/pids")"
    grep -q "up: hosting" "$work/dds/logs/node-5.log" || fail "no log collected from s1's node 5"
    # Every host's traffic went over its link (at least discovery and its steps each way).
    for i in "${!hosts[@]}"; do
      n=$(( $(link_packets "$i") - before[$i] ))
      ((n >= 50)) || fail "host ${hosts[$i]}'s link carried $n packets during the run"
      echo "link of ${hosts[$i]}: $n packets"
    done
    [[ "$case_name" == hosts ]] && echo "wall time: one host ${single_ms} ms, four hosts (namespaces) ${multi_ms} ms"
    [[ "$case_name" == server ]] && { kill -TERM "$server_pid"; wait "$server_pid" 2>/dev/null; }
    [[ "$case_name" == server ]] && echo "wall time: four hosts through a discovery server on a fifth ${multi_ms} ms"
    ;;
  tool)
    cat >"$work/lease7.xml" <<'XML'
<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="lease7" is_default_profile="true">
      <rtps><builtin><discovery_config>
        <leaseDuration><sec>7</sec></leaseDuration>
      </discovery_config></builtin></rtps>
    </participant>
  </profiles>
</dds>
XML
    # A capture on the agents host's link, bounded in time (docs/dds.md, "tshark").
    ip netns exec "${tag}agents" tshark -q -i eth0 -f udp -a duration:120 -w "$work/run.pcapng" 2>"$work/tshark.log" &
    tshark_pid=$!
    pids_started+=("$tshark_pid")
    for _ in $(seq 100); do grep -q "Capturing on" "$work/tshark.log" && break; sleep 0.1; done
    grep -q "Capturing on" "$work/tshark.log" || fail "tshark did not start: $(cat "$work/tshark.log")"
    # The probe: a DDS tool on the agents host, with its own interface and the run's host as peer.
    ip netns exec "${tag}agents" env AQUAPATH_INTERFACE=10.77.0.2 AQUAPATH_PEERS=10.77.0.1 \
      FASTRTPS_DEFAULT_PROFILES_FILE="$work/lease7.xml" "$build/tests/aquapath-probe" --domain "$domain" \
      --seconds 120 --until-gone aquapath-channel >"$work/probe.out" 2>"$work/probe.err" &
    probe_pid=$!
    pids_started+=("$probe_pid")
    ip netns exec "${tag}emu" env ROS_DOMAIN_ID="$domain" AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" \
      "$work/small.yaml" --algorithm "$algorithm" --run "$run" --interface 10.77.0.1 --peers 10.77.0.1,10.77.0.2 \
      --profiles "$work/lease7.xml" --ros2 --out "$work/dds" >/dev/null 2>"$work/run.err" ||
      { rc=$?; cat "$work/run.err"; fail "run.sh --ros2 exited $rc"; }
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the --ros2 report differs"
    wait "$probe_pid" || fail "the probe failed: $(cat "$work/probe.err")"
    kill -INT "$tshark_pid"; wait "$tshark_pid"
    grep -q "^participant aquapath-channel lease_s=7 locators=10.77.0.1$" "$work/probe.out" ||
      fail "the probe did not see the emulator with the profile's 7 s lease on 10.77.0.1: $(grep participant "$work/probe.out")"
    for name in aquapath-robot aquapath-node; do
      grep -q "^participant $name lease_s=7 locators=10.77.0.1$" "$work/probe.out" || fail "the probe did not see $name as expected"
    done
    # The names a ROS 2 node subscribes to: /RUN/modem/tx/DepthUpdate of aquapath/msg/DepthUpdate, ...
    for w in "rt/$run/modem/tx/DepthUpdate aquapath::msg::dds_::DepthUpdate_" \
             "rt/$run/modem/rx/n3/DepthUpdate aquapath::msg::dds_::DepthUpdate_" \
             "rt/$run/truth/SensorResult aquapath::msg::dds_::SensorResult_" \
             "rt/$run/ctl/StepReply aquapath::msg::dds_::StepReply_"; do
      grep -qx "writer $w partitions=" "$work/probe.out" || { cat "$work/probe.out"; fail "no writer '$w' without partitions"; }
    done
    ! grep -v "^writer rt/$run/" "$work/probe.out" | grep -q "^writer" || fail "a writer not named rt/$run/...: $(grep -v "rt/$run/" "$work/probe.out" | grep writer)"
    # tshark's view (docs/dds.md's display filter): the same topic and type names.
    tshark -r "$work/run.pcapng" -Y 'rtps.param.topicName' -T fields -e rtps.param.topicName -e rtps.param.typeName \
      2>/dev/null | tr ',\t' '\n\n' | sort -u >"$work/names.txt"
    grep -q "rt/$run/modem/tx/DepthUpdate" "$work/names.txt" || fail "tshark lists no rt/$run/modem/tx/DepthUpdate: $(head "$work/names.txt")"
    grep -q "aquapath::msg::dds_::DepthUpdate_" "$work/names.txt" || fail "tshark lists no aquapath::msg::dds_::DepthUpdate_"
    echo "probe: $(grep -c ^participant "$work/probe.out") participants, $(grep -c ^writer "$work/probe.out") writers; tshark: $(wc -l <"$work/names.txt") names"
    ;;
  *) fail "unknown case $case_name" ;;
esac
shm_after=$(ls /dev/shm | wc -l)
[[ $shm_after -le $shm_before ]] || fail "the test left $((shm_after - shm_before)) segments in /dev/shm"
echo "PASS: $case_name"
