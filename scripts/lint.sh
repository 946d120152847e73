#!/usr/bin/env bash
# Lint: the module include arrows of docs/dependencies.txt, no citation of the design notes kept
# outside the repository, clang-format (Google-based .clang-format) on every C++ file of ours, and
# clang-tidy (.clang-tidy's small check set) on the translation units of every module using the
# release build's compile_commands.json. Fails on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "lint: module include arrows"
python3 scripts/check_includes.py
echo "lint: citations of files outside the repository"
python3 scripts/check_citations.py
mapfile -t files < <(git ls-files -co --exclude-standard -- '*.cpp' '*.h' | grep -v '^build')
echo "lint: clang-format on ${#files[@]} files"
clang-format --dry-run --Werror "${files[@]}"
db=build/release/compile_commands.json
if [[ ! -f $db ]]; then
  echo "lint: $db missing (run cmake --preset release first)" >&2
  exit 1
fi
# Every module's translation units (tests, benchmarks and fuzz targets are not linted by
# clang-tidy). On a 2-core machine this takes several minutes.
mapfile -t tidy < <(printf '%s\n' "${files[@]}" |
                    grep -E '^(core|mesh|physics|render|vision|learning|app)/.*\.cpp$')
echo "lint: clang-tidy on ${#tidy[@]} files"
status=0
out=$(clang-tidy -p build/release --quiet "${tidy[@]}" 2>&1) || status=$?
printf '%s\n' "$out" | grep -v "warnings generated" || true
if [[ $status -ne 0 ]]; then
  echo "lint: clang-tidy found problems" >&2
  exit 1
fi
echo "lint: clean"
