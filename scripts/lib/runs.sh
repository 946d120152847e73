# Shared by scripts/reproduce.sh and scripts/tune.sh (source it; set `bin` and `out` first).
# run NAME SEED SETS...: runs one experiment into $out/NAME-sSEED with seed=SEED and the --set
# values SETS, unless its results.json exists; resumes a run that was interrupted.
run() {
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
