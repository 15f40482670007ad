#!/usr/bin/env bash
# Installs every dependency from Debian packages (idempotent, non-interactive) and builds aquapath.
# Usage: deploy/setup.sh [BUILD_DIR]   (default: build; env AQUAPATH_BUILD_TYPE, default Release)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"

packages=(
  build-essential cmake ninja-build pkg-config   # toolchain
  clang-format         # the tree's format, checked by ctest -R format
  libeigen3-dev        # linear algebra: Cholesky solve of the posterior error
  libcgal-dev          # Voronoi diagram / Delaunay triangulation for VORONOI_PATH
  libspdlog-dev        # one named logger per process
  libyaml-cpp-dev      # scenario files
  libcli11-dev         # command-line parsing
  nlohmann-json3-dev   # report.json
  libfastrtps-dev libfastcdr-dev fastddsgen   # DDS participants and the IDL types (idl/)
  fastdds-tools        # the discovery server behind deploy/run.sh --discovery-server
  libgtest-dev libgmock-dev   # unit and system tests
  libbenchmark-dev     # benchmarks
  tshark               # bench/discovery_capture.sh: discovery packets of a run on loopback
  openssl              # deploy/pki.sh: the CA, identities and signed documents of deploy/run.sh --secure
  chromium             # headless browser: ctest -R reproduce.page renders out/reproduce/index.html and counts what it shows
  cyclonedds-dev cyclonedds-tools   # another vendor: ctest -R interop.cyclone builds a Cyclone DDS reader with idlc
                                    # from idl/aquapath.idl and checks what it reads of a run against report.json
  dpkg-dev             # dpkg-shlibdeps: cpack -G DEB derives the package's Depends from the executables (ctest -R install.deb)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${AQUAPATH_BUILD_TYPE:-Release}" >/dev/null
# Two jobs: CGAL's translation unit alone takes ~700 MB and the machine has 2 cores.
cmake --build "$build" -j 2
