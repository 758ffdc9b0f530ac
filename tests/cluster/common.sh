# shellcheck shell=bash disable=SC2034 # sourced: SHARDS, PY used by the tests
# Shared by the cluster tests (sourced): the reference batch and the comparison.
#   SIM: the morpheus-sim binary; SRC: the source tree; WORK: this test's temporary directory.
# The batch: the test sweep (10 runs: a kp grid x 5 draws, mixed pass/fail) and the hover scenario,
# 2 s each, so that the shards hold runs of two scenarios and of both statuses.
set -euo pipefail

fail() { echo "FAIL: $*" >&2; exit 1; }

[ $# -eq 2 ] || fail "usage: $0 MORPHEUS_SIM SOURCE_DIR"
SIM=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
SRC=$(cd "$2" && pwd)
[ -x "$SIM" ] || fail "no morpheus-sim binary at $SIM"
PY=/usr/bin/python3
[ -x "$PY" ] || fail "missing /usr/bin/python3 (Debian's python3: tools/setup.sh)"
BATCH_ARGS=("$SRC/tests/cluster/hover_sweep.yaml" "$SRC/scenarios/hover.yaml" --set duration=2)
SHARDS=3

# reference_batch OUT: one unsharded batch; exit 1 (some expectations fail) is the expected result.
reference_batch() {
  local code=0
  "$SIM" batch "${BATCH_ARGS[@]}" --jobs 2 --out "$1" --quiet || code=$?
  [ "$code" -eq 1 ] || fail "unsharded batch exited $code (expected 1: the kp = 6 runs miss final_ep)"
  [ -f "$1/batch.csv" ] || fail "unsharded batch wrote no $1/batch.csv"
}

# check_merged REF MERGED: equal summaries, and the merge holds every run once.
check_merged() {
  "$PY" "$SRC/tools/batch_compare.py" "$1" "$2" || fail "merged shards differ from the unsharded batch"
  local runs
  runs=$(($(wc -l <"$1/batch.csv") - 1))
  [ "$runs" -eq 11 ] || fail "expected 11 runs (10 sweep runs + hover), the summary has $runs"
}
