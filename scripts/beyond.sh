#!/usr/bin/env bash
# Beyond the paper (docs/reproduction.md): the objects whose centroid is not where a hand holds
# them (l_block, t_block, hammer; docs/objects.md), native controllers against vision-guided
# grasps that start from the recommended orientation only or from the whole recommended
# configuration (learning.recommend; docs/learning.md, "The configuration"), over the evaluation
# seeds (101-110; docs/evaluation.md), and the paper's three objects (box, triangle, cylinder) in
# both modes to show nothing got worse. Aggregates into runs/beyond/summary.md: per object and
# controller first, the mean over seeds with a 95% bootstrap interval.
# Usage: scripts/beyond.sh [BUILD_DIR] (default build/release); GRASPCUE_SEEDS="1 2" overrides
# the seeds (tuning seeds are 1-5), GRASPCUE_BEYOND_SETS="KEY=VALUE ..." adds --set values to
# every run (e.g. grasp.lift_tests=3), GRASPCUE_BEYOND_OUT names the folder (default runs/beyond),
# GRASPCUE_BEYOND_MODES="orientation configuration" chooses the runs, GRASPCUE_BEYOND_MESHES=0
# leaves the meshes out, GRASPCUE_BEYOND_PAPER=0 the paper's objects, and GRASPCUE_JOBS sets the
# jobs per run (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
bin=$build/app/graspcue
out=${GRASPCUE_BEYOND_OUT:-runs/beyond}
mkdir -p "$out"
read -r -a seeds <<< "${GRASPCUE_SEEDS:-101 102 103 104 105 106 107 108 109 110}"
read -r -a extra <<< "${GRASPCUE_BEYOND_SETS:-}"
read -r -a modes <<< "${GRASPCUE_BEYOND_MODES:-orientation configuration}"
# shellcheck source=scripts/lib/runs.sh
source scripts/lib/runs.sh
# Three groups, each learned on its own: the built-in objects beyond the paper, the two meshes of
# assets/meshes (docs/objects.md, "Meshes for the experiments"), named by their paths from the
# project root, and the paper's objects (the default experiment's).
objects='scene.objects=["l_block","t_block","hammer"]'
meshes='scene.objects=["assets/meshes/banana.obj","assets/meshes/tapered_bar.obj"]'
paper='scene.objects=["box","triangle","cylinder"]'
for seed in "${seeds[@]}"; do
  for mode in "${modes[@]}"; do
    run "beyond-$mode" "$seed" "$objects" "learning.recommend=\"$mode\"" ${extra[@]+"${extra[@]}"}
    if [[ "${GRASPCUE_BEYOND_MESHES:-1}" == "1" ]]; then
      run "beyond-meshes-$mode" "$seed" "$meshes" "learning.recommend=\"$mode\"" \
        ${extra[@]+"${extra[@]}"}
    fi
    if [[ "${GRASPCUE_BEYOND_PAPER:-1}" == "1" ]]; then
      run "beyond-paper-$mode" "$seed" "$paper" "learning.recommend=\"$mode\"" \
        ${extra[@]+"${extra[@]}"}
    fi
  done
  seed_done "$seed"
done
python3 scripts/aggregate.py --beyond "$out" > "$out/summary.md"
cat "$out/summary.md"
