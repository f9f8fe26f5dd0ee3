#!/usr/bin/env bash
# Runs `iaco-qdwa experiment benchmark` as N shards with GNU parallel, then
# merges them: the merged results.json equals one unsharded run's (its *_ms
# timings aside). docs/worlds.md, "Sharding".
#
#   examples/benchmark-parallel.sh N OUT [BENCHMARK OPTIONS...]
#   examples/benchmark-parallel.sh 4 out/v1 --suite v1 --jobs 1
#
# Each shard writes OUT/shard-K-of-N; the merge writes OUT/merged. Set
# IACO_QDWA to the binary (default: iaco-qdwa on the PATH). Give
# --sshloginfile to GNU parallel through PARALLEL="--sshloginfile FILE" to
# spread the shards over machines that share OUT.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 N OUT [BENCHMARK OPTIONS...]" >&2
  exit 2
fi
n=$1
out=$2
shift 2
bin=${IACO_QDWA:-iaco-qdwa}
mkdir -p "$out"
seq 1 "$n" | parallel --halt now,fail=1 --line-buffer \
  "$bin" experiment benchmark --shard {}/"$n" --out "$out"/shard-{}-of-"$n" "$@"
shards=()
for k in $(seq 1 "$n"); do
  shards+=("$out/shard-$k-of-$n")
done
"$bin" experiment merge "${shards[@]}" --out "$out/merged"
