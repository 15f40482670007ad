#!/usr/bin/env bash
# Runs a scenario as separate DDS processes: the channel emulator (time master), the planner,
# the robot and the sensor nodes; writes the same report as `aquapath-sim run --mode network`.
#
#   deploy/run.sh SCENARIO [--algorithm NAME] [--out DIR] [--per-process K] [--run NAME] [--domain D]
#                 [--step-timeout S] [--real-time SCALE] [--discovery-server [HOST:PORT] | --no-discovery-server]
#                 [--secure]
#                 [--profiles FILE] [--interface ADDR] [--peers ADDR,...] [--hosts FILE] [--ros2]
#                 [--kill NODE@T]... [--restart SENSOR@T]...
#
# --kill NODE@T: kill that node's process (a sensor id, or robot) at simulated time T s; the run
# goes on without it, as the scenario entry {kind: crash, sensor: NODE, at_s: T} (docs/faults.md).
# A sensor process killed by hand is found gone after --step-timeout and taken as crashed then.
# --restart SENSOR@T: start that sensor's process again at simulated time T s (after its --kill or
# crash entry), as the entry {kind: restart, sensor: SENSOR, at_s: T}. For a restart (this option
# or the scenario's entry) the emulator asks run.sh on the pipe DIR/logs/respawn.fifo, and run.sh
# starts the sensor's process again, on the same host, with --respawned (log node-ID.restartN.log).
# --kill and --restart need --per-process 1.
#
# Discovery: a run of more than 8 processes on this host uses fastdds-tools' discovery server when
# it is installed (every participant talks to the server instead of to every other: the default
# run's announcements fall from 4 500 to 886, scale-50's 52 processes come up in ~11 s instead of
# ~55 s); --discovery-server uses it for any run, --no-discovery-server never (peer to peer,
# dds/initial_peers.h). Not with --secure, --hosts, --interface or --peers (say it explicitly there).
# --secure: DDS Security (deploy/pki.sh makes the run's CA, identities, governance and
# permissions in DIR/pki): every participant authenticates, may use only its own topics, and
# payloads are encrypted.
# --per-process K hosts K sensor agents in each node process (default 1: one process per sensor).
# --profiles FILE: Fast DDS XML profiles for every process (FASTRTPS_DEFAULT_PROFILES_FILE; default:
# that variable, else deploy/fastdds_profiles.xml). --interface ADDR: the IPv4 address every process
# uses (default 127.0.0.1). --peers: the initial peers of discovery (default: the interface).
# --discovery-server alone starts fast-discovery-server on the emulator's host; HOST:PORT uses one
# that runs there (fast-discovery-server -i 0 -l HOST -p PORT). --hosts FILE places the processes
# on hosts: lines "NAME ADDRESS ROLES [LAUNCHER...]", ROLES from channel,planner,robot,sensors,
# LAUNCHER a command prefix such as "ip netns exec NS" or "ssh HOST" (docs/dds.md, "Several hosts").
# --ros2: ROS 2 topic and type names (docs/dds.md); the domain defaults to ROS_DOMAIN_ID.
# Every option is checked before anything starts. The first Ctrl-C (or SIGTERM) is passed on to
# every process, which stop within a second (the report says `interrupted`); a second one kills
# them. run.sh returns only once everything it started has exited; logs go to DIR/logs/.
# Exit codes: 0 ok, 1 could not start, 2 bad option or scenario (nothing started), 3 a run failed,
# 5 another run with this --run is on this --domain (refused), 6 a process hung in DDS shutdown,
# 7 a process did not stop and was killed, 130/143 interrupted by SIGINT/SIGTERM.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${AQUAPATH_BIN:-$here/build}"

usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
bad() { echo "run.sh: $*" >&2; exit 2; }
[[ $# -ge 1 ]] || { usage >&2; exit 2; }
[[ "$1" == -h || "$1" == --help ]] && { usage; exit 0; }
scenario="$1"; shift
algorithm="" out="$here/out" per_process=1 run="aq$$" domain="" step_timeout=30 real_time=0 discovery_server=auto secure=0
profiles="${FASTRTPS_DEFAULT_PROFILES_FILE:-$here/deploy/fastdds_profiles.xml}" interface="" peers="" ds_address="" hosts_file="" ros2=0
kills=() restarts=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --algorithm|--out|--per-process|--run|--domain|--step-timeout|--real-time|--profiles|--interface|--peers|--hosts|--kill|--restart)
      [[ $# -ge 2 && "$2" != --* ]] || bad "$1 needs a value"
      case "$1" in
        --algorithm) algorithm="$2" ;;
        --out) out="$2" ;;
        --per-process) per_process="$2" ;;
        --run) run="$2" ;;
        --domain) domain="$2" ;;
        --step-timeout) step_timeout="$2" ;;
        --real-time) real_time="$2" ;;
        --profiles) profiles="$2" ;;
        --interface) interface="$2" ;;
        --peers) peers="$2" ;;
        --hosts) hosts_file="$2" ;;
        --kill) kills+=(--kill "$2") ;;
        --restart) restarts+=(--restart "$2") ;;
      esac
      shift 2 ;;
    --discovery-server)
      discovery_server=1; shift
      if [[ $# -gt 0 && "$1" != --* ]]; then ds_address="$1"; shift; fi ;;
    --ros2) ros2=1; shift ;;
    --no-discovery-server) discovery_server=0; shift ;;
    --secure) secure=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

# Every option, before anything starts.
number='^([0-9]+([.][0-9]*)?|[.][0-9]+)([eE][+-]?[0-9]+)?$'
for ((k = 1; k < ${#kills[@]}; k += 2)); do
  [[ "${kills[$k]}" =~ ^([0-9]+|robot)@([0-9]+([.][0-9]*)?|[.][0-9]+)([eE][+-]?[0-9]+)?$ ]] ||
    bad "--kill must be NODE@T (a sensor id or robot, @ a simulated time in s), not '${kills[$k]}'"
done
for ((k = 1; k < ${#restarts[@]}; k += 2)); do
  [[ "${restarts[$k]}" =~ ^[0-9]+@([0-9]+([.][0-9]*)?|[.][0-9]+)([eE][+-]?[0-9]+)?$ ]] ||
    bad "--restart must be SENSOR@T (a sensor id, @ a simulated time in s), not '${restarts[$k]}'"
done
[[ -f "$scenario" && -r "$scenario" ]] || bad "no readable scenario file '$scenario'"
[[ "$per_process" =~ ^[1-9][0-9]{0,3}$ ]] || bad "--per-process must be a whole number from 1 to 9999, not '$per_process'"
if [[ -z "$domain" && $ros2 -eq 1 && -n "${ROS_DOMAIN_ID:-}" ]]; then
  [[ "$ROS_DOMAIN_ID" =~ ^[0-9]{1,3}$ && $((10#$ROS_DOMAIN_ID)) -le 232 ]] ||
    bad "ROS_DOMAIN_ID must be a whole number from 0 to 232 (DDS over UDP), not '$ROS_DOMAIN_ID'"
  domain="$ROS_DOMAIN_ID"
fi
[[ -n "$domain" ]] || domain=$(( $$ % 100 + 100 ))
(( ${#kills[@]} == 0 || per_process == 1 )) || bad "--kill needs --per-process 1 (a process hosting several sensors would take them all)"
(( ${#restarts[@]} == 0 || per_process == 1 )) || bad "--restart needs --per-process 1 (a process hosting several sensors would take them all)"
[[ "$domain" =~ ^[0-9]{1,3}$ && $((10#$domain)) -le 232 ]] || bad "--domain must be a whole number from 0 to 232 (DDS over UDP), not '$domain'"
domain=$((10#$domain))
[[ "$run" =~ ^[A-Za-z0-9_.-]{1,64}$ ]] || bad "--run must be 1 to 64 letters, digits, '_', '.' or '-' (it prefixes the run's DDS topics), not '$run'"
if [[ $ros2 -eq 1 ]]; then
  [[ "$run" =~ ^[A-Za-z][A-Za-z0-9_]{0,63}$ ]] ||
    bad "with --ros2, --run must start with a letter and have only letters, digits and '_' (a ROS 2 name token), not '$run'"
  [[ $secure -eq 0 ]] || bad "--ros2 and --secure cannot be combined (the permissions name the aquapath/... topics, not the ROS 2 ones)"
fi
ipv4='^(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])([.](25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])){3}$'
[[ -f "$profiles" && -r "$profiles" ]] || bad "--profiles: no readable Fast DDS XML profiles file '$profiles'"
profiles="$(cd "$(dirname "$profiles")" && pwd)/$(basename "$profiles")"  # absolute: every host reads the same path
[[ -z "$interface" || "$interface" =~ $ipv4 ]] || bad "--interface must be an IPv4 address (e.g. 192.168.1.5), not '$interface'"
if [[ -n "$peers" ]]; then
  IFS=, read -ra peer_list <<<"$peers"
  [[ ${#peer_list[@]} -ge 1 && "$peers" != *, ]] || bad "--peers must be comma-separated IPv4 addresses, not '$peers'"
  for a in "${peer_list[@]}"; do [[ "$a" =~ $ipv4 ]] || bad "--peers must be comma-separated IPv4 addresses: '$a' in '$peers' is not one"; done
fi
if [[ -n "$ds_address" ]]; then
  given_host="${ds_address%:*}" given_port="${ds_address##*:}"
  [[ "$ds_address" == *:* && "$given_host" =~ $ipv4 && "$given_port" =~ ^[0-9]{1,5}$ ]] && ((10#$given_port >= 1 && 10#$given_port <= 65535)) ||
    bad "--discovery-server takes HOST:PORT (an IPv4 address and a port 1-65535), not '$ds_address'"
fi
# --hosts FILE: one host a line, "NAME ADDRESS ROLES [LAUNCHER...]" ('#' starts a comment).
host_names=() host_addrs=() host_roles=() host_launchers=()
if [[ -n "$hosts_file" ]]; then
  [[ -f "$hosts_file" && -r "$hosts_file" ]] || bad "--hosts: no readable hosts file '$hosts_file'"
  [[ -z "$interface" ]] || bad "--interface and --hosts cannot be combined (each host's ADDRESS is its interface)"
  n=0
  while read -r line || [[ -n "$line" ]]; do
    n=$((n + 1)); line="${line%%#*}"
    read -r hname haddr hroles hlauncher <<<"$line"
    [[ -z "${hname:-}" ]] && continue
    where="--hosts $hosts_file line $n"
    [[ "$hname" =~ ^[A-Za-z0-9_.-]{1,64}$ ]] || bad "$where: host name '$hname' must be letters, digits, '_', '.' or '-'"
    [[ "${haddr:-}" =~ $ipv4 ]] || bad "$where: ADDRESS must be the host's IPv4 address, not '${haddr:-}'"
    [[ -n "${hroles:-}" ]] || bad "$where: no ROLES (a comma-separated list of channel, planner, robot, sensors)"
    IFS=, read -ra rl <<<"$hroles"
    for r in "${rl[@]}"; do
      [[ "$r" =~ ^(channel|planner|robot|sensors)$ ]] || bad "$where: unknown role '$r' (channel, planner, robot, sensors)"
    done
    if [[ -n "${hlauncher:-}" ]]; then
      read -ra lw <<<"$hlauncher"
      command -v "${lw[0]}" >/dev/null || bad "$where: launcher '${lw[0]}' not found"
    fi
    host_names+=("$hname"); host_addrs+=("$haddr"); host_roles+=(",$hroles,"); host_launchers+=("${hlauncher:-}")
  done <"$hosts_file"
  [[ ${#host_names[@]} -ge 1 ]] || bad "--hosts $hosts_file names no host"
fi
# The host index of ROLE: the first host that lists it, else the emulator's host (-1: no --hosts).
host_of() {
  local i
  for i in "${!host_names[@]}"; do [[ "${host_roles[$i]}" == *",$1,"* ]] && { echo "$i"; return; }; done
  [[ "$1" == channel ]] && { echo -1; return; }
  host_of channel
}
if [[ ${#host_names[@]} -gt 0 ]]; then
  c=0; for i in "${!host_names[@]}"; do [[ "${host_roles[$i]}" == *",channel,"* ]] && c=$((c + 1)); done
  [[ $c -eq 1 ]] || bad "--hosts $hosts_file: exactly one host must have the role channel, not $c"
  for r in planner robot; do
    c=0; for i in "${!host_names[@]}"; do [[ "${host_roles[$i]}" == *",$r,"* ]] && c=$((c + 1)); done
    [[ $c -le 1 ]] || bad "--hosts $hosts_file: the role $r is on $c hosts (one process: at most one host)"
  done
  sensor_hosts=()
  for i in "${!host_names[@]}"; do [[ "${host_roles[$i]}" == *",sensors,"* ]] && sensor_hosts+=("$i"); done
  [[ ${#sensor_hosts[@]} -ge 1 ]] || sensor_hosts=("$(host_of channel)")
  if [[ -z "$peers" ]]; then peers="$(printf '%s\n' "${host_addrs[@]}" | awk '!seen[$0]++' | paste -sd,)"; fi
fi
[[ "$step_timeout" =~ $number ]] && awk -v v="$step_timeout" 'BEGIN { exit !(v > 0 && v <= 86400) }' ||
  bad "--step-timeout must be a number of seconds in (0, 86400], not '$step_timeout'"
[[ "$real_time" =~ $number ]] && awk -v v="$real_time" 'BEGIN { exit !(v >= 0 && v <= 1e9) }' ||
  bad "--real-time must be 0 (virtual clock) or a positive number of simulated seconds per wall second up to 1e9, not '$real_time'"
# Each executable, found once (a find per process started made scale-50's start-up 18 s): where
# the build or an install puts it, else wherever under $bin (five finds cost 0.15-0.2 s at load 9).
declare -A exe_path=() exe_dir=([aquapath-channel]=channel_emulator [aquapath-node]=node [aquapath-robot]=robot
  [aquapath-planner]=planner_central [aquapath-sim]=sim)
for b in aquapath-channel aquapath-node aquapath-robot aquapath-planner aquapath-sim; do
  for p in "$bin/${exe_dir[$b]}/$b" "$bin/$b" ""; do [[ -z "$p" || (-f "$p" && -x "$p") ]] && break; done
  [[ -n "$p" ]] || p="$(find "$bin" -name "$b" -type f | head -1)"
  exe_path[$b]="$p"
  [[ -x "${exe_path[$b]}" ]] || bad "$b not built in $bin (run deploy/setup.sh)"
done
exe() { echo "${exe_path[$1]}"; }
if [[ $secure -eq 1 ]]; then
  [[ $discovery_server != 1 ]] || bad "--secure and --discovery-server cannot be combined yet"
  command -v openssl >/dev/null || bad "--secure needs openssl"
fi
if [[ $discovery_server == 1 && -z "$ds_address" ]]; then
  command -v fast-discovery-server >/dev/null || bad "--discovery-server needs fastdds-tools (deploy/setup.sh installs it)"
fi
# The scenario and the algorithm, read by aquapath-sim (it names the bad key or value).
ids_text="$("$(exe aquapath-sim)" sensor-ids "$scenario")" || bad "cannot read the scenario '$scenario' (above: why)"
[[ -n "$ids_text" ]] || bad "the scenario has no sensors"
mapfile -t ids <<<"$ids_text"
# The processes the run needs: the same answer the channel emulator waits for (core/run/roles.h).
roles_text="$("$(exe aquapath-sim)" roles "$scenario" ${algorithm:+--algorithm "$algorithm"})" ||
  bad "cannot tell the roles of the scenario's run (above: why)"
mapfile -t roles <<<"$roles_text"
needs() { local r; for r in "${roles[@]}"; do [[ "$r" == "$1" ]] && return 0; done; return 1; }
mkdir -p "$out/logs" 2>/dev/null && [[ -w "$out" && -w "$out/logs" ]] || bad "cannot write to --out '$out'"

# One run of a name on a domain at a time. On this host a lock decides at once: it is held on
# a descriptor every process of the run inherits, so it lasts until the last of them has ended
# (the lock files stay: removing one races with a run that opens it). The channel emulator then
# also looks for another emulator of the run on the domain (DDS discovery), whoever started it.
locks=/tmp/aquapath-locks
mkdir -p "$locks" 2>/dev/null && chmod 1777 "$locks" 2>/dev/null
lock="$locks/domain$domain-$run.lock"
{ exec 9>>"$lock"; } 2>/dev/null || bad "cannot open the lock file $lock"
flock -n 9 || { echo "run.sh: refused: run '$run' is already active on domain $domain (another run.sh holds $lock)" >&2; exit 5; }
# A previous run's report and logs go first (run.sh reads the new emulator's log).
rm -f "$out/report.json" "$out/logs/pids" "$out/logs/"*.log "$out/logs/"*.out

# --- the processes -----------------------------------------------------------------------------
# Each is started in the background and known by its pid (listed in DIR/logs/pids); run.sh
# waits for the first of them to end (wait -n, with a sleep as its timeout) and collects each
# exit code once it has ended.
pids=() names=() logs=()
declare -A code=()  # pid -> exit code, once ended
signal=""           # the first signal run.sh received
killed=0
note() { echo "$1 $2" >>"$out/logs/pids"; pids+=("$1"); names+=("$2"); logs+=("$3"); }
# on HOST IDENTITY COMMAND...: sets cmd to COMMAND as started on HOST (a --hosts index, -1: here):
# through the host's launcher, with its interface and the run's network in the environment (an
# ssh launcher does not pass the environment on), as identity IDENTITY in a secure run.
on() {
  local h="$1" id="$2"; shift 2
  cmd=()
  if [[ "$h" -ge 0 ]]; then
    [[ -n "${host_launchers[$h]}" ]] && read -ra cmd <<<"${host_launchers[$h]}"
    cmd+=(env AQUAPATH_INTERFACE="${host_addrs[$h]}")
  else
    cmd+=(env)
  fi
  local v
  for v in AQUAPATH_PEERS AQUAPATH_DISCOVERY_SERVER AQUAPATH_PARTICIPANTS AQUAPATH_ROS2 AQUAPATH_SECURE_DIR \
    FASTRTPS_DEFAULT_PROFILES_FILE AQUAPATH_SHUTDOWN_TIMEOUT_S; do
    [[ -n "${!v+x}" ]] && cmd+=("$v=${!v}")
  done
  [[ "$h" -lt 0 && -n "${AQUAPATH_INTERFACE+x}" ]] && cmd+=("AQUAPATH_INTERFACE=$AQUAPATH_INTERFACE")
  cmd+=(AQUAPATH_SECURE_ID="$id" "$@")
}
at() { [[ "$1" -ge 0 ]] && echo " on ${host_names[$1]}"; }  # at HOST: " on NAME", or nothing here
start() {  # start HOST NAME LOG IDENTITY COMMAND...: runs COMMAND on HOST in the background, stderr to LOG
  local h="$1" name="$2" log="$3" id="$4"; shift 4
  on "$h" "$id" "$1" --hold "${@:2}"  # --hold first: the command line still ends as given (pgrep -f)
  # stdin: the hold pipe, which run.sh closes once the emulator has claimed the run (fd 8 is
  # run.sh's own end of it: not inherited, or the pipe would never close).
  "${cmd[@]}" <"$hold" 8>&- 7>&- 2>"$log" &
  local where=""; [[ "$h" -ge 0 ]] && where=" on ${host_names[$h]}"
  note "$!" "$name$where" "$log"
}
poll() {  # poll [PID]: notes the exit code of every process that has ended; true if one (but PID) still runs
  local p running=1
  for p in "${pids[@]}"; do
    [[ -n "${code[$p]+x}" ]] && continue
    if kill -0 "$p" 2>/dev/null; then [[ "$p" != "${1:-}" ]] && running=0; else wait "$p" 2>/dev/null; code[$p]=$?; fi
  done
  return $running
}
wait_event() {  # wait_event S: returns once a process of the run ends, a signal comes, or S seconds pass
  local p live=() ended="" rc timer
  for p in "${pids[@]}"; do [[ -z "${code[$p]+x}" ]] && live+=("$p"); done
  ((${#live[@]})) || return 0
  sleep "$1" &
  timer=$!
  wait -n -p ended "${live[@]}" "$timer"
  rc=$?
  [[ -n "${ended:-}" && "${ended:-}" != "$timer" ]] && code[$ended]=$rc
  kill "$timer" 2>/dev/null
  wait "$timer" 2>/dev/null
  return 0
}
wait_all() {  # wait_all S [PID]: waits up to S seconds for every process (but PID) to end; false if one is left
  local deadline=$((SECONDS + $1))
  while poll "${2:-}"; do
    ((SECONDS < deadline)) || return 1
    wait_event 0.25
  done
}
signal_all() { local p; for p in "${pids[@]}"; do [[ -z "${code[$p]+x}" ]] && kill "-$1" "$p" 2>/dev/null; done; }
on_signal() {
  if [[ -z "$signal" ]]; then
    signal="$1"
    echo "run.sh: SIG$1: stopping the run's ${#pids[@]} processes (again to kill them)" >&2
    signal_all "$1"
    [[ -n "${ds_pid:-}" ]] && kill -TERM "$ds_pid" 2>/dev/null  # the discovery server may ignore SIGINT
  else
    echo "run.sh: SIG$1 again: killing every process of the run" >&2
    signal_all KILL
    killed=1
  fi
}
trap 'on_signal INT' INT
trap 'on_signal TERM' TERM
trap 'signal_all KILL' EXIT  # whatever happens, nothing started here outlives run.sh
declare -A told=()           # pids whose end was already explained
finish() {  # finish CODE: waits for what is left (bounded), says what went wrong, exits
  local rc="$1" i p c
  if [[ -n "${ds_pid:-}" ]]; then
    # The discovery server serves the run's processes until they have ended; then it is stopped.
    wait_all 5 "$ds_pid"
    kill -TERM "$ds_pid" 2>/dev/null
    told[$ds_pid]=1  # its exit code says nothing about the run
  fi
  if ! wait_all 5; then
    echo "run.sh: processes still running 5 s after the end of the run: SIGTERM" >&2
    signal_all TERM
    if ! wait_all 2; then
      for i in "${!pids[@]}"; do
        p="${pids[$i]}"; [[ -z "${code[$p]+x}" ]] && echo "run.sh: ${names[$i]} (pid $p) did not stop: killed" >&2
      done
      signal_all KILL; killed=1
      wait_all 5
    fi
    [[ $rc -eq 0 ]] && rc=7
  fi
  for i in "${!pids[@]}"; do
    p="${pids[$i]}"; c="${code[$p]:-?}"
    [[ -n "${told[$p]+x}" ]] && continue
    case "$c" in
      0|130|143|'?') ;;
      6) echo "run.sh: ${names[$i]} (pid $p) hung in DDS shutdown (exit 6)" >&2; [[ $rc -eq 0 ]] && rc=6 ;;
      137) [[ $killed -eq 1 ]] || echo "run.sh: ${names[$i]} (pid $p) was killed (SIGKILL); log: ${logs[$i]}" >&2 ;;
      *) echo "run.sh: ${names[$i]} (pid $p) exited $c; log: ${logs[$i]}" >&2; tail -n 3 "${logs[$i]}" >&2 ;;
    esac
  done
  trap - EXIT
  [[ -n "${respawn:-}" ]] && rm -f "$respawn"
  if [[ -n "$signal" ]]; then
    [[ "$signal" == INT ]] && rc=130 || rc=143
    echo "run.sh: interrupted (SIG$signal)$([[ -f "$out/report.json" ]] && echo "; report: $out/report.json")" >&2
  fi
  exit "$rc"
}

common=(--scenario "$scenario" --run "$run" --domain "$domain")
# Every participant announces itself only to as many participant ids as the run starts (plus a
# few spare; dds/initial_peers.h), not to all 256 of the domain.
participants=1  # the channel emulator
needs sensor && participants=$((participants + (${#ids[@]} + per_process - 1) / per_process))
needs planner && participants=$((participants + 1))
needs robot && participants=$((participants + 1))
((participants <= 256)) || participants=256
# On domains 231 and 232 Fast DDS's default ports (7400 + 250·domain + 11 + 2·id) end at 65535
# before participant id 255: a process past them exits at once (dds/initial_peers.h). Refuse a run
# that would put more participants on this host than the domain has ports for.
reach=$(( (65535 - (7400 + 250 * domain + 11)) / 2 + 1 ))
if [[ -z "$hosts_file" ]] && ((participants > reach)); then
  bad "--domain $domain has UDP ports for $reach participants on one host, and this run starts $participants: use a domain up to 230, a larger --per-process, or --hosts"
fi
export AQUAPATH_PARTICIPANTS="$participants"
kDiscoveryServerAbove=8  # processes (issue 10: peer-to-peer discovery is quadratic in them)
if [[ $discovery_server == auto ]]; then
  discovery_server=0
  if ((participants > kDiscoveryServerAbove && secure == 0)) && [[ -z "$hosts_file$interface$peers" ]] && command -v fast-discovery-server >/dev/null; then
    discovery_server=1
  fi
fi
[[ -n "$signal" ]] && finish 0  # interrupted before anything started
# The network of every process (dds::network_from_env reads it; on() passes it to each host).
export FASTRTPS_DEFAULT_PROFILES_FILE="$profiles"
export AQUAPATH_ROS2="$ros2"
[[ -n "$interface" ]] && export AQUAPATH_INTERFACE="$interface"
[[ -n "$peers" ]] && export AQUAPATH_PEERS="$peers"
channel_host="$(host_of channel)"
if [[ "$channel_host" -ge 0 ]]; then here_addr="${host_addrs[$channel_host]}"; else here_addr="${AQUAPATH_INTERFACE:-127.0.0.1}"; fi
if [[ -n "$ds_address" ]]; then
  export AQUAPATH_DISCOVERY_SERVER="$ds_address"  # a server that runs already, wherever it is
elif [[ $discovery_server -eq 1 ]]; then
  # fastdds-tools' discovery server on the emulator's host and address; every participant becomes its client.
  ds_port=$(( 20000 + domain * 7 ))
  "$here/deploy/discovery_server_xml.sh" "$here_addr" "$ds_port" >"$out/logs/discovery-server.xml"
  on "$channel_host" discovery-server fast-discovery-server -x "aquapath_discovery_server@$out/logs/discovery-server.xml"
  "${cmd[@]}" >"$out/logs/discovery.log" 2>&1 &
  ds_pid=$!
  note "$ds_pid" "fast-discovery-server" "$out/logs/discovery.log"
  export AQUAPATH_DISCOVERY_SERVER="$here_addr:$ds_port"
  # Its clients retry every 450 ms until it answers: wait (up to 2 s) until it says it runs.
  for ((w = 0; w < 100; ++w)); do
    grep -q "Server is running" "$out/logs/discovery.log" 2>/dev/null && break
    kill -0 "$ds_pid" 2>/dev/null || break
    sleep 0.02
  done
fi
# --secure: the run's credentials, one identity per process (AQUAPATH_SECURE_ID names it).
export AQUAPATH_SECURE_DIR=""
if [[ $secure -eq 1 ]]; then
  identities=(channel)
  needs planner && identities+=(planner)
  needs robot && identities+=(robot)
  if needs sensor; then
    for ((i = 0; i < ${#ids[@]}; i += per_process)); do identities+=("node:$(IFS=,; echo "${ids[*]:i:per_process}")"); done
  fi
  rm -rf "$out/pki"
  "$here/deploy/pki.sh" "$out/pki" "$domain" "$run" "${identities[@]}" || { echo "run.sh: deploy/pki.sh failed" >&2; finish 1; }
  AQUAPATH_SECURE_DIR="$(cd "$out/pki" && pwd)"  # absolute: a file:// URI
fi
# A restart fault: the emulator asks here for a sensor's process to be started again (a line with
# its id). run.sh holds the pipe open (fd 7) for as long as it runs, so a write never blocks.
respawn="$out/logs/respawn.fifo"
rm -f "$respawn"
mkfifo "$respawn" && exec 7<>"$respawn" || { echo "run.sh: cannot make the pipe $respawn" >&2; finish 1; }
# Requests come for a restart, or for the next sub-run of a sensor killed in this one. When the
# options or the scenario name a kill, crash or restart, run.sh waits on the pipe (a process that
# ends is then seen within 0.25 s); else it looks at it once a second, between ends of processes.
respawns=0
[[ ${#restarts[@]} -gt 0 || ${#kills[@]} -gt 0 ]] || grep -Eq 'restart|crash' "$scenario" && respawns=1
declare -A node_group=() group_host=() group_id=() group_pid=() restarted_n=()
# The emulator's table goes to channel.out (printed at the end), its log to channel.log.
# On another host (an ssh launcher), the emulator writes the report into the same path there.
[[ "$channel_host" -ge 0 && -n "${host_launchers[$channel_host]}" ]] && ${host_launchers[$channel_host]} mkdir -p "$out"
# The claim window: peer to peer, longer than the announcement period (3 s: a lost announcement
# is repeated then). Through the discovery server run.sh just started, every participant that can
# see this run is its client, and the server hands a new client all it knows within its 50 ms
# period: another emulator of the run through it is refused after 0.23-0.31 s (measured at load
# 12; 0.94-0.99 s with Fast DDS' 450 ms periods, against the 1.5 s window used then), so 0.75 s.
claim_window=()
[[ -n "${ds_pid:-}" ]] && claim_window=(--claim-window 0.75)
on "$channel_host" channel "$(exe aquapath-channel)" "${common[@]}" ${algorithm:+--algorithm "$algorithm"} --out "$out" \
  --step-timeout "$step_timeout" --real-time "$real_time" "${claim_window[@]}" "${kills[@]}" "${restarts[@]}" \
  --respawn "$respawn"
"${cmd[@]}" >"$out/logs/channel.out" 2>"$out/logs/channel.log" 7>&- &
channel=$!
note "$channel" "aquapath-channel$(at "$channel_host")" "$out/logs/channel.log"
# The nodes start now, while the emulator makes sure that no other run of this name is on the
# domain: they load, read the scenario and create their participants, but join the run's topics
# (--hold) only once run.sh closes the hold pipe, after the emulator's "claimed" line.
hold="$out/logs/hold.fifo"
rm -f "$hold"
mkfifo "$hold" && exec 8<>"$hold" || { echo "run.sh: cannot make the pipe $hold" >&2; finish 1; }
if needs planner; then
  start "$(host_of planner)" "aquapath-planner" "$out/logs/planner.log" planner "$(exe aquapath-planner)" "${common[@]}"
fi
if needs robot; then
  start "$(host_of robot)" "aquapath-robot" "$out/logs/robot.log" robot "$(exe aquapath-robot)" "${common[@]}"
fi
if needs sensor; then
  k=0 node_exe="$(exe aquapath-node)"
  for ((i = 0; i < ${#ids[@]}; i += per_process)); do
    group_ids=("${ids[@]:i:per_process}")
    printf -v group '%s,' "${group_ids[@]}"; group="${group%,}"  # no subshell per process
    h=-1; [[ ${#host_names[@]} -gt 0 ]] && h="${sensor_hosts[$((k % ${#sensor_hosts[@]}))]}"  # round robin
    k=$((k + 1))
    start "$h" "aquapath-node --sensors $group" "$out/logs/node-${group//,/_}.log" "node-${group//,/_}" \
      "$node_exe" "${common[@]}" --sensors "$group"
    group_host[$group]="$h" group_id[$group]="node-${group//,/_}" group_pid[$group]="${pids[-1]}"
    for g in "${group_ids[@]}"; do node_group[$g]="$group"; done
  done
fi
claimed() { grep -q "claimed on domain" "$out/logs/channel.log" 2>/dev/null; }
until claimed; do
  [[ -z "$signal" ]] && kill -0 "$channel" 2>/dev/null || break
  sleep 0.02
done
if ! claimed; then
  exec 8>&-
  rm -f "$hold"
  [[ -z "$signal" ]] && signal_all TERM  # the held nodes: they never joined the run
  wait_all 5
  rc="${code[$channel]:-1}"
  told[$channel]=1
  case "$rc" in
    5) echo "run.sh: refused: run '$run' is already active on domain $domain (use another --run or --domain)" >&2
       tail -n 1 "$out/logs/channel.log" >&2 ;;
    130|143) ;;
    *) echo "run.sh: the channel emulator could not start (exit $rc):" >&2; tail -n 5 "$out/logs/channel.log" >&2 ;;
  esac
  finish "$rc"
fi
exec 8>&-  # releases the nodes
rm -f "$hold"
echo "run.sh: run '$run' on domain $domain: ${#pids[@]} processes (channel pid $channel); logs in $out/logs" >&2

# respawn ID: the process of sensor ID (and of the sensors it hosts with it), started again for a
# restart fault or a later sub-run (the emulator killed the old one at its crash): as at the
# start, on the same host, but not held, and --respawned. Once for a process of several sensors:
# the process of the group must have ended (a request for each of its sensors comes).
respawn_node() {
  local id="$1" g h w log
  [[ -n "${node_group[$id]+x}" ]] || { echo "run.sh: the emulator asked to start sensor '$id' again, which no process of this run hosts" >&2; return; }
  g="${node_group[$id]}" h="${group_host[$g]}"
  for ((w = 0; w < 10; ++w)); do  # the emulator's SIGKILL (before it asks) may not have landed yet
    poll; [[ -n "${code[${group_pid[$g]}]+x}" ]] && break
    sleep 0.05
  done
  [[ -n "${code[${group_pid[$g]}]+x}" ]] || return 0  # started again already (another of its sensors asked)
  restarted_n[$g]=$(( ${restarted_n[$g]:-0} + 1 ))
  log="$out/logs/${group_id[$g]}.restart${restarted_n[$g]}.log"
  on "$h" "${group_id[$g]}" "$(exe aquapath-node)" --respawned "${common[@]}" --sensors "$g"
  "${cmd[@]}" </dev/null 7>&- 2>"$log" &
  group_pid[$g]=$!
  note "$!" "aquapath-node --sensors $g (restart ${restarted_n[$g]})$(at "$h")" "$log"
  echo "run.sh: sensor $id: its process started again, pid $!" >&2
}
take_respawns() {  # take_respawns S: starts the processes the emulator asks for, waiting up to S seconds for a request
  local line
  while read -r -t "$1" -u 7 line; do
    [[ "$line" =~ ^[0-9]+$ ]] && respawn_node "$line"
    set -- 0.01  # what else is there (read -t 0 would not read it)
  done
}

# The emulator decides when the run ends; a signal ends it sooner (every process stops within a
# second; after 5 s run.sh kills what is left). A process that ends early is named at once.
while poll && [[ -z "${code[$channel]+x}" ]]; do
  if [[ -n "$signal" ]]; then
    signal_all "$signal"  # and any process started while the signal came
    wait_all 5 || { echo "run.sh: still running 5 s after SIG$signal: killing" >&2; signal_all KILL; killed=1; wait_all 5; }
    break
  fi
  for i in "${!pids[@]}"; do
    p="${pids[$i]}"
    if [[ -n "${code[$p]+x}" && -z "${told[$p]+x}" && "${code[$p]}" -ne 0 ]]; then
      echo "run.sh: ${names[$i]} (pid $p) ended early with exit ${code[$p]}; log: ${logs[$i]}" >&2
      tail -n 3 "${logs[$i]}" >&2
      told[$p]=1
    fi
  done
  if [[ $respawns -eq 1 ]]; then
    take_respawns 0.25  # a process ending is seen within 0.25 s
  else
    wait_event 1  # a process ending (the emulator at the end of the run) or a signal wakes it at once
    take_respawns 0.01  # a sensor killed by hand, asked for again for the next sub-run
  fi
done
poll
rc="${code[$channel]:-1}"
told[$channel]=1
if [[ ! -f "$out/report.json" && "$channel_host" -ge 0 && -n "${host_launchers[$channel_host]}" ]]; then
  # The emulator ran on another file system (ssh): fetch its report.
  ${host_launchers[$channel_host]} cat "$out/report.json" >"$out/report.json.part" 2>/dev/null &&
    mv "$out/report.json.part" "$out/report.json" || rm -f "$out/report.json.part"
fi
cat "$out/logs/channel.out"
case "$rc" in
  0|130|143) ;;
  3) echo "run.sh: a run failed:" >&2
     grep -E ': (failed|no_path) after' "$out/logs/channel.log" | sed 's/^.*\] /  /' >&2 ;;
  *) echo "run.sh: the channel emulator failed (exit $rc):" >&2; tail -n 5 "$out/logs/channel.log" >&2 ;;
esac
finish "$rc"
