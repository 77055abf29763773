#!/bin/sh
# The main job on the embedded default: an impact on the default 23,000-node shell of the
# paper (min-distance mesh, uniform cross-section springs with dashpots, v0 = 0.05), run
# until relaxed, with ParaView output (the mesh, snapshots every 2000 steps in sim.pvd, the
# final state coloured by fragment) and a JSON summary. Usage: demo.sh BUILD_DIR OUT_DIR
set -eu
B=${1:-build}
OUT=${2:-$B/demo}
mkdir -p "$OUT"
"$B/bin/sf-mesh" --out "$OUT/shell.vtp" > "$OUT/mesh.json"
"$B/bin/sf-impact" --nodes 23000 --seed 1 --v0 0.05 --out "$OUT" --vtp-every 2000 | tee "$OUT/summary.json"
echo "demo: open $OUT/sim.pvd or $OUT/final.vtp in ParaView; fragments in $OUT/fragments.csv," >&2
echo "      summaries in $OUT/summary.json (impact) and $OUT/mesh.json (mesh)" >&2
