#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) over lib/ and app/, using build/compile_commands.json.
# Exits non-zero on any finding. Run after tools/setup.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f build/compile_commands.json ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
# One clang-tidy per file, as many at once as there are CPUs (xargs exits non-zero if any
# finds something). GCC-only flags in the compile database are unknown to clang-tidy: dropped
# quietly.
ls lib/morpheus/*/*.cpp app/*.cpp |
  xargs -P "$(nproc)" -n 1 clang-tidy -p build --quiet --extra-arg=-Wno-unknown-warning-option
