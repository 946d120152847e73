#!/usr/bin/env bash
# Submits a sharded graspcue experiment to Slurm: a job array of N shards and a merge job that
# runs only after all of them succeeded (docs/cluster.md).
#
#   scripts/slurm/submit.sh CONFIG OUTROOT N [--set KEY=VALUE]...
#
# CONFIG is a TOML file, or "-" for the built-in default experiment. Writes OUTROOT/parts/1..N
# (one run folder per shard), OUTROOT/merged (the result, identical to an unsharded run) and
# OUTROOT/logs/. Prints "ARRAY_JOB_ID MERGE_JOB_ID" on stdout.
# The binary is $GRASPCUE_BIN (default: graspcue on PATH) and must be visible at the same path on
# every node, as must OUTROOT (a shared filesystem). Other sbatch options come from sbatch's own
# environment variables, e.g. SBATCH_PARTITION, SBATCH_TIMELIMIT, SBATCH_ACCOUNT; the CPUs per
# shard from GRASPCUE_CPUS_PER_SHARD (default 1).
set -euo pipefail

if [[ $# -lt 3 ]]; then
  echo "usage: $0 CONFIG OUTROOT N [--set KEY=VALUE]..." >&2
  exit 2
fi
config=$1 outroot=$2 shards=$3
shift 3
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if ! [[ $shards =~ ^[1-9][0-9]*$ ]]; then
  echo "submit.sh: N must be a positive integer, got '$shards'" >&2
  exit 2
fi
if [[ $config != "-" ]]; then
  [[ -f $config ]] || { echo "submit.sh: CONFIG $config does not exist" >&2; exit 2; }
  config=$(realpath "$config")
fi
mkdir -p "$outroot/logs"
outroot=$(realpath "$outroot")
cpus=${GRASPCUE_CPUS_PER_SHARD:-1}

# Fail fast on a bad configuration, here, rather than in N array tasks.
bin=${GRASPCUE_BIN:-graspcue}
check=(config show)
[[ $config != "-" ]] && check+=("$config")
if ! "$bin" "${check[@]}" "$@" >/dev/null; then
  echo "submit.sh: the configuration is refused (see above); nothing submitted" >&2
  exit 2
fi

array_job=$(sbatch --parsable --array="1-$shards" --cpus-per-task="$cpus" \
  --output="$outroot/logs/shard-%a.out" \
  "$here/shard.sbatch" "$config" "$outroot" "$shards" "$@")
array_job=${array_job%%;*}
merge_job=$(sbatch --parsable --dependency="afterok:$array_job" --kill-on-invalid-dep=yes \
  --output="$outroot/logs/merge.out" \
  "$here/merge.sbatch" "$outroot" "$shards")
merge_job=${merge_job%%;*}
echo "submit.sh: array job $array_job ($shards shards), merge job $merge_job -> $outroot/merged" >&2
echo "$array_job $merge_job"
