#!/usr/bin/env bash
# System tests of how the distributed run starts and stops (ctest -R system):
#   lifecycle.sh CASE BUILD_DIR SOURCE_DIR
# interrupt:  SIGINT to run.sh mid-run: everything ends within a bound, exit 130, the report says
#             `interrupted`, no process of the run is left, nothing had to be killed
# standalone: each process (channel, node, robot, planner) stops on SIGINT/SIGTERM within the
#             bound on its own, with exit 128 + signal (the emulator writes an `interrupted` report)
# watchdog:   a participant whose shutdown hangs exits with code 6, never 0
# collision:  a second run.sh with the same --run and --domain is refused (exit 5) and starts
#             nothing; so is a second emulator of the run started by hand (found by discovery);
#             the first run's report is unchanged; of two started together exactly one runs;
#             through run.sh's discovery server, a second emulator is refused within 0.75 s
# secure:     run.sh --secure gives the report of the plain run; a participant without
#             credentials reads no frame (it reads some of a plain run) and injects nothing;
#             with sensor 1's credentials, frames claiming sensor 2 are refused and counted,
#             and sensor 2's channel cannot be written
# options:    run.sh refuses bad options with exit 2, naming the option, before starting anything
set -uo pipefail
case_name="$1" build="$2" src="$3"
sim="$build/sim/aquapath-sim"
work="$(mktemp -d)"
run="life${case_name}$$"
domain=$(( ($$ % 60) + 100 ))
set -m  # background jobs in their own process groups: SIGINT is not ignored in them
mine=()  # pids this script started directly
cleanup() {
  local f p
  # Every process a run.sh of ours started is listed, by pid, in its DIR/logs/pids.
  for f in "$work"/*/logs/pids; do [[ -f "$f" ]] && while read -r p _; do kill -KILL "$p" 2>/dev/null; done <"$f"; done
  for p in "${mine[@]}"; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for l in "$work"/*/logs/*.log "$work"/*.err; do [[ -f "$l" ]] && { echo "== $l"; tail -n 5 "$l"; }; done; exit 1; }
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
# The bound on stopping: each process must stop within a second; the DDS participant's
# deletion comes on top, and the machine may be loaded (2 cores, parallel builds).
bound_ms=4000
no_leftovers() {  # no_leftovers DIR: no process run.sh listed in DIR/logs/pids is running
  local p name
  [[ -f "$1/logs/pids" ]] || fail "no $1/logs/pids"
  while read -r p name; do
    kill -0 "$p" 2>/dev/null && fail "$name (pid $p) is still running"
  done <"$1/logs/pids"
  return 0
}
status_of() { grep -o '"status": "[a-z_]*"' "$1" | sort -u | tr '\n' ' '; }
wait_log() {  # wait_log FILE PATTERN SECONDS
  for _ in $(seq $(( $3 * 10 ))); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
  fail "'$2' did not appear in $1 within $3 s"
}

cp "$src/tests/system/small.yaml" "$work/small.yaml"

case "$case_name" in
  interrupt)
    # --real-time 20 makes the run last (its simulated time / 20 in wall seconds), so the signal
    # surely comes mid-run.
    AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/small.yaml" --algorithm all --run "$run" --domain "$domain" \
      --real-time 20 --out "$work/dds" >"$work/run.out" 2>"$work/run.err" &
    runsh=$!; mine+=("$runsh")
    wait_log "$work/dds/logs/channel.log" "virtual clock starts" 120
    sleep 1
    t0=$(now_ms)
    kill -INT "$runsh"
    wait "$runsh"
    rc=$?
    elapsed=$(( $(now_ms) - t0 ))
    echo "run.sh ended ${elapsed} ms after SIGINT (exit $rc)"
    [[ $rc -eq 130 ]] || fail "run.sh exited $rc after SIGINT, expected 130"
    (( elapsed < bound_ms )) || fail "run.sh took ${elapsed} ms to end after SIGINT (bound ${bound_ms} ms)"
    no_leftovers "$work/dds"
    grep -Eq "killing|did not stop|was killed" "$work/run.err" && fail "run.sh had to kill a process: $(cat "$work/run.err")"
    [[ -f "$work/dds/report.json" ]] || fail "no report written"
    st=$(status_of "$work/dds/report.json")
    [[ "$st" == *'"interrupted"'* ]] || fail "the report's statuses are $st, none interrupted"
    [[ "$st" != *'"failed"'* ]] || fail "an interrupted run is reported failed: $st"
    grep -q 'interrupted while' "$work/dds/report.json" || fail "the report does not say where the run was interrupted"
    # every process it started says it stopped (by the signal or by the emulator's shutdown order)
    for l in "$work"/dds/logs/node-*.log "$work/dds/logs/robot.log" "$work/dds/logs/planner.log"; do
      grep -Eq "stopped by signal|shutdown ordered" "$l" || fail "$l does not say how the process stopped"
    done
    ;;
  standalone)
    # Each process alone (no emulator or no nodes: it waits), then a signal.
    check_stop() {  # check_stop NAME SIGNAL EXPECTED_EXIT LOG READY_PATTERN COMMAND...
      local name="$1" sig="$2" want="$3" log="$4" ready="$5"; shift 5
      "$@" >"$log.out" 2>"$log" &
      local p=$!; mine+=("$p")
      wait_log "$log" "$ready" 60
      local t0; t0=$(now_ms)
      kill "-$sig" "$p"
      wait "$p"; local rc=$?
      local elapsed=$(( $(now_ms) - t0 ))
      echo "$name: exit $rc ${elapsed} ms after SIG$sig"
      [[ $rc -eq $want ]] || fail "$name exited $rc after SIG$sig, expected $want"
      (( elapsed < bound_ms )) || fail "$name took ${elapsed} ms to stop after SIG$sig (bound ${bound_ms} ms)"
    }
    common=(--scenario "$work/small.yaml" --run "$run" --domain "$domain")
    check_stop aquapath-node INT 130 "$work/node.log" "up:" "$build/node/aquapath-node" "${common[@]}" --sensors 1-3
    check_stop aquapath-robot TERM 143 "$work/robot.log" "up:" "$build/robot/aquapath-robot" "${common[@]}"
    check_stop aquapath-planner INT 130 "$work/planner.log" "up:" "$build/planner_central/aquapath-planner" "${common[@]}"
    mkdir -p "$work/ch"
    check_stop aquapath-channel TERM 143 "$work/channel.log" "waiting for" \
      "$build/channel_emulator/aquapath-channel" "${common[@]}" --algorithm adaptive --out "$work/ch"
    [[ -f "$work/ch/report.json" ]] || fail "the emulator stopped while waiting for its nodes wrote no report"
    st=$(status_of "$work/ch/report.json")
    [[ "$st" == '"status": "interrupted" ' ]] || fail "the emulator's report says $st, expected interrupted"
    ;;
  watchdog)
    # A hang in DDS shutdown ends the process with exit 6, after the bound AQUAPATH_SHUTDOWN_TIMEOUT_S.
    t0=$(now_ms)
    AQUAPATH_SHUTDOWN_TIMEOUT_S=0.5 "$build/tests/aquapath-hang" --domain "$domain" 2>"$work/hang.err"
    rc=$?
    elapsed=$(( $(now_ms) - t0 ))
    echo "aquapath-hang: exit $rc after ${elapsed} ms"
    [[ $rc -eq 6 ]] || fail "a hung shutdown exited $rc, expected 6: $(cat "$work/hang.err")"
    (( elapsed >= 500 )) || fail "the watchdog fired after ${elapsed} ms, before its 500 ms bound"
    grep -q "DDS shutdown hung" "$work/hang.err" || fail "no message: $(cat "$work/hang.err")"
    ;;
  collision)
    # Run A: paced (--real-time 20) so that it is surely still running while B and C try.
    AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/small.yaml" --algorithm adaptive --run "$run" --domain "$domain" \
      --real-time 20 --out "$work/a" >/dev/null 2>"$work/a.err" &
    a=$!; mine+=("$a")
    wait_log "$work/a/logs/channel.log" "virtual clock starts" 120
    # B: a second run.sh of the same run and domain is refused at once, starting nothing.
    AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/small.yaml" --algorithm adaptive --run "$run" --domain "$domain" \
      --out "$work/b" >/dev/null 2>"$work/b.err"
    rc=$?
    [[ $rc -eq 5 ]] || fail "the second run.sh exited $rc, expected 5 (refused)"
    grep -q "refused" "$work/b.err" || fail "the second run.sh does not say it was refused: $(cat "$work/b.err")"
    [[ ! -s "$work/b/logs/pids" ]] || fail "the refused run.sh started processes"
    # C: an emulator of the same run started by other means: DDS discovery shows it A's.
    mkdir -p "$work/c"
    "$build/channel_emulator/aquapath-channel" --scenario "$work/small.yaml" --algorithm adaptive --run "$run" \
      --domain "$domain" --out "$work/c" >/dev/null 2>"$work/c.err" &
    c=$!; mine+=("$c")
    wait "$c"; rc=$?
    [[ $rc -eq 5 ]] || fail "a second emulator of the run exited $rc, expected 5 (refused)"
    grep -q "another channel emulator of run" "$work/c.err" || fail "the emulator does not say why: $(cat "$work/c.err")"
    [[ ! -f "$work/c/report.json" ]] || fail "the refused emulator wrote a report"
    kill -0 "$a" 2>/dev/null || fail "run A ended before B and C were refused: the test proves nothing"
    wait "$a" || fail "run A exited $? after B and C were refused"
    "$sim" run "$work/small.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/a/report.json" "$work/sim/report.json" || fail "run A's report changed"
    [[ $(grep -c '"pid"' "$work/a/report.json") -eq 6 ]] || fail "run A's report does not list exactly its 6 processes"
    no_leftovers "$work/a"
    # Two run.sh started at once: exactly one runs, and its report is right.
    for x in d e; do
      AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/small.yaml" --algorithm adaptive --run "${run}x" \
        --domain "$domain" --out "$work/$x" >/dev/null 2>"$work/$x.err" &
      eval "p_$x=\$!"; mine+=("$!")
    done
    wait "$p_d"; rc_d=$?
    wait "$p_e"; rc_e=$?
    echo "started together: exits $rc_d and $rc_e"
    for x in d e; do
      eval "rc=\$rc_$x"
      case "$rc" in
        5) ;;
        0) "$sim" compare-reports "$work/$x/report.json" "$work/sim/report.json" || fail "run $x's report is wrong"
           no_leftovers "$work/$x" ;;
        *) fail "run $x exited $rc, expected 0 or 5: $(cat "$work/$x.err")" ;;
      esac
    done
    [[ $((rc_d + rc_e)) -eq 5 ]] || fail "two run.sh of one run on one domain: exits $rc_d and $rc_e, expected 0 and 5"
    # F: through a discovery server (run.sh's own), a second emulator of the run, a client of that
    # server, is refused within the 0.75 s claim window run.sh gives its own emulator there.
    AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/small.yaml" --algorithm adaptive --run "${run}f" --domain "$domain" \
      --discovery-server --real-time 20 --out "$work/f" >/dev/null 2>"$work/f.err" &
    f=$!; mine+=("$f")
    wait_log "$work/f/logs/channel.log" "virtual clock starts" 120
    grep -q "(0.75 s window)" "$work/f/logs/channel.log" || fail "run.sh gave its emulator no 0.75 s claim window: $(head -2 "$work/f/logs/channel.log")"
    mkdir -p "$work/g"
    AQUAPATH_DISCOVERY_SERVER="127.0.0.1:$((20000 + 7 * domain))" FASTRTPS_DEFAULT_PROFILES_FILE="$src/deploy/fastdds_profiles.xml" \
      "$build/channel_emulator/aquapath-channel" --scenario "$work/small.yaml" --algorithm adaptive --run "${run}f" \
      --domain "$domain" --claim-window 0.75 --out "$work/g" >/dev/null 2>"$work/g.err"
    rc=$?
    [[ $rc -eq 5 ]] || fail "a second emulator through the discovery server exited $rc, expected 5 (refused): $(tail -2 "$work/g.err")"
    grep -q "another channel emulator of run" "$work/g.err" || fail "the emulator does not say why: $(cat "$work/g.err")"
    kill -0 "$f" 2>/dev/null || fail "run F ended before G was refused: the test proves nothing"
    kill -TERM "$f"; wait "$f"
    no_leftovers "$work/f"
    ;;
  secure)
    "$sim" run "$work/small.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    # A stranger (no credentials) listens to modem/tx, then injects malformed frames, during
    # each run; paced (--real-time 20) so that the run outlasts both.
    stranger() {  # stranger RUN_NAME DIR: listens 4 s, then injects for 4 s; writes DIR.heard
      wait_log "$2/logs/channel.log" "virtual clock starts" 120
      "$build/tests/aquapath-inject" --run "$1" --domain "$domain" --listen --seconds 4 >"$2.heard" ||
        fail "the listener failed"
      "$build/tests/aquapath-inject" --run "$1" --domain "$domain" --node 2 --count 20 --seconds 4 ||
        fail "the injector failed"
      if [[ -d "$2/pki" ]]; then
        AQUAPATH_SECURE_DIR="$2/pki" AQUAPATH_SECURE_ID=node-1 "$build/tests/aquapath-inject" --run "$1" \
          --domain "$domain" --node 1 --forge 2 --count 10 --seconds 3 >"$2.forged" || fail "the forger failed"
      fi
    }
    for mode in plain secure; do
      flag=(); [[ $mode == secure ]] && flag=(--secure)
      AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/small.yaml" --algorithm adaptive --run "$run$mode" \
        --domain "$domain" --real-time 20 "${flag[@]}" --out "$work/$mode" >/dev/null 2>"$work/$mode.err" &
      p=$!; mine+=("$p")
      stranger "$run$mode" "$work/$mode"
      wait "$p" || fail "run.sh ${flag[*]} exited $?: $(cat "$work/$mode.err")"
      no_leftovers "$work/$mode"
    done
    heard_plain=$(tr -dc 0-9 <"$work/plain.heard") heard_secure=$(tr -dc 0-9 <"$work/secure.heard")
    echo "a stranger read $heard_plain frames of the plain run, $heard_secure of the secure run"
    (( heard_plain > 0 )) || fail "the listener read nothing of the plain run: the test proves nothing"
    (( heard_secure == 0 )) || fail "a participant without credentials read $heard_secure frames of the secure run"
    grep -Eq '"frames_rejected": [1-9]' "$work/plain/report.json" || fail "the stranger's frames did not reach the plain run"
    "$sim" compare-reports "$work/secure/report.json" "$work/sim/report.json" --ignore frames_rejected ||
      fail "the secure run differs from the in-process run"
    cat "$work/secure.forged"
    grep -q "2's channel: denied" "$work/secure.forged" || fail "sensor 1's credentials could write on sensor 2's channel"
    rejected=$(grep -o '"frames_rejected": [0-9]*' "$work/secure/report.json" | head -1 | tr -dc 0-9)
    echo "the secure run rejected $rejected frames (10 forged by sensor 1's credentials as sensor 2)"
    # The forged frames are refused as they are met (when sensor 1 next transmits); the
    # stranger's 40 would make more than 10.
    (( rejected >= 1 && rejected <= 10 )) || fail "the secure run rejected $rejected frames, expected 1 to 10"
    grep -q 'BEGIN CERTIFICATE' "$work/secure/pki/channel.pem" || fail "no credentials made"
    ;;
  options)
    # Each bad option: exit 2, a message naming it, no process started, no report.
    expect_bad() {  # expect_bad WORD ARGS...
      local word="$1"; shift
      rm -rf "$work/o"
      AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$@" >/dev/null 2>"$work/o.err"
      local rc=$?
      [[ $rc -eq 2 ]] || fail "run.sh $* exited $rc, expected 2"
      grep -q -- "$word" "$work/o.err" || fail "run.sh $*: the message does not name $word: $(cat "$work/o.err")"
      [[ ! -f "$work/o/logs/pids" ]] || fail "run.sh $* started processes"
    }
    s="$work/small.yaml"
    expect_bad "no readable scenario" "$work/none.yaml" --out "$work/o"
    expect_bad "--algorithm" "$s" --out "$work/o" --algorithm
    expect_bad "voronio" "$s" --out "$work/o" --algorithm voronio
    expect_bad "--domain" "$s" --out "$work/o" --domain 233
    expect_bad "--domain" "$s" --out "$work/o" --domain -1
    expect_bad "--domain" "$s" --out "$work/o" --domain x
    # 70 sensors, one process each, on domain 232 (ports for 63 participants on one host).
    { echo "sensors: {spacing_m: 5, depths_m: [$(printf '10, %.0s' $(seq 69))10]}"; echo "algorithm: adaptive"; } >"$work/seventy.yaml"
    expect_bad "ports for 63 participants" "$work/seventy.yaml" --out "$work/o" --domain 232
    expect_bad "--step-timeout" "$s" --out "$work/o" --step-timeout 0
    expect_bad "--step-timeout" "$s" --out "$work/o" --step-timeout abc
    expect_bad "--real-time" "$s" --out "$work/o" --real-time -1
    expect_bad "--per-process" "$s" --out "$work/o" --per-process 0
    expect_bad "--run" "$s" --out "$work/o" --run "a b"
    expect_bad "--run" "$s" --out "$work/o" --run "a/b"
    expect_bad "unknown option" "$s" --out "$work/o" --colour
    # the network options (docs/dds.md, "Network", "Several hosts", "ROS 2 names")
    expect_bad "--interface" "$s" --out "$work/o" --interface eth0
    expect_bad "--peers" "$s" --out "$work/o" --peers 10.0.0.1,x
    expect_bad "--peers" "$s" --out "$work/o" --peers 10.0.0.1,
    expect_bad "--discovery-server" "$s" --out "$work/o" --discovery-server 10.0.0.1:99999
    expect_bad "--discovery-server" "$s" --out "$work/o" --discovery-server host:11811
    expect_bad "--profiles" "$s" --out "$work/o" --profiles "$work/none.xml"
    expect_bad "--hosts" "$s" --out "$work/o" --hosts "$work/none.txt"
    printf 'a 10.0.0.1 channel,sensor\n' >"$work/badrole.txt"
    expect_bad "unknown role 'sensor'" "$s" --out "$work/o" --hosts "$work/badrole.txt"
    printf 'a 10.0.0.1 channel\nb 10.0.0.2 channel,robot\n' >"$work/twochannels.txt"
    expect_bad "exactly one host must have the role channel" "$s" --out "$work/o" --hosts "$work/twochannels.txt"
    printf 'a 10.0.0.256 channel\n' >"$work/badaddr.txt"
    expect_bad "line 1: ADDRESS" "$s" --out "$work/o" --hosts "$work/badaddr.txt"
    printf 'a 10.0.0.1 channel no-such-launcher x\n' >"$work/badlauncher.txt"
    expect_bad "launcher 'no-such-launcher'" "$s" --out "$work/o" --hosts "$work/badlauncher.txt"
    expect_bad "--interface and --hosts" "$s" --out "$work/o" --hosts "$work/twochannels.txt" --interface 10.0.0.1
    expect_bad "--run" "$s" --out "$work/o" --ros2 --run a.b
    expect_bad "--ros2 and --secure" "$s" --out "$work/o" --ros2 --secure
    ROS_DOMAIN_ID=300 expect_bad "ROS_DOMAIN_ID" "$s" --out "$work/o" --ros2
    touch "$work/file"
    expect_bad "--out" "$s" --out "$work/file/sub"
    printf 'sensors: {spacing_m: 15, depths_m: [10, 10]}\nalgorithm: "voronio"\n' >"$work/badalg.yaml"
    expect_bad "voronio" "$work/badalg.yaml" --out "$work/o"
    printf 'sensors: {spacing_m: -15, depths_m: [10, 10]}\n' >"$work/badkey.yaml"
    expect_bad "spacing_m" "$work/badkey.yaml" --out "$work/o"
    # and a quoted algorithm is read as the scenario means it (issue 13, defect 2)
    printf 'sensors: {spacing_m: 15, depths_m: [10, 10, 10]}\nalgorithm: "voronoi"\n' >"$work/quoted.yaml"
    AQUAPATH_BIN="$build" timeout 200 "$src/deploy/run.sh" "$work/quoted.yaml" --run "$run" --domain "$domain" \
      --out "$work/q" >/dev/null 2>"$work/q.err" || fail "the quoted-algorithm run exited $?"
    grep -q '"algorithm": "voronoi"' "$work/q/report.json" || fail "the quoted algorithm was not run"
    no_leftovers "$work/q"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
