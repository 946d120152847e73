#!/bin/sh
# Regenerates the example renders in docs/images/ (docs/rendering.md).
#   docs/images/render_examples.sh [path/to/graspcue]
set -eu
BIN=${1:-build/release/app/graspcue}
DIR=$(dirname "$0")
for spec in "box 0.01,-0.005,25" "triangle -0.01,0.01,20" "cylinder 0.015,0.0,0"; do
  set -- $spec
  "$BIN" render --object "$1" --pose "$2" --seed 1 --noise 0 --out "$DIR/render_$1_clean.png" --json
  "$BIN" render --object "$1" --pose "$2" --seed 1 --noise 8 --out "$DIR/render_$1_noise8.png" \
    --depth "$DIR/render_$1_depth.png" --mask "$DIR/render_$1_mask.png" --json
done
