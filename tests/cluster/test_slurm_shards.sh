#!/bin/bash
# Issue 13, must show 2 (Slurm): a private single-node Slurm cluster (tools/slurm/private_cluster.sh:
# munged, slurmctld, slurmd on free loopback ports, state in a temporary directory) runs the batch
# as a 3-task job array with a dependent merge job (tools/slurm/submit_batch.sh); the merged summary
# equals one unsharded batch. Every daemon is stopped by its pid file on exit, pass or fail.
. "$(dirname "$0")/common.sh"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/morpheus_slurm.XXXXXX")
chmod 755 "$WORK" # munged runs as user munge and must reach WORK/cluster/munge
if ! runuser -u munge -- test -x "$WORK"; then # a TMPDIR under a private (0700) directory
  rmdir "$WORK"
  WORK=$(mktemp -d /tmp/morpheus_slurm.XXXXXX)
  chmod 755 "$WORK"
fi
CLUSTER=$WORK/cluster
stop_cluster() {
  "$SRC/tools/slurm/private_cluster.sh" stop "$CLUSTER" || true
  local f
  for f in "$CLUSTER"/run/*.pid "$CLUSTER"/munge/munged.pid; do
    [ -s "$f" ] && echo "FAIL: a daemon survived: $f ($(cat "$f"))" >&2
  done
  rm -rf "$WORK"
}
trap stop_cluster EXIT

"$SRC/tools/slurm/private_cluster.sh" start "$CLUSTER" || fail "the private Slurm cluster did not start"
. "$CLUSTER/env.sh"
reference_batch "$WORK/ref"
code=0
"$SRC/tools/slurm/submit_batch.sh" --shards "$SHARDS" --out "$WORK/slurm" --sim "$SIM" --wait 90 \
  -- "${BATCH_ARGS[@]}" || code=$?
if [ "$code" -ne 1 ]; then
  "$SRC/tools/slurm/private_cluster.sh" logs "$CLUSTER"
  fail "the Slurm job array and merge ended with $code (expected 1: the merge of failing runs; 124: timeout)"
fi
for ((k = 0; k < SHARDS; k++)); do
  [ -f "$WORK/slurm/shard-$k/batch.csv" ] || fail "array task $k wrote no summary"
done
check_merged "$WORK/ref" "$WORK/slurm/merged"
echo "PASS: $SHARDS shards as a Slurm job array merged equal the unsharded batch"
