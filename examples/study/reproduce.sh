#!/bin/sh
# The reproduction study of docs/reproduction.md. `make reproduce` runs it at reduced size
# (N <= 10000, 4 realizations: 30 minutes on two cores); --full runs the
# sizes of the report (N = 3000 option study, N = 23000 and the 5000..50000 finite-size
# series: many hours; resumable, so it can be stopped and restarted at any time).
# Usage: sh examples/study/reproduce.sh [BUILD_DIR] [--full]
set -eu
B=${1:-build}
[ $# -gt 0 ] && shift
size=--reduced
fig_nodes=10000
if [ "${1:-}" = "--full" ]; then size=; fig_nodes=23000; fi
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
cd "$repo"
lib="$B/lib/libshellfrag.so.0.1"
[ -f "$lib" ] && [ -x "$B/bin/sf-sweep" ] || { echo "reproduce: build $B first (make B=$B)" >&2; exit 1; }
export SHELLFRAG_LIBRARY="$(cd "$(dirname "$lib")" && pwd)/$(basename "$lib")"
export PYTHONPATH="$repo/bindings/python${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg
py=/usr/bin/python3
data="$B/study${size:+-reduced}"
t0=$(date +%s)
$py "$here/breakup_study.py" --data "$data"
$py "$here/study.py" run --stage all $size --data "$data" --bin "$B/bin"
$py "$here/study.py" figures --nodes "$fig_nodes" --data "$data" --out "$data/figures"
echo "reproduce: tables in $data/study.md and $data/breakup.md, figures in $data/figures ($(( $(date +%s) - t0 )) s)"
