#!/usr/bin/env bash
# The sanitizer build: clang with AddressSanitizer, UBSan and libFuzzer's coverage (a separate
# build folder), then the non-system tests under the sanitizers and/or each fuzz target.
#
#   deploy/fuzz.sh [--tests] [--fuzz SECONDS] [BUILD_DIR]   (default BUILD_DIR: build-san)
#
# --tests         ctest -E system in BUILD_DIR (every unit and CLI test under ASan+UBSan)
# --fuzz SECONDS  tests/fuzz/run.sh: each libFuzzer target for SECONDS from its corpus
# Without either, it only builds. deploy/test.sh (CI) runs `--tests --fuzz 10`.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tests=0 fuzz_s=0 build="$here/build-san"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --tests) tests=1; shift ;;
    --fuzz) [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: --fuzz needs a number of seconds" >&2; exit 2; }
            fuzz_s="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1'" >&2; exit 2 ;;
    *) build="$1"; shift ;;
  esac
done

packages=(
  clang                # the compiler of the sanitizer build (libFuzzer needs clang)
  libclang-rt-14-dev   # compiler-rt: the ASan, UBSan and libFuzzer runtimes clang links
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "fuzz.sh: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# -O2 -g: fast fuzzing, stacks with lines.
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DAQUAPATH_FUZZ=ON -DAQUAPATH_BUILD_BENCH=OFF -DAQUAPATH_BUILD_PROCESSES=OFF >/dev/null
cmake --build "$build" -j 2

# Undefined behaviour and leaks fail; reports carry a stack.
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0"
# Not under the sanitizers (they run in the Release build, deploy/test.sh): the system tests (DDS
# processes; not built here), and two end-to-end runs of the study code whose parts the
# tests/study unit tests cover under the sanitizers: reproduce.page (Chromium; 102 s under ASan)
# and cli.sweep_jobs (76 s). CI's budget is 20 minutes.
if ((tests)); then
  (cd "$build" && ctest --output-on-failure -j 2 --timeout 600 -E '^(system[.]|reproduce[.]page$|cli[.]sweep_jobs$)')
fi
if ((fuzz_s)); then
  AQUAPATH_FUZZ_ARTIFACTS="$build/fuzz-artifacts" "$here/tests/fuzz/run.sh" "$build" "$fuzz_s"
fi
