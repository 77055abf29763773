#!/bin/sh
# The main job on the embedded default: the default 23,000-node shell mesh, written for
# ParaView (.vtp) plus a JSON summary. Usage: demo.sh BUILD_DIR OUT_DIR
set -eu
B=${1:-build}
OUT=${2:-$B/demo}
mkdir -p "$OUT"
"$B/bin/sf-mesh" --out "$OUT/shell.vtp" | tee "$OUT/summary.json"
echo "demo: wrote $OUT/shell.vtp (open it in ParaView) and $OUT/summary.json" >&2
