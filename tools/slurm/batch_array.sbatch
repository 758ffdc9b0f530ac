#!/bin/bash
#SBATCH --job-name=morpheus-shard
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
# One shard of a morpheus-sim batch, as one task of a Slurm job array. Submit it with
# tools/slurm/submit_batch.sh (which also queues the merge), or by hand:
#
#   sbatch --array=0-$((N-1)) tools/slurm/batch_array.sbatch OUT PATH... [batch options]
#
# Task K of N runs `morpheus-sim batch PATH... --shard K/N --out OUT/shard-K --jobs C` with C the
# CPUs Slurm gave the task (--cpus-per-task). The binary is $MORPHEUS_SIM (default: morpheus-sim
# on PATH); every node needs the same binary, the scenario files at the same paths and OUT on a
# shared file system. Exit status: 0 when the shard wrote its summary (OUT/shard-K/batch.csv),
# whether or not its runs met their expectations (batch's exit code, 0, 1 or 3, is kept in
# OUT/shard-K/exit_code for the merge step); otherwise batch's own code (2: bad input), so that a
# merge queued with --dependency=afterok does not run on a broken batch.
set -uo pipefail

if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-M batch_array.sbatch OUT PATH... [batch options]" >&2
  exit 2
fi
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "batch_array.sbatch: not a job array task (submit it with sbatch --array=0-M)" >&2
  exit 2
fi
out=$1
shift
sim=${MORPHEUS_SIM:-morpheus-sim}
k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
shard_dir=$out/shard-$k
jobs=${SLURM_CPUS_PER_TASK:-1}

"$sim" batch "$@" --shard "$k/$n" --jobs "$jobs" --out "$shard_dir" --quiet
code=$?
if [ -f "$shard_dir/batch.csv" ]; then
  echo "$code" >"$shard_dir/exit_code"
  echo "shard $k/$n on $(hostname -s): batch exit $code, summary $shard_dir/batch.csv"
  exit 0
fi
echo "shard $k/$n on $(hostname -s): batch exit $code and no summary in $shard_dir" >&2
[ "$code" -ne 0 ] || code=2
exit "$code"
