#!/usr/bin/env bash
# Discovery traffic of one distributed run (issue 10, quiet discovery): captures the run's DDS
# domain on loopback with tshark for a bounded time while deploy/run.sh runs, and counts every
# packet and the participant announcements (SPDP, the writer entity 0x000100c2) in it.
#
#   bench/discovery_capture.sh SECONDS DOMAIN RUN_SH SCENARIO [run.sh options...]
# Needs tshark (apt-get install tshark) and the right to capture on lo (root).
set -euo pipefail
seconds="${1:?usage: discovery_capture.sh SECONDS DOMAIN RUN_SH SCENARIO [options]}" domain="${2:?}" run_sh="${3:?}"
shift 3
command -v tshark >/dev/null || { echo "discovery_capture.sh: needs tshark (apt-get install tshark)" >&2; exit 2; }
[[ "$domain" =~ ^[0-9]+$ ]] && ((domain <= 232)) || { echo "discovery_capture.sh: DOMAIN = '$domain': must be 0..232" >&2; exit 2; }
work="$(mktemp -d "${TMPDIR:-/tmp}/aquapath-capture.XXXXXX")"
trap 'rm -rf "$work"' EXIT
# The domain's ports: multicast and unicast of participant ids 0..255 (7400 + 250 d + 10 + 2 i + 1).
lo=$((7400 + 250 * domain)) hi=$((7400 + 250 * domain + 10 + 2 * 255 + 1))
# ... and the port of run.sh's discovery server for this domain (20000 + 7 d), when it uses one.
ds=$((20000 + 7 * domain))
tshark -q -i lo -f "udp and (portrange $lo-$hi or port $ds)" -a "duration:$seconds" -w "$work/run.pcapng" 2>"$work/tshark.log" &
capture=$!
sleep 2  # tshark is listening
start=$(date +%s.%N)
"$run_sh" "$@" --domain "$domain" --out "$work/out" >/dev/null 2>"$work/run.log" || echo "run.sh exited $?" >&2
wall=$(echo "$(date +%s.%N) - $start" | bc)
wait "$capture" || true
total=$(tshark -r "$work/run.pcapng" 2>/dev/null | wc -l)
bytes=$(tshark -r "$work/run.pcapng" -T fields -e frame.len 2>/dev/null | awk '{s += $1} END {print s + 0}')
spdp=$(tshark -r "$work/run.pcapng" -Y "rtps.sm.wrEntityId == 0x000100c2" 2>/dev/null | wc -l)
spdp_bytes=$(tshark -r "$work/run.pcapng" -Y "rtps.sm.wrEntityId == 0x000100c2" -T fields -e frame.len 2>/dev/null |
  awk '{s += $1} END {print s + 0}')
printf 'run %.1f s; capture %s s: %s packets (%s bytes), %s announcements (%s bytes), %.0f announcements/s of the run\n' \
  "$wall" "$seconds" "$total" "$bytes" "$spdp" "$spdp_bytes" "$(echo "$spdp / $wall" | bc -l)"
