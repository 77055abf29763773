#!/bin/sh
# The integrator against LAMMPS (perf-anchors 2: quartic bonds, one type per spring,
# scaled geometry, special_bonds 1 1 1, pair_style zero, fix nve) on the same network
# exported from our mesh, radial impact, same steps, undamped (zeta = 0, like fix nve).
# Prints ns per spring per step (initial springs) for N = 23,000 and 1,000,000, intact
# (v0 = 0.005) and fragmenting, ours with 1 and 2 threads, LAMMPS 1 MPI rank (2 ranks at
# 23k when mpirun exists), the ratios, and our memory beyond the mesh per node.
# Targets (1 thread): <= 2.5 ns at 23k, <= 5 ns at 1M; 2 threads >= 1.8x one; <= 500 B/node.
# The machine is shared: ours is the best of 5 runs; read the numbers as noisy (the load
# average is printed). Each repetition runs every case in turn (a slow spell of the
# machine then touches one repetition of each case, not all of one), each case 1 thread
# on core 0, on core 1, then 2 threads, then 1 thread on each core at once, seconds
# apart: "paired" is the median over the repetitions of that repetition's 2t/1t
# (against its faster core), "p. ideal" the median of its 1 + fast/slow, "c. ideal" the
# median of its fast * (1/k0 + 1/k1) for the two concurrent runs' k0, k1: what the two
# cores did together against the faster one alone. On a shared host two cores at once
# can be slower than each alone (memory or a physical core shared with other guests):
# then c. ideal is below p. ideal, and two threads do no better (a rough bound: the two
# processes hold two copies of the network, which at 23,000 share the L3 cache; at 10^6
# both stream from memory as two threads do). The best-of columns take each figure's
# luckiest run on its own, and a two-thread run is lucky only when both cores are at
# once, so their 2t/1t reads low.
# "rt ns": the median round trip of a cache line between the cores before each
# two-thread run (bench/core_roundtrip), where the host placed the two vCPUs (127-169 ns
# or 555-577 on the reference VM; timed inside the steps, the far placement did not slow
# them: docs/performance.md). "-" without two cores to pin to.
# "stall %" (bench/core_stalls, before each two-thread run): the share of the time in
# which either core was taken away by the host, and that of the more taken core alone:
# the first slows two threads in lock step, the second one thread. "-" as rt ns.
# Every run loads one mesh saved by sf-mesh --save (building the 10^6 mesh took ~12 s
# a run, and spread the runs of a repetition over a minute).
# SIM_BENCH_BIG=0 skips the 1M case.
set -e
B=${B:-build}
EXP=$B/bench/sim_export
IMP=$B/bin/sf-impact
MESHER=$B/bin/sf-mesh
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
field() { sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p" "$1"; }
median() { sort -g "$1" | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
have_lmp=0; command -v lmp >/dev/null 2>&1 && have_lmp=1
have_mpi=0; command -v mpirun >/dev/null 2>&1 && have_mpi=1
# pin one-thread runs to core 0 or 1 (taskset), if there are two cores to pin to
pin() { shift; "$@"; }
command -v taskset >/dev/null 2>&1 && [ "$(nproc)" -ge 2 ] && pin() { taskset -c "$@"; }
PIN=pin

lammps() { # data steps dt skin ranks commcut -> loop time, bonds off, peak RSS kB
    pre=""; [ "$5" = 2 ] && pre="mpirun --allow-run-as-root --bind-to core -np 2"
    # one rank on the core our one-thread figure came from
    [ "$5" = 1 ] && command -v taskset >/dev/null 2>&1 && [ "$(nproc)" -ge 2 ] && pre="taskset -c $fastcore"
    /usr/bin/time -v $pre lmp -in bench/sim_lammps.in -log none -screen "$T/lmp.out" \
        -var data "$1" -var steps "$2" -var dt "$3" -var skin "$4" -var commcut "$6" > /dev/null 2> "$T/lmp.time" || return 1
    loop=$(sed -n 's/^Loop time of \([0-9.e+-]*\) .*/\1/p' "$T/lmp.out")
    off=$(sed -n 's/.* \([0-9]*\) turned off.*/\1/p' "$T/lmp.out")
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$T/lmp.time")
    echo "$loop $off $rss"
}

printf "sim bench; load average %s on this shared machine\n" "$(cut -d' ' -f1 /proc/loadavg)"
printf "%-9s %-7s %6s %9s %9s %9s %9s %9s %8s %8s %8s %9s %8s %8s %9s %9s %9s %9s %6s %8s\n" N case steps "ours 1t" "other core" "ours 2t" \
    "2t/1t" "2t ideal" "paired" "p. ideal" "c. ideal" "LAMMPS1" "LMP/ours" "LAMMPS2" "broken" "B/node" "B/nd 2t" "LMP B/nd" "rt ns" "stall %"
# The cases: N, case, steps, v0. Fragmenting: 23k breaks after ~0.6 time units; 1M's
# 200 steps only reach t = 0.06, so a larger v0 makes springs break within the run.
CASES="23000:intact:2000:0.005 23000:frag:2000:0.05"
$MESHER --nodes 23000 --seed 1 --save "$T/mesh23000" > /dev/null
if [ "${SIM_BENCH_BIG:-1}" != 0 ]; then
    CASES="$CASES 1000000:intact:200:0.005 1000000:frag:200:0.5"
    $MESHER --nodes 1000000 --seed 1 --save "$T/mesh1000000" > /dev/null
fi
# N, c, K, v0 of the case N:c:K:v0
case_of() { N=${1%%:*}; c=${1#*:}; K=${c#*:}; c=${c%%:*}; v0=${K#*:}; K=${K%%:*}; }
# ours: 5 repetitions of every case in turn (see the top). One thread is pinned to each
# core in turn (unpinned runs moved between cores and were up to 1.5x slower), then two
# threads; a repetition's three figures are a line of $T/runs.N.case.
for r in 1 2 3 4 5; do
    for cs in $CASES; do
        case_of "$cs"
        MESH="$T/mesh$N"
        $PIN 0 $IMP --mesh "$MESH" --seed 1 --v0 $v0 --zeta 0 --steps $K --threads 1 --progress 100000 2>/dev/null > "$T/c0.$N.$c"
        $PIN 1 $IMP --mesh "$MESH" --seed 1 --v0 $v0 --zeta 0 --steps $K --threads 1 --progress 100000 2>/dev/null > "$T/c1.$N.$c"
        $B/bench/core_roundtrip > "$T/rt.$N.$c"
        $B/bench/core_stalls 0.5 > "$T/st.$N.$c"
        OMP_PROC_BIND=true $IMP --mesh "$MESH" --seed 1 --v0 $v0 --zeta 0 --steps $K --threads 2 --progress 100000 2>/dev/null > "$T/o2.$N.$c"
        # one thread on each core at the same time: what the two cores do together
        for k in 0 1; do
            $PIN $k $IMP --mesh "$MESH" --seed 1 --v0 $v0 --zeta 0 --steps $K --threads 1 \
                --progress 100000 2>/dev/null > "$T/k$k.$N.$c" &
        done
        wait
        for o in c0 c1 o2 k0 k1; do field "$T/$o.$N.$c" ns_per_spring_step; done |
            paste -s -d ' ' >> "$T/runs.$N.$c"
        field "$T/rt.$N.$c" roundtrip_ns >> "$T/rts.$N.$c"
        awk -v a="$(field "$T/st.$N.$c" p0)" -v b="$(field "$T/st.$N.$c" p1)" \
            -v e="$(field "$T/st.$N.$c" p_either)" 'BEGIN{print 100 * e, 100 * (a > b ? a : b)}' \
            >> "$T/sts.$N.$c"
    done
done
for cs in $CASES; do
    case_of "$cs"
    # best of the 5 for each core and for two threads: o1 is the faster core's best,
    # o1b the other core's. The cores of this VM run at unequal speeds, so two
    # threads can at best reach 1 + o1/o1b. Paired: each repetition's own.
    set -- $(awk 'NR == 1 {b0 = $1; b1 = $2; o2 = $3}
                  {if ($1 < b0) b0 = $1; if ($2 < b1) b1 = $2; if ($3 < o2) o2 = $3}
                  END {print b0, b1, o2}' "$T/runs.$N.$c")
    b0=$1; b1=$2; o2=$3
    awk -v pair="$T/pair" -v pideal="$T/pideal" -v cideal="$T/cideal" '{f = $1 < $2 ? $1 : $2
        s = $1 < $2 ? $2 : $1
        print f / $3 > pair; print 1 + f / s > pideal
        if ($4 > 0 && $5 > 0) print f * (1 / $4 + 1 / $5) > cideal}' "$T/runs.$N.$c"
    pr=$(median "$T/pair"); pi=$(median "$T/pideal"); ci=$(median "$T/cideal")
    # the host's state (rt ns, stall %): negative from the probes without two cores
    rt=$(median "$T/rts.$N.$c" | awk '{print ($1 < 0) ? "-" : $1}')
    cut -d' ' -f1 "$T/sts.$N.$c" > "$T/ste"; cut -d' ' -f2 "$T/sts.$N.$c" > "$T/stm"
    st=$(awk -v e="$(median "$T/ste")" -v m="$(median "$T/stm")" \
        'BEGIN{if (e < 0) print "-"; else printf "%.1f/%.1f", e, m}')
    # the faster core's best is the one-thread figure
    if awk -v a=$b0 -v b=$b1 'BEGIN{exit !(a <= b)}'; then o1=$b0; o1b=$b1; fastcore=0
    else o1=$b1; o1b=$b0; fastcore=1; fi
    # broken and memory: the same in every run of a case (the faster core's last)
    br=$(field "$T/c$fastcore.$N.$c" broken); mem=$(field "$T/c$fastcore.$N.$c" mem_bytes_per_node)
    mem2=$(field "$T/o2.$N.$c" mem_bytes_per_node) # with threads: ghost copies
    l1="-"; l2="-"; lrss="-"
    if [ $have_lmp = 1 ]; then
        # quartic softens to zero tangent stiffness at eps_c/3: with our eps_c = 0.02 the
        # "intact" LAMMPS run would break, so LAMMPS gets eps_c = 0.03 (perf-anchors 2.1)
        $EXP $N 1 0.03 $v0 "$T/net.data" > "$T/exp"
        dt=$(field "$T/exp" dt); skin=$(field "$T/exp" skin); ne=$(field "$T/exp" springs)
        cc=$(field "$T/exp" commcut)
        if r=$(lammps "$T/net.data" $K $dt $skin 1 $cc); then
            set -- $r
            l1=$(awk -v l=$1 -v k=$K -v e=$ne 'BEGIN{printf "%.3g", 1e9*l/(k*e)}')
            lrss=$(awk -v r=$3 -v n=$N 'BEGIN{printf "%.0f", r*1024/n}')
            br="$br/$2"
        fi
        if [ $have_mpi = 1 ] && [ "$N" = 23000 ] && r=$(lammps "$T/net.data" $K $dt $skin 2 $cc); then
            set -- $r
            l2=$(awk -v l=$1 -v k=$K -v e=$ne 'BEGIN{printf "%.3g", 1e9*l/(k*e)}')
        fi
        rm -f "$T/net.data"
    fi
    awk -v N=$N -v c=$c -v K=$K -v o1=$o1 -v o1b=$o1b -v o2=$o2 -v pr=$pr -v pi=$pi -v ci=$ci -v l1=$l1 -v l2=$l2 -v br=$br -v m=$mem \
        -v m2=$mem2 -v lr=$lrss -v rt=$rt -v st=$st 'BEGIN{
        printf "%-9s %-7s %6d %9.3g %9.3g %9.3g %8.3fx %8.3fx %7.3fx %7.3fx %7.3fx %9s %8s %8s %9s %9.0f %9.0f %9s %6s %8s\n", N, c, K, o1, o1b, o2,
          o1/o2, 1 + o1/o1b, pr, pi, ci, l1, (l1 == "-") ? "-" : sprintf("%.2fx", l1/o1), l2, br, m, m2, lr, rt, st }'
done
# Ours against the plain scalar velocity-Verlet loop (perf-anchors 5.2 "scatter+int")
# on the same network, interleaved in one process (bench/sim_speed), CPU time: on this
# shared machine the wall clock also counts other jobs, and the ratio is what to read.
echo "ours vs the plain scalar loop, one process, 1 thread, CPU time (median of 5):"
printf "%-9s %9s %9s %9s %s\n" N "ours" "plain" "plain/ours" "bitwise equal"
for N in 23000 1000000; do
    if [ "$N" = 1000000 ] && [ "${SIM_BENCH_BIG:-1}" = 0 ]; then continue; fi
    if [ "$N" = 23000 ]; then K=300; else K=20; fi
    $B/bench/sim_speed $N $K 5 1 0.005 > "$T/sp"
    awk -v N=$N -v o=$(field "$T/sp" ours_cpu_ns_median) -v p=$(field "$T/sp" plain_cpu_ns_median) \
        -v e=$(field "$T/sp" bitwise_equal) 'BEGIN{printf "%-9s %9.3g %9.3g %8.2fx %s\n", N, o, p, p/o, e}'
done
# Two threads against one in one process, taking turns of 100 steps (bench/sim_threads):
# the separate runs above are minutes apart, and the cores' speeds change within minutes.
echo "two threads against one, interleaved in one process, N = 23000, undamped (40 turns of 100 steps):"
$B/bench/sim_threads 23000 100 40 0.005 | sed 's/^/  /'
echo "the same, fragmenting (v0 = 0.05: the springs break from step ~850 on; 20 turns of 100 steps):"
$B/bench/sim_threads 23000 100 20 0.05 | sed 's/^/  /'
if [ "${SIM_BENCH_BIG:-1}" != 0 ]; then
    # Turns of 50 steps, 200 in all as in the separate runs (more steps at v0 = 0.5 break
    # a seventh of the springs, a regime of its own): each sf_sim_step call ends with a
    # step that cannot drift ahead and a copy of the positions for the caller, about one
    # step's time more; at 10^6 with two threads turns of 20 steps ran ~6% slower per
    # step than turns of 100.
    echo "the same at N = 1000000, intact (v0 = 0.005) and fragmenting (v0 = 0.5;"
    echo "4 turns of 50 steps):"
    $B/bench/sim_threads 1000000 50 4 0.005 | sed 's/^/  /'
    $B/bench/sim_threads 1000000 50 4 0.5 | sed 's/^/  /'
fi
# The model's defaults (dashpots zeta = 0.5) and pressure loading, ours only (LAMMPS has
# neither in this form): what a study's runs cost. The last is a fragmenting pressure run
# (the default mode intact; its springs start breaking after ~1000 steps).
echo "ours with the model defaults, N = 23000 (1 thread: best core, best of 2; 2 threads: best of 2):"
for c in "impact --v0 0.005 1000" "pressure --p0 0.003 1000" "pressure --p0 0.05 2000"; do
    set -- $c
    best=1e9
    for r in 1 2; do for k in 0 1; do
        $PIN $k $B/bin/sf-$1 --mesh "$T/mesh23000" --seed 1 $2 $3 --steps $4 --threads 1 --progress 100000 2>/dev/null > "$T/d"
        best=$(awk -v a=$best -v b=$(field "$T/d" ns_per_spring_step) 'BEGIN{print (b < a) ? b : a}')
    done; done
    mem1=$(field "$T/d" mem_bytes_per_node); broken=$(field "$T/d" broken)
    best2=1e9
    for r in 1 2; do
        OMP_PROC_BIND=true $B/bin/sf-$1 --mesh "$T/mesh23000" --seed 1 $2 $3 --steps $4 --threads 2 --progress 100000 2>/dev/null > "$T/d"
        best2=$(awk -v a=$best2 -v b=$(field "$T/d" ns_per_spring_step) 'BEGIN{print (b < a) ? b : a}')
    done
    mem2=$(field "$T/d" mem_bytes_per_node)
    printf "  %-9s %s %s, %s steps (%s broken): %.3g ns per spring per step, 2 threads %.3g (%.2fx); %.0f B/node, 2 threads %.0f\n" \
        "$1" "$2" "$3" "$4" "$broken" "$best" "$best2" \
        "$(awk -v a=$best -v b=$best2 'BEGIN{print a / b}')" "$mem1" "$mem2"
done
echo "ns = nanoseconds per initial spring per step; broken = ours/LAMMPS after the run (1 thread);"
echo "other core = ours 1t pinned to the other core; 2t ideal = 1 + (1t / other core), the"
echo "best two threads can do on cores of these two speeds; paired, p. ideal: the same of"
echo "each repetition's three runs (seconds apart), median over the repetitions; c. ideal:"
echo "the same for one thread on each core at once (two processes, their joint speed);"
echo "B/node = our memory beyond the mesh per node, 1 thread (B/nd 2t: 2 threads; LAMMPS:"
echo "peak RSS per node, whole process); rt ns = a cache line's round trip core 0 -> 1 -> 0"
echo "before each two-thread run (bench/core_roundtrip), median; stall % = the time in which"
echo "either core was taken away / the more taken core alone (bench/core_stalls), median:"
echo "two threads in lock step lose the first, one thread about the second"
echo "targets: ours 1t <= 2.5 ns (23k), <= 5 ns (1M); 2t/1t >= 1.8x; B/node <= 500"
