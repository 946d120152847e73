#!/usr/bin/env bash
# Reproduces the paper's section 5 claims: runs the sweeps below over the evaluation seeds
# (101-110: no default was ever chosen on them; docs/evaluation.md), aggregates the mean over seeds
# with a 95% bootstrap interval into runs/reproduce/summary.md, then runs the tests labelled
# "slow". Usage: scripts/reproduce.sh [BUILD_DIR] (default build/release); GRASPCUE_SEEDS="1 2 3"
# overrides the seeds (tuning seeds are 1-5).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
bin=$build/app/graspcue
out=runs/reproduce
mkdir -p "$out"
read -r -a seeds <<< "${GRASPCUE_SEEDS:-101 102 103 104 105 106 107 108 109 110}"
run() {  # run NAME SEED SETS...
  local name=$1 seed=$2
  shift 2
  local dir=$out/$name-s$seed
  local sets=(--set "seed=$seed")
  for s in "$@"; do sets+=(--set "$s"); done
  if [[ -f $dir/results.json ]]; then return; fi
  if [[ -f $dir/config.toml ]]; then
    "$bin" experiment --out "$dir" --resume --jobs 2 -q "${sets[@]}"
  else
    "$bin" experiment --out "$dir" --jobs 2 -q "${sets[@]}"
  fi
}
box=('scene.objects=["box"]' 'grasp.fingers=2' 'compare.controllers=["vision"]' 'scene.trials_per_object=40')
tri=('scene.objects=["triangle"]' 'grasp.fingers=3' 'compare.controllers=["vision"]' 'scene.trials_per_object=40')
for seed in "${seeds[@]}"; do
  # Fig. 8: prediction error against training-signal variation, per object.
  for noise in 0 2 5 10; do
    run "fig8-box-n$noise" "$seed" "${box[@]}" "learning.training_signal_noise_deg=$noise"
  done
  for noise in 0 5; do
    run "fig8-triangle-n$noise" "$seed" "${tri[@]}" "learning.training_signal_noise_deg=$noise"
  done
  # Outliers.
  run "outliers-box-o20" "$seed" "${box[@]}" "learning.outlier_fraction=0.2"
  # Fig. 9 and the finger choice: the built-in default experiment.
  run "default" "$seed"
done
python3 scripts/aggregate.py "$out" > "$out/summary.md"
cat "$out/summary.md"
if [[ "${GRASPCUE_REPRODUCE_RUNS_ONLY:-0}" != "1" ]]; then
  ctest --test-dir "$build" -L slow --output-on-failure
fi
