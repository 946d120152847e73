#!/usr/bin/env bash
#SBATCH --job-name=graspcue-shard
#SBATCH --cpus-per-task=1
#SBATCH --requeue
#SBATCH --open-mode=append
# One shard of a graspcue experiment, as a task of a Slurm job array (docs/cluster.md):
#
#   sbatch --array=1-N scripts/slurm/shard.sbatch CONFIG OUTROOT N [--set KEY=VALUE]...
#
# Task I (SLURM_ARRAY_TASK_ID, 1-based) runs `graspcue experiment CONFIG --shard I/N` into
# OUTROOT/parts/I. CONFIG "-" means the built-in default experiment. A requeued or resubmitted task
# continues what it had committed (--resume); shards are independent, so tasks may run in any
# order on any nodes. The binary is $GRASPCUE_BIN (default: graspcue on PATH); it uses
# SLURM_CPUS_PER_TASK threads (--jobs).
set -euo pipefail

if [[ $# -lt 3 ]]; then
  echo "usage: sbatch --array=1-N $0 CONFIG OUTROOT N [--set KEY=VALUE]..." >&2
  exit 2
fi
config=$1 outroot=$2 shards=$3
shift 3
index=${SLURM_ARRAY_TASK_ID:?not running as a task of a job array (sbatch --array=1-N)}
if ! [[ $shards =~ ^[1-9][0-9]*$ ]] || ((index < 1 || index > shards)); then
  echo "shard.sbatch: array task $index does not fit N=$shards (submit with --array=1-$shards)" >&2
  exit 2
fi
bin=${GRASPCUE_BIN:-graspcue}
part=$outroot/parts/$index
mkdir -p "$outroot/parts"

args=(experiment)
[[ $config != "-" ]] && args+=("$config")
args+=("$@" --out "$part" --shard "$index/$shards" --jobs "${SLURM_CPUS_PER_TASK:-1}")
# A folder that already holds this shard's configuration is continued, not refused.
[[ -f $part/config.toml ]] && args+=(--resume)
echo "shard.sbatch: task $index/$shards on $(hostname -s): $bin ${args[*]}" >&2
exec "$bin" "${args[@]}"
