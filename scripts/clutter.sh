#!/usr/bin/env bash
# Grasping in clutter (docs/reproduction.md, "Scenes with several objects"): the default objects
# (box, triangle, cylinder) in scenes of 1, 2 and 3 objects over the evaluation seeds (101-110;
# docs/evaluation.md), with the same number of grasps of every object per fold in each (24, 12
# and 8 scenes per object and fold: 72 grasps per fold and controller), and every controller
# (hold test on). Aggregates into runs/clutter/summary.md: per object first, the mean over seeds
# with a 95% bootstrap interval. Usage: scripts/clutter.sh [BUILD_DIR] (default build/release);
# GRASPCUE_SEEDS="1 2 3" overrides the seeds; GRASPCUE_CLUTTER_SETS="KEY=VALUE ..." adds --set
# values to every run and GRASPCUE_CLUTTER_OUT names the folder (default runs/clutter), e.g.
# GRASPCUE_CLUTTER_SETS="grasp.wrist_moves=2" GRASPCUE_CLUTTER_OUT=runs/clutter-wrist for the
# wrist (docs/physics.md, "The wrist").
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
bin=$build/app/graspcue
out=${GRASPCUE_CLUTTER_OUT:-runs/clutter}
mkdir -p "$out"
read -r -a seeds <<< "${GRASPCUE_SEEDS:-101 102 103 104 105 106 107 108 109 110}"
read -r -a extra <<< "${GRASPCUE_CLUTTER_SETS:-}"
# shellcheck source=scripts/lib/runs.sh
source scripts/lib/runs.sh
declare -A scenes_per_object=([1]=24 [2]=12 [3]=8)
for seed in "${seeds[@]}"; do
  for n in 1 2 3; do
    run "clutter-n$n" "$seed" "scene.objects_per_scene=$n" \
      "scene.trials_per_object=${scenes_per_object[$n]}" ${extra[@]+"${extra[@]}"}
  done
  seed_done "$seed"
done
python3 scripts/aggregate.py --clutter "$out" > "$out/summary.md"
cat "$out/summary.md"
