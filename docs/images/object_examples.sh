#!/bin/sh
# Regenerates the images of the extruded built-ins in docs/images/ (docs/objects.md): each object
# centred on the camera's axis at yaw 0, noise-free.
#   docs/images/object_examples.sh [path/to/graspcue]
set -eu
BIN=${1:-build/release/app/graspcue}
DIR=$(dirname "$0")
for object in l_block t_block hammer arc; do
  "$BIN" render --object "$object" --pose 0,0,0 --seed 1 --noise 0 --out "$DIR/object_$object.png" --json
done
