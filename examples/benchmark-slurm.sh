#!/usr/bin/env bash
# A Slurm job array running `iaco-qdwa experiment benchmark` as one shard per
# array task; a dependent job merges them (docs/worlds.md, "Sharding").
#
#   jid=$(sbatch --parsable --array=1-8 examples/benchmark-slurm.sh out/v1 --suite v1)
#   sbatch --dependency=afterok:"$jid" examples/benchmark-slurm.sh --merge 8 out/v1
#
# Task K of an array of N (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT)
# writes OUT/shard-K-of-N; `--merge N OUT` writes OUT/merged. OUT must be on
# a file system every node sees. Set IACO_QDWA to the binary (default:
# iaco-qdwa on the PATH).
#SBATCH --job-name=iaco-qdwa-benchmark
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=iaco-qdwa-benchmark-%A-%a.log
set -euo pipefail
bin=${IACO_QDWA:-iaco-qdwa}
if [ "${1:-}" = "--merge" ]; then
  n=$2
  out=$3
  shards=()
  for k in $(seq 1 "$n"); do
    shards+=("$out/shard-$k-of-$n")
  done
  exec "$bin" experiment merge "${shards[@]}" --out "$out/merged"
fi
if [ $# -lt 1 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "usage: sbatch --array=1-N $0 OUT [BENCHMARK OPTIONS...] (or $0 --merge N OUT)" >&2
  exit 2
fi
out=$1
shift
k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
mkdir -p "$out"
exec "$bin" experiment benchmark --shard "$k/$n" --out "$out/shard-$k-of-$n" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" "$@"
