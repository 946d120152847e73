#!/usr/bin/env bash
#SBATCH --job-name=graspcue-merge
#SBATCH --cpus-per-task=1
# Merges the N shard folders of an array run into OUTROOT/merged (docs/cluster.md). Submitted by
# submit.sh with --dependency=afterok:ARRAY_JOB so it starts only after every task succeeded:
#
#   sbatch --dependency=afterok:JOB --kill-on-invalid-dep=yes scripts/slurm/merge.sbatch OUTROOT N
#
# `graspcue merge` refuses missing, duplicate or mismatched parts (exit 2), so a bad set of parts
# cannot produce a merged result.
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: sbatch --dependency=afterok:JOB $0 OUTROOT N" >&2
  exit 2
fi
outroot=$1 shards=$2
bin=${GRASPCUE_BIN:-graspcue}
parts=()
for ((i = 1; i <= shards; ++i)); do parts+=("$outroot/parts/$i"); done
echo "merge.sbatch: $bin merge --out $outroot/merged ${parts[*]}" >&2
exec "$bin" merge --out "$outroot/merged" "${parts[@]}"
