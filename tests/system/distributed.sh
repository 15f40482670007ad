#!/usr/bin/env bash
# System tests of the distributed run (ctest -R system): deploy/run.sh starts the real processes.
#   distributed.sh CASE BUILD_DIR SOURCE_DIR
# equality: run.sh's report equals `aquapath-sim run --mode network` for all four algorithms
# fault:    a node process killed by hand mid-run: the run goes on, degraded, and the crash entry
#           at the time the report gives reproduces it
# kill:     run.sh --kill 2@60 equals the in-process run with that crash entry (and a silent
#           sensor that its live neighbours re-link past: their give-ups are in the report)
# restart:  a crashed sensor restarts (docs/faults.md, "restart"): run.sh starts its process again
#           and the report equals the in-process run with the same entries, on both schedules
# foreign:  malformed samples from a foreign participant are refused and counted; results unchanged
# realtime: --real-time paces the virtual clock and changes no result
# parallel: the parallel schedule with the packed codec, with loss: run.sh equals aquapath-sim
set -uo pipefail
case_name="$1" build="$2" src="$3"
sim="$build/sim/aquapath-sim"
work="$(mktemp -d)"
run="sys${case_name}$$"
domain=$(( ($$ % 60) + 160 ))
trap 'pkill -KILL -f -- "--run $run( |$)" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; [[ -d "$work/dds/logs" ]] && tail -n 5 "$work"/dds/logs/*.log; exit 1; }
shm_before=$(ls /dev/shm | wc -l)
no_leftovers() {
  sleep 0.5
  if pgrep -f -- "--run $run( |$)" >/dev/null; then fail "processes of run $run are still running"; fi
  local shm_after
  shm_after=$(ls /dev/shm | wc -l)
  [[ $shm_after -le $shm_before ]] || fail "the run left $((shm_after - shm_before)) segments in /dev/shm"
}

cp "$src/tests/system/small.yaml" "$work/small.yaml"

case "$case_name" in
  equality)
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/small.yaml" --algorithm all --run "$run" --domain "$domain" \
      --out "$work/dds" >/dev/null || fail "run.sh exited $?"
    "$sim" run "$work/small.yaml" --algorithm all --mode network --quiet --out "$work/sim" >/dev/null || fail "aquapath-sim failed"
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs"
    # ... with the nodes stepping in lookahead windows, many at once (issue 10): every sub-run
    # logs its mean occupancy; the sensors' protocols reach 1.5 or more even on 5 sensors
    awk '/mean occupancy/ {n++; o = $0; sub(/.*mean occupancy /, "", o); o += 0; if (o > m) m = o}
         END {exit !(n >= 4 && m >= 1.5)}' "$work/dds/logs/channel.log" ||
      fail "the emulator did not step many nodes per window: $(grep -h 'mean occupancy' "$work/dds/logs/channel.log")"
    # and with the discovery server
    if command -v fast-discovery-server >/dev/null; then
      AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/small.yaml" --algorithm all --run "$run" --domain "$domain" \
        --discovery-server --out "$work/dds" >/dev/null || fail "run.sh --discovery-server exited $?"
    fi
    "$sim" run "$work/small.yaml" --algorithm all --mode network --quiet --out "$work/sim" >/dev/null || fail "aquapath-sim failed"
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs"
    grep -q '"processes"' "$work/dds/report.json" || fail "the report does not list the processes"
    no_leftovers
    ;;
  parallel)
    sed 's/adaptive: {min_iterations: 5, max_iterations: 30}/adaptive: {min_iterations: 5, max_iterations: 30, schedule: parallel}/;
         s/channel: {range_m: 40,/channel: {range_m: 40, codec: packed,/' "$work/small.yaml" >"$work/parallel.yaml"
    grep -q "schedule: parallel" "$work/parallel.yaml" && grep -q "codec: packed" "$work/parallel.yaml" || fail "sed"
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/parallel.yaml" --algorithm all --run "$run" \
      --domain "$domain" --out "$work/dds" >/dev/null || fail "run.sh exited $?"
    "$sim" run "$work/parallel.yaml" --algorithm all --mode network --quiet --out "$work/sim" >/dev/null || fail "aquapath-sim failed"
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs"
    grep -q '"schedule": "parallel"' "$work/dds/report.json" || fail "the report does not name the parallel schedule"
    no_leftovers
    ;;
  fault)
    # A node process killed by hand mid-run: the emulator finds it gone after the step timeout,
    # takes it as crashed at that step's simulated time and carries on; the in-process run with
    # that crash entry reproduces the report to the bit (docs/faults.md).
    # Unpaced, the clock steps small.yaml's ADAPTIVE (583 s simulated) in ~0.2 s, too short a
    # window for a kill by hand on a loaded machine. Paced at 300 simulated seconds a second
    # (pacing changes no result: system.realtime) it lasts ≥ 1.9 s, and the kill 0.5 s after the
    # clock starts lands mid-run (near 150 s simulated) unless it is 1.4 s late; give_up_after 5
    # keeps the degraded run short (~1 070 s simulated instead of ~5 600 s with the default 30).
    { cat "$work/small.yaml"; echo "faults_detection: {give_up_after: 5}"; } >"$work/fault.yaml"
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/fault.yaml" --algorithm adaptive --run "$run" \
      --domain "$domain" --step-timeout 3 --real-time 300 --out "$work/dds" >/dev/null &
    runsh=$!
    for _ in $(seq 1500); do grep -q "virtual clock starts" "$work/dds/logs/channel.log" 2>/dev/null && break; sleep 0.02; done
    sleep 0.5  # mid-run
    victim=$(pgrep -f -- "aquapath-node .*--run $run .*--sensors 4$") || fail "no node process for sensor 4"
    kill -KILL $victim
    wait $runsh
    rc=$?
    [[ $rc -eq 0 ]] || fail "run.sh exited $rc, expected 0 (the run goes on without sensor 4)"
    [[ -f "$work/dds/report.json" ]] || fail "no report written"
    grep -q '"status": "degraded"' "$work/dds/report.json" || fail "the report does not say degraded"
    at=$(python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['runs'][0]['lost_sensors'][0]; \
assert r['id'] == 4; print(repr(r['lost_at_s']))" "$work/dds/report.json") || fail "the report does not list sensor 4 as lost"
    { cat "$work/fault.yaml"; echo "faults: [{kind: crash, sensor: 4, at_s: $at}]"; } >"$work/crash.yaml"
    "$sim" run "$work/crash.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the crash entry does not reproduce it"
    no_leftovers
    ;;
  kill)
    # run.sh --kill: the emulator kills sensor 2's process at simulated time 60 s; the report
    # equals the in-process run with the entry {kind: crash, sensor: 2, at_s: 60}. In the same
    # run sensor 4 is silent over [10, 150) s, and with faults_detection.give_up_after 2 its live
    # neighbours re-link past it: their give-ups travel in SensorResult (lost_ids, lost_at_s), so
    # the distributed report names them as the in-process one does.
    { cat "$work/small.yaml"; echo "faults: [{kind: silent, sensor: 4, from_s: 10, to_s: 150}]"
      echo "faults_detection: {give_up_after: 2}"; } >"$work/kill.yaml"
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/kill.yaml" --algorithm adaptive --run "$run" \
      --domain "$domain" --kill 2@60 --out "$work/dds" >/dev/null || fail "run.sh exited $?"
    { cat "$work/small.yaml"; echo "faults: [{kind: silent, sensor: 4, from_s: 10, to_s: 150}, {kind: crash, sensor: 2, at_s: 60}]"
      echo "faults_detection: {give_up_after: 2}"; } >"$work/crash.yaml"
    "$sim" run "$work/crash.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs"
    grep -q '"status": "degraded"' "$work/dds/report.json" || fail "the report does not say degraded"
    grep -q "re-linked past sensor 4" "$work/dds/report.json" || fail "the report does not say who re-linked past sensor 4"
    grep -q "sensor 2 crashed at simulated time 60" "$work/dds/logs/channel.log" || fail "the emulator did not kill sensor 2"
    # ... and on the parallel schedule (missed heartbeats, docs/faults.md): --kill 3@40 equals the entry.
    sed 's/adaptive: {min_iterations: 5, max_iterations: 30}/adaptive: {min_iterations: 5, max_iterations: 30, schedule: parallel}/' \
      "$work/small.yaml" >"$work/parallel.yaml"
    grep -q "schedule: parallel" "$work/parallel.yaml" || fail "sed"
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/parallel.yaml" --algorithm adaptive --run "$run" \
      --domain "$domain" --kill 3@40 --out "$work/dds" >/dev/null || fail "run.sh (parallel) exited $?"
    { cat "$work/parallel.yaml"; echo "faults: [{kind: crash, sensor: 3, at_s: 40}]"; } >"$work/crash.yaml"
    "$sim" run "$work/crash.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs (parallel)"
    grep -q '"status": "degraded"' "$work/dds/report.json" || fail "the parallel report does not say degraded"
    grep -q '"schedule": "parallel"' "$work/dds/report.json" || fail "the report does not name the parallel schedule"
    # ... and a crash at an iteration (faults[].at_iteration): the emulator's simulator crashes
    # sensor 3 as it would send its DepthUpdate of sweep 4 and kills its process; equal to aquapath-sim.
    { cat "$work/small.yaml"; echo "faults: [{kind: crash, sensor: 3, at_iteration: 4}]"; } >"$work/iteration.yaml"
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/iteration.yaml" --algorithm adaptive --run "$run" \
      --domain "$domain" --out "$work/dds" >/dev/null || fail "run.sh (at_iteration) exited $?"
    "$sim" run "$work/iteration.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs (at_iteration)"
    grep -q '"lost_at_iteration": 4' "$work/dds/report.json" || fail "the report does not list sensor 3 at iteration 4"
    grep -q "sensor 3 crashed at simulated time" "$work/dds/logs/channel.log" || fail "the emulator did not kill sensor 3"
    # ... and the robot's notice (RobotQuery.want = 2, docs/faults.md): on bench/faults.sh's network
    # a kill the network cannot see (after the stop on the token chain, sensor 7 ahead of the robot;
    # after its neighbours knew sensor 5 Final on the parallel schedule) is found by the robot's
    # give-up and re-adapted for (more iterations than without the kill); equal to aquapath-sim.
    for case in "sequential 7@1400" "parallel 5@300"; do
      set -- $case
      sed "s/^adaptive: {\(.*\)}/adaptive: {\1, schedule: $1}\nchannel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40}/; /missing:/d" \
        "$src/deploy/scenarios/thesis-5-9-5-missing.yaml" >"$work/notice.yaml"
      grep -q "schedule: $1" "$work/notice.yaml" || fail "sed"
      AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/notice.yaml" --algorithm adaptive --run "$run" \
        --domain "$domain" --kill "$2" --out "$work/dds" >/dev/null 2>&1 || fail "run.sh (notice, $1) exited $?"
      "$sim" run "$work/notice.yaml" --algorithm adaptive --mode network --quiet --out "$work/clean" >/dev/null
      { cat "$work/notice.yaml"; echo "faults: [{kind: crash, sensor: ${2%@*}, at_s: ${2#*@}}]"; } >"$work/crash.yaml"
      "$sim" run "$work/crash.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
      "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs (notice, $1)"
      python3 - "$work/dds/report.json" "$work/clean/report.json" <<'PY' || fail "no re-adaptation after the notice ($1)"
import json, sys
killed, clean = (json.load(open(f))["runs"][0] for f in sys.argv[1:3])
sys.exit(not (killed["status"] == "degraded" and killed["iterations"] > clean["iterations"]))
PY
    done
    no_leftovers
    ;;
  restart)
    # The scenario's entries: sensor 3 crashes at 40 s, restarts at 200 s, crashes at 300 s and
    # restarts at 400 s, in each of the four sub-runs of --algorithm all (VORONOI ends before the
    # first restart: its next sub-run starts sensor 3's process again). Equal to aquapath-sim.
    { cat "$work/small.yaml"
      echo "faults: [{kind: crash, sensor: 3, at_s: 40}, {kind: restart, sensor: 3, at_s: 200},"
      echo "         {kind: crash, sensor: 3, at_s: 300}, {kind: restart, sensor: 3, at_s: 400}]"; } >"$work/restart.yaml"
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/restart.yaml" --algorithm all --run "$run" \
      --domain "$domain" --out "$work/dds" >/dev/null || fail "run.sh exited $?"
    "$sim" run "$work/restart.yaml" --algorithm all --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs"
    grep -q '"restarted_at_s": 400' "$work/dds/report.json" || fail "the report does not list the second restart"
    [[ $(grep -c "sensor 3 is back" "$work/dds/logs/channel.log") -eq 5 ]] || fail "sensor 3 did not come back 5 times"
    grep -q "sensor 3 crashed in an earlier sub-run" "$work/dds/logs/channel.log" || fail "no new process for the next sub-run"
    no_leftovers
    # ... on the parallel schedule, by run.sh's options: --kill 3@40 --restart 3@150.
    sed 's/adaptive: {min_iterations: 5, max_iterations: 30}/adaptive: {min_iterations: 5, max_iterations: 30, schedule: parallel}/' \
      "$work/small.yaml" >"$work/parallel.yaml"
    grep -q "schedule: parallel" "$work/parallel.yaml" || fail "sed"
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/parallel.yaml" --algorithm adaptive --run "$run" \
      --domain "$domain" --kill 3@40 --restart 3@150 --out "$work/dds" >/dev/null || fail "run.sh (parallel) exited $?"
    { cat "$work/parallel.yaml"; echo "faults: [{kind: crash, sensor: 3, at_s: 40}, {kind: restart, sensor: 3, at_s: 150}]"; } >"$work/crash.yaml"
    "$sim" run "$work/crash.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "the distributed report differs (parallel)"
    grep -q '"restarted_at_s": 150' "$work/dds/report.json" || fail "the parallel report does not list the restart"
    # A restart needs a crash before it, and one sensor per process: refused (bad input, exit 2).
    AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/restart.yaml" --run "$run" --domain "$domain" \
      --restart 3@500 --per-process 2 --out "$work/refused" 2>"$work/err" >/dev/null
    [[ $? -eq 2 ]] && grep -q "restart needs --per-process 1" "$work/err" || fail "--restart with --per-process 2 not refused"
    AQUAPATH_BIN="$build" "$src/deploy/run.sh" "$work/parallel.yaml" --run "$run" --domain "$domain" --kill 3@40 \
      --restart 2@150 --out "$work/refused" 2>"$work/err" >/dev/null
    [[ $? -eq 2 ]] && grep -q "sensor 2 has no crash before it" "$work/err" || fail "--restart without a crash not refused"
    no_leftovers
    ;;
  foreign)
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/small.yaml" --algorithm adaptive --run "$run" --domain "$domain" \
      --out "$work/dds" >/dev/null &
    runsh=$!
    "$build/tests/aquapath-inject" --run "$run" --domain "$domain" --node 2 --count 20 --seconds 60 ||
      fail "the injector failed"
    wait $runsh || fail "run.sh exited $?"
    "$sim" run "$work/small.yaml" --algorithm adaptive --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" --ignore frames_rejected || fail "results changed"
    grep -Eq '"frames_rejected": [1-9]' "$work/dds/report.json" || fail "no rejected frame counted"
    no_leftovers
    ;;
  realtime)
    # --real-time 100: the depth run's 235 s of simulated time take at least 2.35 s of wall time.
    start=$(date +%s%N)
    AQUAPATH_BIN="$build" timeout 300 "$src/deploy/run.sh" "$work/small.yaml" --algorithm depth --run "$run" --domain "$domain" \
      --real-time 100 --out "$work/dds" >/dev/null || fail "run.sh exited $?"
    elapsed_ms=$(( ($(date +%s%N) - start) / 1000000 ))
    sim_ms=$(grep -m1 '"sim_time_s"' "$work/dds/report.json" | tr -dc '0-9.' | awk '{printf "%d", $1 * 10}')
    (( elapsed_ms >= sim_ms )) || fail "ran in ${elapsed_ms} ms, faster than simulated time / 100 (${sim_ms} ms)"
    "$sim" run "$work/small.yaml" --algorithm depth --mode network --quiet --out "$work/sim" >/dev/null
    "$sim" compare-reports "$work/dds/report.json" "$work/sim/report.json" || fail "pacing changed the results"
    no_leftovers
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
