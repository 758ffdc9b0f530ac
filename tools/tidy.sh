#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) over lib/ and app/, using build/compile_commands.json.
# Exits non-zero on any finding. Run after tools/setup.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f build/compile_commands.json ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
files=$(ls lib/morpheus/*.cpp app/*.cpp)
# GCC-only flags in the compile database are unknown to clang-tidy: drop them quietly.
clang-tidy -p build --quiet --extra-arg=-Wno-unknown-warning-option $files
