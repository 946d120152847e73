#!/usr/bin/env bash
# Regenerates the key table of docs/configuration.md from the binary (`graspcue config keys`).
# tests/app/test_config.cpp fails when the table and the code disagree.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/app/graspcue}
doc=docs/configuration.md
table=$("$bin" config keys)
python3 - "$doc" "$table" <<'PY'
import sys
doc, table = sys.argv[1], sys.argv[2]
text = open(doc).read()
b, e = "<!-- keys:begin -->\n", "<!-- keys:end -->"
i, j = text.index(b) + len(b), text.index(e)
open(doc, "w").write(text[:i] + table.rstrip("\n") + "\n" + text[j:])
PY
echo "updated $doc"
