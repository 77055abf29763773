#!/bin/sh
# Throughput of sf-sweep: 24 realizations (8 impact velocities x 3) of a small shell,
# run with 1 worker, 2 forked workers and (if MPI is installed) mpirun -np 2.
# Target: 2 workers/ranks >= 1.8x the jobs per second of 1 (needs two idle cores; the
# load average is printed because other processes on the machine take cores away).
# "busy" is the sum of the jobs' wall times over (wall time x workers): how well the
# scheduler keeps the workers fed, independent of how fast the cores are.
# Usage: B=build sh bench/bench_sweep.sh
set -u
B=${B:-build}
SWEEP=$B/bin/sf-sweep
[ -x "$SWEEP" ] || { echo "bench_sweep: $SWEEP missing"; exit 1; }
W=$(mktemp -d "${TMPDIR:-/tmp}/sf-sweep-bench.XXXXXX")
trap 'rm -rf "$W"' EXIT
N=${SF_BENCH_SWEEP_NODES:-6000}  # long enough that the serial scan and analysis (~0.5 s) do not cap the speed-up
ARGS="--load impact --values 0.03:0.3:8:log --realizations 3 --nodes $N --seed 3 --threads 1
      --dt-safety 0.3 --t-max 13.3 --quiet-time 4.4 --bootstrap 20"
JOBS=24

# run LABEL DIR CMD...: wall time of one whole sweep into a fresh folder
run() {
    label=$1; dir=$2; shift 2
    t0=$(date +%s.%N)
    "$@" $ARGS --out "$dir" > "$dir.json" 2> "$dir.err" || { echo "bench_sweep: $label failed:"; cat "$dir.err"; exit 1; }
    t1=$(date +%s.%N)
    echo "$t0 $t1" | awk '{printf "%.3f", $2 - $1}'
}

echo "sf-sweep throughput: $JOBS realizations of N = $N (load average $(cut -d' ' -f1-3 /proc/loadavg))"
t1=$(run "1 worker" "$W/w1" "$SWEEP" --workers 1)
t2=$(run "2 workers" "$W/w2" "$SWEEP" --workers 2)
cmp -s "$W/w1/order_parameters.csv" "$W/w2/order_parameters.csv" || { echo "bench_sweep: aggregates differ"; exit 1; }
busy() { sed -n 's/.*"cpu_s":\([0-9.]*\).*/\1/p' "$1.json" | awk -v t="$2" -v w="$3" '{printf "%.0f%%", 100 * $1 / (t * w)}'; }
awk -v j=$JOBS -v a="$t1" -v b="$t2" -v u1="$(busy "$W/w1" "$t1" 1)" -v u2="$(busy "$W/w2" "$t2" 2)" 'BEGIN {
    printf "  1 worker : %7.3f s  %6.2f jobs/s  busy %s\n", a, j / a, u1
    printf "  2 workers: %7.3f s  %6.2f jobs/s  busy %s  speed-up %.2fx (target >= 1.8x: %s)\n", b, j / b, u2,
           a / b, (a / b >= 1.8 ? "met" : "NOT met") }'
if command -v mpicc > /dev/null 2>&1 && command -v mpirun > /dev/null 2>&1; then
    mpicc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -DSF_USE_MPI -Iinclude examples/sf-sweep.c \
        -o "$W/sf-sweep-mpi" -L"$B/lib" -lshellfrag -Wl,-rpath,"$(cd "$B/lib" && pwd)" -lm || exit 1
    # no --oversubscribe: 2 ranks on 2 cores fit, and oversubscribed ranks yield when idle
    MPIRUN="mpirun --allow-run-as-root -np 2 $W/sf-sweep-mpi"
    t3=$(run "mpirun -np 2" "$W/mpi" $MPIRUN)
    cmp -s "$W/w1/order_parameters.csv" "$W/mpi/order_parameters.csv" || { echo "bench_sweep: MPI aggregate differs"; exit 1; }
    t0=$(run "mpirun -np 2, nothing to do" "$W/mpi" $MPIRUN) # start-up, scan and analysis only
    awk -v j=$JOBS -v a="$t1" -v b="$t3" -v z="$t0" -v u="$(busy "$W/mpi" "$t3" 2)" 'BEGIN {
        printf "  2 ranks  : %7.3f s  %6.2f jobs/s  busy %s  speed-up %.2fx (target >= 1.8x: %s)\n",
               b, j / b, u, a / b, (a / b >= 1.8 ? "met" : "NOT met")
        printf "             of which %.3f s MPI start-up, scan and analysis (a run with nothing to do)\n", z }'
else
    echo "  2 ranks  : skipped (mpicc/mpirun not installed)"
fi
echo "  load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
