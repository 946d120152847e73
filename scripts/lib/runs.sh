# Shared by scripts/reproduce.sh and scripts/tune.sh (source it; set `bin` and `out` first).
# run NAME SEED SETS...: runs one experiment into $out/NAME-sSEED with seed=SEED and the --set
# values SETS, unless its results.json exists; resumes a run that was interrupted; GRASPCUE_JOBS
# jobs (default 2: the results do not depend on it). The runs of a
# seed share its path-traced images through $out/.render-cache/sSEED (a run's results do not
# depend on it: docs/rendering.md, "The render cache"); seed_done SEED removes that folder.
run() {
  local name=$1 seed=$2
  shift 2
  local dir=$out/$name-s$seed
  local sets=(--set "seed=$seed")
  for s in "$@"; do sets+=(--set "$s"); done
  if [[ -f $dir/results.json ]]; then return; fi
  local args=(experiment --out "$dir" --jobs "${GRASPCUE_JOBS:-2}" -q --render-cache "$out/.render-cache/s$seed")
  if [[ -f $dir/config.toml ]]; then args+=(--resume); fi
  "$bin" "${args[@]}" "${sets[@]}"
}
seed_done() {
  rm -rf "$out/.render-cache/s$1"
}
