#!/bin/sh
# Throughput of sf-sweep: 48 realizations (8 impact velocities x 6) of a shell of
# N = 10,000 nodes, run with 1 worker, 2 forked workers and (if MPI is installed)
# mpirun -np 2. Target: 2 workers and 2 ranks >= 1.8x the jobs per second of 1 worker.
# A job takes about 1 s here (a sweep at the paper's N = 23,000 about 4 s): at N = 6000
# (0.4 s) mpirun's fixed 0.23 s start-up alone was 2.5 % of a two-rank run, and ranks gave
# 1.74-1.84x where workers gave 1.89-1.91x.
#
# The machine is shared and its speed drifts by tens of percent from minute to minute, so
# the three set-ups are run in turn, ROUNDS times (default 3, alternating the order), and
# each one's best time counts (the same rule for the reference and for the parallel
# runs). Every run prints "others": the CPU that other processes took during it, in cores
# (from /proc/stat); a run disturbed by more than 0.2 cores is run once more. "busy" is the sum of the jobs' wall times
# over (wall time x workers): how well the scheduler keeps the workers fed.
# Two simulations at once on the two cores each run a few percent slower than one alone
# (shared caches and memory), so about 1.9x is the ceiling; mpirun's start-up (a fixed
# ~0.2-0.4 s) is what the run length has to make small. The two cores of a shared VM can
# also run at unequal speeds (seen: 2.8 and 4.5 ns per spring-step at the same time):
# each round starts with the same short simulation pinned to each core, and the summary
# gives 1 + fast/slow, the best two workers can do on cores of those speeds.
# Usage: B=build sh bench/bench_sweep.sh   (SF_BENCH_SWEEP_NODES, SF_BENCH_SWEEP_ROUNDS)
set -u
B=${B:-build}
SWEEP=$B/bin/sf-sweep
[ -x "$SWEEP" ] || { echo "bench_sweep: $SWEEP missing"; exit 1; }
W=$(mktemp -d "${TMPDIR:-/tmp}/sf-sweep-bench.XXXXXX")
trap 'rm -rf "$W"' EXIT
N=${SF_BENCH_SWEEP_NODES:-10000}
ROUNDS=${SF_BENCH_SWEEP_ROUNDS:-3}
R=6
JOBS=$((8 * R))
ARGS="--load impact --values 0.03:0.3:8:log --realizations $R --nodes $N --seed 3 --threads 1
      --dt-safety 0.3 --t-max 13.3 --quiet-time 4.4 --bootstrap 20"

# busy CPU seconds of the whole machine so far (user+nice+system+irq+softirq), or empty
machine_cpu() { [ -r /proc/stat ] && awk '/^cpu /{printf "%.2f", ($2+$3+$4+$7+$8)/100}' /proc/stat; }
# CPU seconds of this shell's finished children, from the POSIX `times` builtin written
# to FILE (run in this very shell: a $(...) subshell would start from zero)
child_cpu() { awk 'NR == 2 {gsub(/[ms]/, " "); print $1 * 60 + $2 + $3 * 60 + $4}' "$1"; }

# run LABEL DIR CMD...: one whole sweep into DIR (a fresh one unless KEEP=1); sets
# $wall (seconds) and $others (cores) and appends a line to $W/log
run() {
    label=$1; dir=$2; shift 2
    [ "${KEEP:-0}" = 1 ] || rm -rf "$dir"
    m0=$(machine_cpu); times > "$W/times0"; t0=$(date +%s.%N)
    "$@" $ARGS --out "$dir" > "$dir.json" 2> "$dir.err" || { echo "bench_sweep: $label failed:"; cat "$dir.err"; exit 1; }
    t1=$(date +%s.%N); times > "$W/times1"; m1=$(machine_cpu)
    set -- $(echo "$t0 $t1 $(child_cpu "$W/times0") $(child_cpu "$W/times1") ${m0:-0} ${m1:-0}" | awk '{
        w = $2 - $1; o = ($6 - $5 - ($4 - $3)) / w; if ($6 == 0 || o < 0) o = 0
        printf "%.3f %.2f\n", w, o }')
    wall=$1; others=$2
    printf "    %-13s %7.3f s  others %.2f cores\n" "$label" "$wall" "$others" >> "$W/log"
}

# measure VAR LABEL DIR CMD...: run; once more if other processes took more than a fifth
# of a core meanwhile; keep the best time in best_VAR and its busy figure in busy_VAR
measure() {
    var=$1; shift
    run "$@"; keep_best "$var" "$2"
    if awk -v o="$others" 'BEGIN {exit !(o > 0.2)}'; then
        echo "      (disturbed: run again)" >> "$W/log"; run "$@"; keep_best "$var" "$2"
    fi
}
keep_best() { # keep_best VAR DIR: after a run
    eval "best=\${best_$1:-}"
    if [ -z "$best" ] || awk -v a="$wall" -v b="$best" 'BEGIN {exit !(a < b)}'; then
        eval "best_$1=$wall"
        eval "busy_$1='$(busy "$2" "$wall" $([ "$1" = 1 ] && echo 1 || echo 2))'"
    fi
}
# busy DIR WALL WORKERS: "busy P%, mean job S s" (the mean job time shows how much two
# simulations at once slow each other down, apart from any scheduling loss)
busy() { sed -n 's/.*"cpu_s":\([0-9.]*\).*/\1/p' "$1.json" | awk -v t="$2" -v w="$3" -v j="$JOBS" '{printf "%.0f%%, mean job %.3f s", 100 * $1 / (t * w), $1 / j}'; }

MPIRUN=""
if command -v mpicc > /dev/null 2>&1 && command -v mpirun > /dev/null 2>&1; then
    mpicc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -DSF_USE_MPI -Iinclude examples/sf-sweep.c \
        -o "$W/sf-sweep-mpi" -L"$B/lib" -lshellfrag -Wl,-rpath,"$(cd "$B/lib" && pwd)" -lm || exit 1
    # One machine: shared memory only. Without this OpenMPI first tries its network
    # transports (UCX, OFI), which adds about 0.2 s to every start. A user's own
    # OMPI_MCA_* settings win. No --oversubscribe: two ranks fit on two cores.
    export OMPI_MCA_pml="${OMPI_MCA_pml:-ob1}" OMPI_MCA_btl="${OMPI_MCA_btl:-self,vader}"
    MPIRUN="mpirun --allow-run-as-root -np 2 $W/sf-sweep-mpi"
fi

echo "sf-sweep throughput: $JOBS realizations of N = $N, best of $ROUNDS rounds (load average $(cut -d' ' -f1-3 /proc/loadavg))"
one() { measure 1 "1 worker" "$W/w1" "$SWEEP" --workers 1; }
two() {
    measure 2 "2 workers" "$W/w2" "$SWEEP" --workers 2
    cmp -s "$W/w1/order_parameters.csv" "$W/w2/order_parameters.csv" || { echo "bench_sweep: aggregates differ"; exit 1; }
}
ranks() {
    [ -n "$MPIRUN" ] || return 0
    measure 3 "2 ranks" "$W/mpi" $MPIRUN
    cmp -s "$W/w1/order_parameters.csv" "$W/mpi/order_parameters.csv" || { echo "bench_sweep: MPI aggregate differs"; exit 1; }
}
# probe: one short simulation (N nodes, undamped, 4000 steps) pinned to each core;
# appends the two times to $W/cores
probe() {
    command -v taskset > /dev/null 2>&1 && [ "$(nproc)" -ge 2 ] || return 0
    for c in 0 1; do
        taskset -c $c "$B/bin/sf-impact" --nodes "$N" --seed 3 --v0 0.005 --zeta 0 --steps 4000 \
            --threads 1 --progress 100000 2> /dev/null | sed -n 's/.*"wall_s":\([0-9.]*\).*/\1/p'
    done | awk '{t[NR] = $1} END {printf "%s %s\n", t[1], t[2]}' >> "$W/cores"
    printf "    core speeds   %s s (core 0), %s s (core 1): same simulation\n" $(tail -n 1 "$W/cores") >> "$W/log"
}
# the order alternates (1 2 R, R 2 1, ...) so that a slow drift of the machine's speed
# favours no set-up; the first round has the reference first (the others compare to it)
i=1
while [ $i -le "$ROUNDS" ]; do
    echo "  round $i:" >> "$W/log"
    probe
    if [ $((i % 2)) = 1 ]; then one; two; ranks; else ranks; two; one; fi
    i=$((i + 1))
done
cat "$W/log"
verdict() { awk -v a="$1" -v b="$2" 'BEGIN {printf "speed-up %.2fx (target >= 1.8x: %s)", a / b, (a / b >= 1.8 ? "met" : "NOT met")}'; }
line() { awk -v j=$JOBS -v t="$2" -v u="$3" -v l="$1" 'BEGIN {printf "  %-10s: %7.3f s  %6.2f jobs/s  busy %s", l, t, j / t, u}'; }
echo "  best:"
echo "$(line "1 worker" "$best_1" "$busy_1")"
echo "$(line "2 workers" "$best_2" "$busy_2")  $(verdict "$best_1" "$best_2")"
if [ -n "$MPIRUN" ]; then
    echo "$(line "2 ranks" "$best_3" "$busy_3")  $(verdict "$best_1" "$best_3")"
    : > "$W/log"
    KEEP=1 run "nothing to do" "$W/mpi" $MPIRUN
    echo "              of which $wall s fixed: mpirun -np 2 with nothing left to do (start-up, scan, analysis)"
else
    echo "  2 ranks   : skipped (mpicc/mpirun not installed)"
fi
if [ -s "$W/cores" ]; then
    awk '{ f = ($1 < $2) ? $1 : $2; sl = ($1 < $2) ? $2 : $1; r = 1 + f / sl; if (NR == 1 || r < lo) lo = r; if (NR == 1 || r > hi) hi = r }
         END { printf "  the core speeds allowed two workers at best %.2fx to %.2fx in these rounds (1 + fast/slow)\n", lo, hi }' "$W/cores"
fi
echo "  load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
