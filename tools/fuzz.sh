#!/usr/bin/env bash
# Fuzz the scenario and vehicle loaders with libFuzzer (clang, ASan + UBSan).
#
#   bash tools/fuzz.sh [SECONDS]     # default 60 s per fuzzer
#
# Builds build/fuzz/fuzz_scenario and build/fuzz/fuzz_vehicle from tests/fuzz/*.cpp and the
# lib/morpheus/*/*.cpp sources, seeds build/fuzz/corpus_scenario and build/fuzz/corpus_vehicle from
# scenarios/*.yaml, scenarios/vehicles/*.yaml, tests/malformed/**/*.yaml and tests/fuzz/seeds/*.yaml
# (short runnable scenarios; the corpora persist between runs), then runs each fuzzer for SECONDS. Prints libFuzzer's "Done N runs" line per
# fuzzer. Findings (crash, sanitizer report, non-InputError exception, timeout > 10 s, RSS > 4 GB)
# land in build/fuzz/artifacts/<fuzzer>/ with the log in build/fuzz/<fuzzer>.log; the script then
# exits 1. Reproduce one with: build/fuzz/<fuzzer> ARTIFACT
#
# Environment: CXX (default clang++), JOBS (parallel compiles, default nproc),
# MORPHEUS_FUZZ_NO_RUN=1 (load only, do not run the short simulation), FUZZ_ARGS (extra
# libFuzzer arguments).
set -euo pipefail

SECONDS_PER_FUZZER="${1:-60}"
if ! [[ "$SECONDS_PER_FUZZER" =~ ^[0-9]+$ ]] || [ "$SECONDS_PER_FUZZER" -lt 1 ]; then
  echo "usage: bash tools/fuzz.sh [SECONDS]   (a whole number of seconds >= 1, default 60)" >&2
  exit 2
fi

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/build/fuzz"
CXX="${CXX:-clang++}"
JOBS="${JOBS:-$(nproc)}"

if ! command -v "$CXX" >/dev/null; then
  echo "error: $CXX not found (apt-get install -y clang-14 libclang-rt-14-dev)" >&2
  exit 2
fi

mkdir -p "$OUT/obj"

SAN=(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
CXXFLAGS=(-std=c++17 -g -O1 "${SAN[@]}"
  -I"$ROOT/lib" -I/usr/include/eigen3
  -DMORPHEUS_VERSION=\"fuzz\" -DMORPHEUS_SOURCE_DIR=\""$ROOT"\" -DMORPHEUS_MESH_DIR=\""$ROOT/meshes"\")
LIBS=(-lyaml-cpp -lsundials_cvode -lsundials_arkode -lsundials_nvecserial -lfmt -lassimp -lfcl -lccd -loctomap -loctomath)

# ---- build -------------------------------------------------------------------------------
# Library objects: instrumented for coverage (fuzzer-no-link) and the sanitizers; rebuilt when
# the source or any header under lib/ is newer than the object.
echo "== building fuzzers in $OUT"
newest_header="$(find "$ROOT/lib" "$ROOT/tests/fuzz" -name '*.hpp' -printf '%T@\n' | sort -n | tail -1)"
compile_one() {
  local src="$1" obj="$2"
  shift 2
  if [ -f "$obj" ]; then
    local t_obj t_src
    t_obj="$(stat -c %Y "$obj")"
    t_src="$(stat -c %Y "$src")"
    if [ "$t_obj" -ge "$t_src" ] && [ "$t_obj" -ge "${NEWEST_HEADER%.*}" ]; then return 0; fi
  fi
  echo "   $CXX ${src#"$ROOT"/}"
  "$CXX" "$@" -c "$src" -o "$obj"
}
export -f compile_one
export NEWEST_HEADER="$newest_header" CXX ROOT

objs=()
for src in "$ROOT"/lib/morpheus/*/*.cpp; do
  objs+=("$OUT/obj/$(basename "${src%.cpp}").o")
done
printf '%s\n' "$ROOT"/lib/morpheus/*/*.cpp |
  xargs -P "$JOBS" -I{} bash -c 'src="$1"; shift; compile_one "$src" "'"$OUT"'/obj/$(basename "${src%.cpp}").o" "$@"' _ {} \
    -fsanitize=fuzzer-no-link "${CXXFLAGS[@]}"

FUZZERS=(fuzz_scenario fuzz_vehicle)
for f in "${FUZZERS[@]}"; do
  echo "   $CXX tests/fuzz/$f.cpp -> build/fuzz/$f"
  "$CXX" -fsanitize=fuzzer "${CXXFLAGS[@]}" "$ROOT/tests/fuzz/$f.cpp" "${objs[@]}" "${LIBS[@]}" -o "$OUT/$f"
done

# ---- seed corpora ----------------------------------------------------------------------------
# Every seed is copied under its SHA-1 (libFuzzer's naming), so equal names in different
# directories do not collide and re-seeding is idempotent.
shopt -s nullglob globstar
seeds=("$ROOT"/scenarios/*.yaml "$ROOT"/scenarios/vehicles/*.yaml "$ROOT"/tests/malformed/**/*.yaml
  "$ROOT"/tests/fuzz/seeds/*.yaml)
for corpus in corpus_scenario corpus_vehicle; do
  mkdir -p "$OUT/$corpus"
  for s in "${seeds[@]}"; do
    cp -f "$s" "$OUT/$corpus/$(sha1sum "$s" | cut -d' ' -f1)"
  done
done
echo "== seeded corpora with ${#seeds[@]} files each"

# ---- fuzz ----------------------------------------------------------------------------------
# The harnesses make their per-process temp dirs under TMPDIR; a crashed process leaves its dir
# behind, so the area is wiped before every run.
export TMPDIR="$OUT/tmp"
rm -rf "$TMPDIR"
mkdir -p "$TMPDIR"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
summary=()
for f in "${FUZZERS[@]}"; do
  corpus="$OUT/corpus_${f#fuzz_}"
  artifacts="$OUT/artifacts/$f"
  log="$OUT/$f.log"
  mkdir -p "$artifacts"
  echo "== $f: ${SECONDS_PER_FUZZER} s, corpus $(find "$corpus" -type f | wc -l) files, log ${log#"$ROOT"/}"
  set +e
  # shellcheck disable=SC2086
  (cd "$OUT" && "./$f" -max_total_time="$SECONDS_PER_FUZZER" -timeout=10 -rss_limit_mb=4096 \
    -dict="$ROOT/tests/fuzz/yaml.dict" -artifact_prefix="$artifacts/" -print_final_stats=1 \
    ${FUZZ_ARGS:-} "$corpus") >"$log" 2>&1
  rc=$?
  set -e
  done_line="$(grep -E '^Done [0-9]+ runs' "$log" | tail -1 || true)"
  execs="$(grep -E '^stat::number_of_executed_units' "$log" | tail -1 | awk '{print $2}' || true)"
  if [ "$rc" -eq 0 ]; then
    echo "   $f: ${done_line:-<no Done line>} (corpus now $(find "$corpus" -type f | wc -l) files)"
    summary+=("$f: ok, ${execs:-?} executions")
  else
    status=1
    echo "   $f: FINDING (libFuzzer exit $rc) after ${execs:-?} executions; see ${log#"$ROOT"/}"
    grep -E '==[0-9]+==ERROR|==FINDING==|runtime error|ALARM|out-of-memory|deadly signal|Test unit written' "$log" |
      head -10 | sed 's/^/     /' || true
    summary+=("$f: FINDING (exit $rc), ${execs:-?} executions")
  fi
done

echo "== summary (${SECONDS_PER_FUZZER} s per fuzzer)"
printf '   %s\n' "${summary[@]}"
exit "$status"
