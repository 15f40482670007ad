#!/usr/bin/env bash
# Install and package tests (ctest -R install):
#   install.sh prefix BUILD_DIR SOURCE_DIR: `cmake --install` into a temporary prefix; from
#     there (working folder /, nothing of the tree on the way) aquapath-sim runs the installed
#     default scenario and its report equals the build tree's; reproduce finds the installed
#     experiments; aquapath-run runs a small scenario distributed with the installed processes;
#     a consumer project (tests/install/consumer) builds with find_package(aquapath) and runs.
#   install.sh deb BUILD_DIR SOURCE_DIR: `cpack -G DEB` makes aquapath_<version>_<arch>.deb; its
#     Depends name the runtime libraries; `apt-get install --simulate` resolves it on this
#     Debian; its files, unpacked with dpkg-deb into a folder, run the default scenario.
set -uo pipefail
case_name="$1" build="$(cd "$2" && pwd)" src="$(cd "$3" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
sim="$build/sim/aquapath-sim"

# The default scenario in the build tree, in-process: what every installed copy must reproduce.
reference() {
  "$sim" run "$src/deploy/scenarios/default.yaml" --out "$work/ref" --quiet >/dev/null || fail "the build tree's aquapath-sim failed"
}
# same_report PREFIX: the installed aquapath-sim, run from /, equals the build tree's run.
same_report() {
  local prefix="$1"
  (cd / && "$prefix/bin/aquapath-sim" run "$prefix/share/aquapath/scenarios/default.yaml" --out "$work/inst" --quiet \
    >/dev/null) || fail "the installed aquapath-sim failed"
  "$sim" compare-reports "$work/inst/report.json" "$work/ref/report.json" || fail "the installed run's report differs"
}

case "$case_name" in
  prefix)
    prefix="$work/prefix"
    cmake --install "$build" --prefix "$prefix" >"$work/install.log" || fail "cmake --install failed"
    for f in bin/aquapath-sim share/aquapath/scenarios/default.yaml share/aquapath/experiments share/aquapath/idl/aquapath.idl \
      share/doc/aquapath/README.md share/doc/aquapath/docs/dds.md lib/cmake/aquapath/aquapathConfig.cmake \
      include/aquapath/core/net/channel.h; do
      [[ -e "$prefix/$f" ]] || fail "not installed: $f"
    done
    reference
    same_report "$prefix"
    # reproduce without --experiments, from a folder without deploy/: the prefix's experiments.
    (cd "$work" && "$prefix/bin/aquapath-sim" reproduce --only no-such-id --out "$work/page" >/dev/null 2>"$work/reproduce.err")
    grep -q "no such experiment in $prefix/share/aquapath/experiments (table-5-1 " "$work/reproduce.err" ||
      fail "reproduce did not look in the prefix: $(cat "$work/reproduce.err")"
    if [[ -x "$prefix/bin/aquapath-run" ]]; then
      cat >"$work/small.yaml" <<'YAML'
seed: 3
sensors: {spacing_m: 15, depths_m: [10, 12, 10]}
robot_waypoints: {per_gap: 1, depths_m: 10}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 60, z_m: 10}}
adaptive: {min_iterations: 5, max_iterations: 30}
channel: {range_m: 40}
YAML
      (cd "$work" && env -u AQUAPATH_BIN timeout 120 "$prefix/bin/aquapath-run" small.yaml --algorithm depth \
        --run "inst$$" --domain $(( $$ % 50 + 60 )) >/dev/null 2>"$work/run.err") || fail "aquapath-run failed: $(tail -n 3 "$work/run.err")"
      # AQUAPATH_BIN unset: only the prefix's processes can have run (run.sh has no build/ next to it).
      "$sim" run "$work/small.yaml" --algorithm depth --mode network --out "$work/small" --quiet >/dev/null
      "$sim" compare-reports "$work/out/report.json" "$work/small/report.json" || fail "aquapath-run's report differs"
    fi
    start=$(date +%s%N)
    cmake -S "$src/tests/install/consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release >"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "the consumer does not configure"; }
    cmake --build "$work/consumer" >>"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "the consumer does not build"; }
    "$work/consumer/consumer" || fail "the consumer's result is wrong"
    echo "consumer configured and built in $(( ($(date +%s%N) - start) / 1000000 )) ms"
    ;;
  deb)
    command -v dpkg-deb >/dev/null && command -v dpkg-shlibdeps >/dev/null || fail "dpkg-deb/dpkg-shlibdeps missing (dpkg-dev)"
    (cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/pkg" >"$work/cpack.log" 2>&1) ||
      { tail -n 20 "$work/cpack.log"; fail "cpack failed"; }
    deb=$(ls "$work"/pkg/aquapath_*.deb 2>/dev/null | head -1)
    [[ -n "$deb" ]] || fail "no aquapath_*.deb made"
    depends=$(dpkg-deb -f "$deb" Depends)
    echo "$(basename "$deb"): Depends: $depends"
    for lib in libfastrtps2.9 libfastcdr1 libyaml-cpp0.7 libspdlog1 libstdc++6 libc6 bash; do
      [[ "$depends" == *"$lib"* ]] || fail "Depends lacks $lib"
    done
    # Resolvable here: apt-get's simulation (nothing is installed).
    apt-get install --simulate --no-install-recommends "$deb" >"$work/apt.log" 2>&1 || { cat "$work/apt.log"; fail "apt-get cannot install $deb"; }
    grep -q "^Inst aquapath " "$work/apt.log" || { cat "$work/apt.log"; fail "apt-get would not install aquapath"; }
    dpkg-deb -x "$deb" "$work/root"
    [[ -x "$work/root/usr/bin/aquapath-sim" && -f "$work/root/usr/share/aquapath/scenarios/default.yaml" ]] ||
      fail "the package lacks /usr/bin/aquapath-sim or /usr/share/aquapath/scenarios/default.yaml"
    reference
    same_report "$work/root/usr"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: install.$case_name"
