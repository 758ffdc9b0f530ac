#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) over lib/ and app/, using build/compile_commands.json.
# Exits non-zero on any finding. Run after tools/setup.sh. A file whose preprocessed text, compile
# command, .clang-tidy and clang-tidy version are those of an earlier clean check is not checked
# again (tools/tidy.py; the cache is $XDG_CACHE_HOME/morpheus-tidy, ~/.cache by default;
# TIDY_NO_CACHE=1 checks every file).
set -euo pipefail
cd "$(dirname "$0")/.."
# The compile database of a configuration without unity batches (one command per source), the
# Release build's flags; configured only (nothing is compiled there).
cmake -S . -B build/tidy-db -DCMAKE_BUILD_TYPE=Release -DMORPHEUS_UNITY_BUILD=OFF -DMORPHEUS_BUILD_TESTS=OFF \
  -DMORPHEUS_BUILD_BENCHMARKS=OFF -DMORPHEUS_BUILD_PYTHON=OFF -DMORPHEUS_BUILD_EXAMPLES=OFF >/dev/null
exec python3 tools/tidy.py build/tidy-db/compile_commands.json lib/morpheus/*/*.cpp app/*.cpp
