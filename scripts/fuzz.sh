#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, -fsanitize=fuzzer,address) in a separate build folder and
# runs each from its seed corpus for N seconds; the inputs kept in fuzz/regressions/<target>/ are
# replayed first (a fixed crash must stay fixed).
#
#   scripts/fuzz.sh [-t SECONDS] [-b BUILD_DIR] [-j JOBS] [TARGET...]
#     -t  seconds of fuzzing per target (default 60; 0 = only build and replay the regressions)
#     -b  build folder (default build-fuzz)
#     -j  build parallelism (default 2)
#   TARGET: fuzz_config fuzz_trials_csv fuzz_mu0_json fuzz_fit_mixture_csv fuzz_ks_csv
#           fuzz_mesh_file fuzz_mesh_soup (default: all)
#
# Exit 0 when no target crashed; 1 otherwise (the crashing inputs are in BUILD_DIR/fuzz-out/
# <target>/crash-*, and the log in BUILD_DIR/fuzz-out/<target>.log).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=60
build="$here/build-fuzz"
jobs=2
while getopts "t:b:j:h" opt; do
  case $opt in
    t) seconds=$OPTARG ;;
    b) build=$OPTARG ;;
    j) jobs=$OPTARG ;;
    *) sed -n '2,16p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
all=(fuzz_config fuzz_trials_csv fuzz_mu0_json fuzz_fit_mixture_csv fuzz_ks_csv fuzz_mesh_file
     fuzz_mesh_soup)
targets=("${@:-${all[@]}}")

# GRASPCUE_WERROR=OFF: clang warns about things gcc does not; the gcc build enforces -Werror.
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DGRASPCUE_FUZZ=ON \
  -DGRASPCUE_BUILD_TESTS=OFF -DGRASPCUE_BUILD_BENCH=OFF -DGRASPCUE_WERROR=OFF >/dev/null
cmake --build "$build" --target "${targets[@]}" -j "$jobs"

out="$build/fuzz-out"
mkdir -p "$out"
# Leaks of a parser that throws are real bugs too, but the mesh loader's child process exits with
# _exit() by design: leak checking stays on, only child processes are not checked.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
failed=()
for t in "${targets[@]}"; do
  bin="$build/fuzz/$t"
  seeds="$here/fuzz/corpus/$t"
  regressions="$here/fuzz/regressions/$t"
  work="$out/$t/corpus"
  mkdir -p "$work"
  if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions" 2>/dev/null)" ]; then
    echo "== $t: replaying $(ls "$regressions" | wc -l) regression input(s)"
    if ! "$bin" -runs=0 "$regressions"/* >"$out/$t.regressions.log" 2>&1; then
      echo "!! $t: a regression input crashes again (see $out/$t.regressions.log)"
      failed+=("$t")
      continue
    fi
  fi
  if [ "$seconds" -gt 0 ]; then
    echo "== $t: fuzzing for ${seconds}s"
    # The working corpus (new inputs) is separate from the checked-in seeds; -rss_limit_mb and
    # -timeout turn memory blow-ups and hangs into findings as well.
    # -seed=1: the same binary and corpus explore the same inputs on every run (reproducible CI).
    if ! "$bin" -seed=1 -max_total_time="$seconds" -timeout=25 -rss_limit_mb=2560 -max_len=65536 \
        -artifact_prefix="$out/$t/" -print_final_stats=1 "$work" "$seeds" \
        >"$out/$t.log" 2>&1; then
      echo "!! $t: crashed (see $out/$t.log; inputs: $(ls "$out/$t"/crash-* "$out/$t"/oom-* \
        "$out/$t"/timeout-* 2>/dev/null | tr '\n' ' '))"
      failed+=("$t")
      continue
    fi
    grep -E "stat::number_of_executed_units|cov:" "$out/$t.log" | tail -2 | sed "s/^/   /"
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]}"
  exit 1
fi
echo "fuzz: OK (${targets[*]})"
