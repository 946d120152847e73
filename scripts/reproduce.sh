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
# shellcheck source=scripts/lib/runs.sh
source scripts/lib/runs.sh
# No run but "default" reports a grasp's stability, so their grasps end at the last probe
# (grasp.hold_test = false: every other result is the same, at a fraction of the simulation;
# docs/physics.md, "Squeeze, lift, hold").
box=('scene.objects=["box"]' 'grasp.fingers=2' 'compare.controllers=["vision"]' 'scene.trials_per_object=40' 'grasp.hold_test=false')
tri=('scene.objects=["triangle"]' 'grasp.fingers=3' 'compare.controllers=["vision"]' 'scene.trials_per_object=40' 'grasp.hold_test=false')
# The claims of docs/evaluation.md ("The paper's claims"), on smaller runs.
small=('compare.controllers=["vision"]' 'scene.trials_per_object=20' 'grasp.hold_test=false')
claims() {  # claims SEED
  local seed=$1 obj te noise
  # t_e: test error against the error threshold at two training-noise levels, box and prism
  # with 2 fingers.
  for obj in box triangle; do
    for noise in 2 8; do
      for te in 3 5 10 15 30; do
        run "te-$obj-n$noise-t$te" "$seed" "${small[@]}" "scene.objects=[\"$obj\"]" \
          'grasp.fingers=2' "learning.training_signal_noise_deg=$noise" \
          "learning.error_threshold_deg=$te"
      done
    done
  done
  # Outliers in the test set: 20% of the test scenes turned 20-40 degrees after the image.
  run "testout-box-o20" "$seed" "${box[@]}" 'learning.training_signal_noise_deg=2' \
    'crossval.test_outliers=0.2'
  # The learning curve: the first m training scenes, one pass and two.
  for passes in 1 2; do
    for m in 5 10 20; do
      run "curve-box-p$passes-m$m" "$seed" "${small[@]}" 'scene.objects=["box"]' 'grasp.fingers=2' \
        'learning.training_signal_noise_deg=2' "crossval.train_scenes=$m" \
        "crossval.train_passes=$passes"
    done
  done
  # Image noise: test error and centring error against render.noise.
  for noise in 0 4 8 16 32; do
    run "noise-box-r$noise" "$seed" "${small[@]}" 'scene.objects=["box"]' 'grasp.fingers=2' \
      'learning.training_signal_noise_deg=2' "render.noise=$noise"
  done
}
if [[ "${GRASPCUE_REPRODUCE_CLAIMS_ONLY:-0}" == "1" ]]; then
  for seed in "${seeds[@]}"; do
    claims "$seed"
    seed_done "$seed"
  done
  python3 scripts/aggregate.py "$out" > "$out/summary.md"
  exit 0
fi
for seed in "${seeds[@]}"; do
  claims "$seed"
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
  seed_done "$seed"
done
python3 scripts/aggregate.py "$out" > "$out/summary.md"
cat "$out/summary.md"
if [[ "${GRASPCUE_REPRODUCE_RUNS_ONLY:-0}" != "1" ]]; then
  ctest --test-dir "$build" -L slow --output-on-failure
fi
