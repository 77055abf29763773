#!/bin/sh
# Regenerate the gallery (docs/figures/*.png) from the library in build dir $1 (default
# build): the break-up model (Fig. 3/5), the impact and pressure sweeps (data for Fig. 7
# and 8: resumable result files in $B/figures/sweep), the crack patterns (Fig. 6B).
# Small defaults: a few minutes on two cores. Extra arguments (e.g. --paper) go to every
# script. Usage: sh examples/python/make_figures.sh [BUILD_DIR] [ARGS...]
set -eu
B=${1:-build}
[ $# -gt 0 ] && shift
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
lib="$repo/$B/lib/libshellfrag.so.0.1"
case "$B" in /*) lib="$B/lib/libshellfrag.so.0.1" ;; esac
if [ ! -f "$lib" ]; then
  echo "make_figures: $lib not found (run make B=$B lib first)" >&2
  exit 1
fi
export SHELLFRAG_LIBRARY="$lib"
export PYTHONPATH="$repo/bindings/python${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg
data="$(dirname "$(dirname "$lib")")/figures/sweep"
cd "$repo"
py=/usr/bin/python3
$py "$here/fig5_breakup.py" "$@"
$py "$here/sweep.py" --data "$data" "$@"
$py "$here/fig7_critical.py" --data "$data" "$@"
$py "$here/fig8_collapse.py" --data "$data" "$@"
$py "$here/fig6_cracks.py" --data "$data" "$@"
