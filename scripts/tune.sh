#!/usr/bin/env bash
# Re-chooses or confirms the defaults that were chosen by measuring, on the tuning seeds only
# (1-5; docs/evaluation.md, "Tuning seeds and evaluation seeds"): for each key, a few values
# around the default on the same runs, aggregated per object with scripts/aggregate.py into
# runs/tune/summary.md. The evaluation seeds (101-110) are never used here.
# Usage: scripts/tune.sh [BUILD_DIR] (default build/release); GRASPCUE_TUNE_SEEDS="1 2" overrides.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
bin=$build/app/graspcue
out=runs/tune
mkdir -p "$out"
read -r -a seeds <<< "${GRASPCUE_TUNE_SEEDS:-1 2 3 4 5}"
for seed in "${seeds[@]}"; do
  if (( seed > 100 )); then
    echo "tune.sh: seed $seed is an evaluation seed (101-110); tuning uses seeds 1-5" >&2
    exit 2
  fi
done
# shellcheck source=scripts/lib/runs.sh
source scripts/lib/runs.sh
# Nothing tuned here reads a grasp's stability, so the grasps end at the last probe
# (grasp.hold_test = false: every other result is the same; docs/physics.md).
box=('scene.objects=["box"]' 'grasp.fingers=2' 'compare.controllers=["vision"]'
     'scene.trials_per_object=40' 'learning.training_signal_noise_deg=2' 'grasp.hold_test=false')
for seed in "${seeds[@]}"; do
  # The finger choice: box, prism and cylinder, the learner picks the count (vision only).
  for k in 0 2 5 10 20 40; do
    run "fingers-k$k" "$seed" 'compare.controllers=["vision"]' 'grasp.hold_test=false' \
      "learning.finger_neighbours=$k"
  done
  for kappa in 5 15 30; do run "kappa-$kappa" "$seed" "${box[@]}" "learning.kappa_min=$kappa"; done
  for floor in 4 8 16; do run "floor-$floor" "$seed" "${box[@]}" "vision.salient_floor=$floor"; done
  for window in 0 35 70 140; do
    run "window-$window" "$seed" "${box[@]}" "learning.sample_window_px=$window"
  done
  seed_done "$seed"
done
python3 scripts/aggregate.py "$out" > "$out/summary.md"
cat "$out/summary.md"
