#!/usr/bin/env bash
# Regenerates the schema block of docs/config.md from `caerl print-config` (a test checks that
# the two agree). usage: scripts/gen_config_docs.sh [path/to/caerl]
set -euo pipefail
cd "$(dirname "$0")/.."
caerl=${1:-build/release/src/caerl}
/usr/bin/python3 - "$caerl" <<'PY'
import subprocess, sys, re
out = subprocess.run([sys.argv[1], "print-config"], check=True, capture_output=True, text=True).stdout
doc = open("docs/config.md").read()
start = doc.index("```yaml\n") + len("```yaml\n")
end = doc.index("```", start)
open("docs/config.md", "w").write(doc[:start] + out + doc[end:])
PY
