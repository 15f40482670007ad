#!/usr/bin/env bash
# Formats every C++ file of the tree with .clang-format (what `ctest -R format` checks).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
find core idl dds sim node robot planner_central channel_emulator tests bench \( -name '*.h' -o -name '*.cpp' \) -print0 |
  xargs -0 clang-format --style=file -i
