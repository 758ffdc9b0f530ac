#!/bin/bash
# Split a morpheus-sim batch across a Slurm cluster: a job array of N shards
# (tools/slurm/batch_array.sbatch, task K runs `batch ... --shard K/N --out OUT/shard-K`) and a
# merge job that starts when every shard succeeded (--dependency=afterok) and joins them with
# `morpheus-sim merge OUT/shard-0 ... OUT/shard-(N-1) --out OUT/merged --junit OUT/merged/junit.xml`.
#
#   tools/slurm/submit_batch.sh --shards N --out OUT [--sim PATH] [--cpus-per-shard C]
#       [--sbatch-opt OPT]... [--wait SECONDS] -- PATH... [batch options, e.g. --set duration=2]
#
# OUT must be on a file system every node sees; PATH... and the binary (--sim, default
# `morpheus-sim` on PATH, made absolute) the same on every node. --sbatch-opt passes options to
# both sbatch calls (--partition=..., --time=..., --account=...). Prints the two job ids. With
# --wait, blocks until the merge job ends (at most SECONDS), prints the merged summary's path and
# exits with the merge's code (0: every expectation held, 1: some failed, see merge); on timeout
# or when a shard failed, prints the queue and exits non-zero.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

die() { echo "submit_batch: $*" >&2; exit 2; }

shards="" out="" sim=morpheus-sim cpus=1 wait_s="" sbatch_opts=()
while [ $# -gt 0 ]; do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --sim) sim=$2; shift 2 ;;
    --cpus-per-shard) cpus=$2; shift 2 ;;
    --sbatch-opt) sbatch_opts+=("$2"); shift 2 ;;
    --wait) wait_s=$2; shift 2 ;;
    --) shift; break ;;
    *) die "unknown option '$1' (see the header of $0)" ;;
  esac
done
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "--shards N: a positive integer is required"
[ -n "$out" ] || die "--out DIR is required"
[ $# -ge 1 ] || die "no scenario paths after --"
[ -z "$wait_s" ] || [[ $wait_s =~ ^[0-9]+$ ]] || die "--wait SECONDS: an integer"
command -v sbatch >/dev/null || die "sbatch not found (is this a Slurm login node? SLURM_CONF?)"
sim_path=$(command -v "$sim") || die "morpheus-sim binary '$sim' not found"
case $sim_path in /*) ;; *) sim_path=$(cd "$(dirname "$sim_path")" && pwd)/$(basename "$sim_path") ;; esac
mkdir -p "$out"
out=$(cd "$out" && pwd)

array_id=$(MORPHEUS_SIM=$sim_path sbatch --parsable "${sbatch_opts[@]}" --array="0-$((shards - 1))" \
  --cpus-per-task="$cpus" --chdir="$PWD" --output="$out/slurm-%A_%a.out" \
  "$here/batch_array.sbatch" "$out" "$@")
array_id=${array_id%%;*}

shard_dirs=()
for ((k = 0; k < shards; k++)); do shard_dirs+=("$out/shard-$k"); done
merge_cmd=$(printf '%q ' "$sim_path" merge "${shard_dirs[@]}" --out "$out/merged" --junit "$out/merged/junit.xml")
merge_id=$(sbatch --parsable "${sbatch_opts[@]}" --job-name=morpheus-merge --ntasks=1 \
  --dependency="afterok:$array_id" --kill-on-invalid-dep=yes --chdir="$PWD" \
  --output="$out/slurm-merge-%j.out" --wrap="$merge_cmd")
merge_id=${merge_id%%;*}
echo "submit_batch: array job $array_id ($shards shards), merge job $merge_id -> $out/merged"
[ -n "$wait_s" ] || exit 0

# job_state ID: the job's state and exit code ("COMPLETED 0:0"), empty once Slurm forgot it.
job_state() {
  scontrol show job -o "$1" 2>/dev/null |
    sed -n 's/.*JobState=\([A-Z_]*\) .* ExitCode=\([0-9]*:[0-9]*\).*/\1 \2/p'
}
deadline=$((SECONDS + wait_s))
while :; do
  read -r state code <<<"$(job_state "$merge_id") "
  case $state in
    COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | DEADLINE | BOOT_FAIL) break ;;
  esac
  if [ $SECONDS -ge $deadline ]; then
    echo "submit_batch: timed out after $wait_s s: merge job $merge_id is '${state:-unknown}'" >&2
    squeue >&2 || true
    exit 124
  fi
  sleep 0.5
done
if [ "$state" != COMPLETED ] && [ "${code%%:*}" = 0 ]; then
  echo "submit_batch: merge job $merge_id ended $state (a shard failed? see $out/slurm-*.out)" >&2
  for f in "$out"/slurm-*.out; do [ -f "$f" ] && { echo "== $f" >&2; tail -n 20 "$f" >&2; }; done
  exit 3
fi
echo "submit_batch: merge job $merge_id $state exit ${code%%:*}; summary $out/merged/batch.csv"
exit "${code%%:*}"
