#!/usr/bin/env bash
# Fuzz the loaders with libFuzzer (clang, ASan + UBSan).
#
#   bash tools/fuzz.sh [SECONDS]     # default 60 s per fuzzer
#
# Builds every harness tests/fuzz/fuzz_*.cpp in build-asan/ (tools/sanitizer_build.sh), seeds
# build-asan/fuzz/corpus_<name> (the scenario and vehicle fuzzers from scenarios/*.yaml,
# scenarios/vehicles/*.yaml, tests/malformed/**/*.yaml and tests/fuzz/seeds/*.yaml: short
# runnable scenarios; a harness's own seeds from tests/fuzz/seeds/<name>/; the corpora persist
# between runs), then runs each fuzzer for SECONDS. Prints libFuzzer's "Done N runs" line per
# fuzzer. Findings (crash, sanitizer report, non-InputError exception, timeout > 10 s, RSS > 4 GB)
# land in build-asan/fuzz/artifacts/<fuzzer>/ with the log in build-asan/fuzz/<fuzzer>.log; the
# script then exits 1. Reproduce one with: build-asan/tests/fuzz/<fuzzer> ARTIFACT
#
# Environment: JOBS (parallel compiles, default nproc), FUZZ_JOBS (harnesses run at once, default
# nproc), FUZZERS (the harnesses to run,
# space-separated, e.g. "fuzz_mesh fuzz_baseline"; default all), MORPHEUS_FUZZ_NO_RUN=1 (load only,
# do not run the short simulation), FUZZ_ARGS (extra libFuzzer arguments).
set -euo pipefail

SECONDS_PER_FUZZER="${1:-60}"
if ! [[ "$SECONDS_PER_FUZZER" =~ ^[0-9]+$ ]] || [ "$SECONDS_PER_FUZZER" -lt 1 ]; then
  echo "usage: bash tools/fuzz.sh [SECONDS]   (a whole number of seconds >= 1, default 60)" >&2
  exit 2
fi

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/build-asan/fuzz"
mkdir -p "$OUT"

# ---- build ----------------------------------------------------------------------------------
# The harnesses tests/fuzz/fuzz_*.cpp, built in build-asan/ (tools/sanitizer_build.sh: clang,
# ASan + UBSan, the library instrumented for coverage; the sanitizer suite of .ci/run shares it).
echo "== building fuzzers in build-asan/tests/fuzz"
bash "$ROOT/tools/sanitizer_build.sh" morpheus_fuzzers >/dev/null
BIN="$ROOT/build-asan/tests/fuzz"
FUZZERS_ASKED="${FUZZERS:-}"
FUZZERS=()
for src in "$ROOT"/tests/fuzz/fuzz_*.cpp; do FUZZERS+=("$(basename "${src%.cpp}")"); done
if [ -n "$FUZZERS_ASKED" ]; then
  read -r -a asked <<<"$FUZZERS_ASKED"
  for f in "${asked[@]}"; do
    [ -x "$BIN/$f" ] || { echo "error: no fuzzer $f (tests/fuzz/$f.cpp)" >&2; exit 2; }
  done
  FUZZERS=("${asked[@]}")
fi

# ---- seed corpora ----------------------------------------------------------------------------
# Every seed is copied under its SHA-1 (libFuzzer's naming), so equal names in different
# directories do not collide and re-seeding is idempotent.
shopt -s nullglob globstar
yaml_seeds=("$ROOT"/scenarios/*.yaml "$ROOT"/scenarios/vehicles/*.yaml "$ROOT"/tests/malformed/**/*.yaml
  "$ROOT"/tests/fuzz/seeds/*.yaml)
seeded=0
for f in "${FUZZERS[@]}"; do
  name="${f#fuzz_}"
  case "$name" in
    scenario | vehicle) seeds=("${yaml_seeds[@]}") ;;
    *) seeds=("$ROOT"/tests/fuzz/seeds/"$name"/*) ;;
  esac
  mkdir -p "$OUT/corpus_$name"
  for s in "${seeds[@]}"; do
    [ -f "$s" ] && cp -f "$s" "$OUT/corpus_$name/$(sha1sum "$s" | cut -d' ' -f1)"
  done
  seeded=$((seeded + ${#seeds[@]}))
done
echo "== seeded ${#FUZZERS[@]} corpora with ${seeded} files"

# ---- fuzz ----------------------------------------------------------------------------------
# The harnesses make their per-process temp dirs under TMPDIR: one directory per invocation of
# this script (two fuzz runs on the same build must not wipe each other's files), removed at the
# end with what a crashed process left behind.
TMPDIR="$(mktemp -d "$OUT/tmp.XXXXXX")"
export TMPDIR
trap 'rm -rf "$TMPDIR"' EXIT
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$ROOT/tests/fuzz/lsan.supp}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# One harness: runs it for SECONDS_PER_FUZZER, prints its lines and writes its summary line to
# $OUT/$f.summary; returns 1 on a finding.
fuzz_one() {
  local f="$1" corpus="$OUT/corpus_${1#fuzz_}" dict=() rc done_line execs
  case "${f#fuzz_}" in scenario | vehicle) dict=(-dict="$ROOT/tests/fuzz/yaml.dict") ;; esac
  [ -f "$ROOT/tests/fuzz/${f#fuzz_}.dict" ] && dict=(-dict="$ROOT/tests/fuzz/${f#fuzz_}.dict")
  # Mesh inputs beyond 16 KiB only make iterations slower (the seeds are below it).
  case "${f#fuzz_}" in mesh) dict+=(-max_len=16384) ;; esac
  local artifacts="$OUT/artifacts/$f" log="$OUT/$f.log"
  mkdir -p "$artifacts"
  echo "== $f: ${SECONDS_PER_FUZZER} s, corpus $(find "$corpus" -type f | wc -l) files, log ${log#"$ROOT"/}"
  set +e
  # shellcheck disable=SC2086
  (cd "$OUT" && "$BIN/$f" -max_total_time="$SECONDS_PER_FUZZER" -timeout=10 -rss_limit_mb=4096 \
    "${dict[@]}" -artifact_prefix="$artifacts/" -print_final_stats=1 \
    ${FUZZ_ARGS:-} "$corpus") >"$log" 2>&1
  rc=$?
  set -e
  done_line="$(grep -E '^Done [0-9]+ runs' "$log" | tail -1 || true)"
  execs="$(grep -E '^stat::number_of_executed_units' "$log" | tail -1 | awk '{print $2}' || true)"
  if [ "$rc" -eq 0 ]; then
    echo "   $f: ${done_line:-<no Done line>} (corpus now $(find "$corpus" -type f | wc -l) files)"
    echo "$f: ok, ${execs:-?} executions in ${SECONDS_PER_FUZZER} s" >"$TMPDIR/$f.summary"
    return 0
  fi
  echo "   $f: FINDING (libFuzzer exit $rc) after ${execs:-?} executions; see ${log#"$ROOT"/}"
  grep -E '==[0-9]+==ERROR|==FINDING==|runtime error|ALARM|out-of-memory|deadly signal|Test unit written' "$log" |
    head -10 | sed 's/^/     /' || true
  echo "$f: FINDING (exit $rc), ${execs:-?} executions" >"$TMPDIR/$f.summary"
  return 1
}

# FUZZ_JOBS harnesses at a time (default: the number of CPUs); each is one process.
status=0
running=0
for f in "${FUZZERS[@]}"; do
  rm -f "$TMPDIR/$f.summary"
  if [ "$running" -ge "${FUZZ_JOBS:-$(nproc)}" ]; then
    wait -n || status=1
    running=$((running - 1))
  fi
  fuzz_one "$f" &
  running=$((running + 1))
done
while [ "$running" -gt 0 ]; do
  wait -n || status=1
  running=$((running - 1))
done
summary=()
for f in "${FUZZERS[@]}"; do summary+=("$(cat "$TMPDIR/$f.summary" 2>/dev/null || echo "$f: no result")"); done

echo "== summary (${SECONDS_PER_FUZZER} s per fuzzer)"
printf '   %s\n' "${summary[@]}"
exit "$status"
