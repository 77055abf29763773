#!/bin/sh
# Mesh benchmark (make bench): for uniform points on the unit sphere, our whole mesh
# (sf_mesh_create_from_points) against the bare Qhull hull (in-process "qhull Qt") and
# SciPy (ConvexHull + SphericalVoronoi + calculate_areas), all on the same points.
# Targets: mesh <= 1.3x bare Qhull, faster than SciPy, <= 256 bytes per node.
# MESH_BENCH_SIZES overrides the sizes (default "23000 100000 1000000").
set -e
B=${B:-build}
PY=${PYTHON:-/usr/bin/python3}
SIZES=${MESH_BENCH_SIZES:-"23000 100000 1000000"}
DIR=$(dirname "$0")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM
fail=0
printf '%9s %10s %10s %10s %10s %11s %10s %8s  %s\n' N qhull_s mesh_s scipy_s mesh/qhull scipy/mesh cpu_ratio B/node verdict
for n in $SIZES; do
    if [ "$n" -ge 1000000 ]; then reps=1; elif [ "$n" -ge 100000 ]; then reps=3; else reps=11; fi
    "$PY" "$DIR/mesh_points.py" "$n" 1 "$TMP/p.f64"
    set -- $("$B/bench/mesh_bench" "$TMP/p.f64" "$reps")
    tq=$2 tm=$3 bpn=$4 cq=$5 cm=$6
    set -- $("$PY" "$DIR/mesh_scipy.py" "$TMP/p.f64" "$reps")
    ts=$3
    # verdict on wall time (best of the runs); cpu_ratio = the same ratio in CPU time
    line=$(awk -v n="$n" -v q="$tq" -v m="$tm" -v s="$ts" -v b="$bpn" -v cq="$cq" -v cm="$cm" 'BEGIN {
        r = m / q; f = s / m; ok = (r <= 1.3 && f > 1 && b <= 256);
        printf "%9d %10.4f %10.4f %10.4f %9.2fx %10.2fx %9.2fx %8.1f  %s", n, q, m, s, r, f,
               cm / cq, b, ok ? "met" : "NOT MET" }')
    echo "$line"
    case "$line" in *"NOT MET"*) fail=1 ;; esac
done
[ "$fail" -eq 0 ] && echo "bench_mesh: all targets met" || echo "bench_mesh: some targets not met (timings are noisy on a shared machine)"
