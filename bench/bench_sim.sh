#!/bin/sh
# The integrator against LAMMPS (perf-anchors 2: quartic bonds, one type per spring,
# scaled geometry, special_bonds 1 1 1, pair_style zero, fix nve) on the same network
# exported from our mesh, radial impact, same steps, undamped (zeta = 0, like fix nve).
# Prints ns per spring per step (initial springs) for N = 23,000 and 1,000,000, intact
# (v0 = 0.005) and fragmenting, ours with 1 and 2 threads, LAMMPS 1 MPI rank (2 ranks at
# 23k when mpirun exists), the ratios, and our memory beyond the mesh per node.
# Targets (1 thread): <= 2.5 ns at 23k, <= 5 ns at 1M; 2 threads >= 1.8x one; <= 500 B/node.
# The machine is shared: ours is the best of 3 runs at 23k; read the numbers as noisy
# (the load average is printed).
# SIM_BENCH_BIG=0 skips the 1M case.
set -e
B=${B:-build}
EXP=$B/bench/sim_export
IMP=$B/bin/sf-impact
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
field() { sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p" "$1"; }
have_lmp=0; command -v lmp >/dev/null 2>&1 && have_lmp=1
have_mpi=0; command -v mpirun >/dev/null 2>&1 && have_mpi=1

lammps() { # data steps dt skin ranks commcut -> loop time, bonds off, peak RSS kB
    pre=""; [ "$5" = 2 ] && pre="mpirun --allow-run-as-root --bind-to core -np 2"
    /usr/bin/time -v $pre lmp -in bench/sim_lammps.in -log none -screen "$T/lmp.out" \
        -var data "$1" -var steps "$2" -var dt "$3" -var skin "$4" -var commcut "$6" > /dev/null 2> "$T/lmp.time" || return 1
    loop=$(sed -n 's/^Loop time of \([0-9.e+-]*\) .*/\1/p' "$T/lmp.out")
    off=$(sed -n 's/.* \([0-9]*\) turned off.*/\1/p' "$T/lmp.out")
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$T/lmp.time")
    echo "$loop $off $rss"
}

printf "sim bench; load average %s on this shared machine\n" "$(cut -d' ' -f1 /proc/loadavg)"
printf "%-9s %-7s %6s %9s %9s %9s %9s %8s %8s %8s %9s %9s\n" N case steps "ours 1t" "ours 2t" \
    "2t/1t" "LAMMPS1" "LMP/ours" "LAMMPS2" "broken" "B/node" "LMP B/nd"
for N in 23000 1000000; do
    if [ "$N" = 1000000 ] && [ "${SIM_BENCH_BIG:-1}" = 0 ]; then continue; fi
    if [ "$N" = 23000 ]; then K=2000; else K=200; fi
    for c in intact frag; do
        v0=0.005
        # fragmenting: 23k breaks after ~0.6 time units; 1M's 200 steps only reach
        # t = 0.06, so a larger v0 makes springs break within the run
        if [ "$c" = frag ]; then if [ "$N" = 23000 ]; then v0=0.05; else v0=0.5; fi; fi
        # ours: best of 3 (interleaved 1 and 2 threads) at 23k, one run at 1M
        reps=3; [ "$N" = 1000000 ] && reps=1
        o1=1e9; o2=1e9
        for r in $(seq $reps); do
            $IMP --nodes $N --seed 1 --v0 $v0 --zeta 0 --steps $K --threads 1 --progress 100000 2>/dev/null > "$T/o1"
            $IMP --nodes $N --seed 1 --v0 $v0 --zeta 0 --steps $K --threads 2 --progress 100000 2>/dev/null > "$T/o2"
            o1=$(awk -v a=$o1 -v b=$(field "$T/o1" ns_per_spring_step) 'BEGIN{print (b < a) ? b : a}')
            o2=$(awk -v a=$o2 -v b=$(field "$T/o2" ns_per_spring_step) 'BEGIN{print (b < a) ? b : a}')
        done
        br=$(field "$T/o1" broken); mem=$(field "$T/o1" mem_bytes_per_node)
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
        awk -v N=$N -v c=$c -v K=$K -v o1=$o1 -v o2=$o2 -v l1=$l1 -v l2=$l2 -v br=$br -v m=$mem -v lr=$lrss 'BEGIN{
            printf "%-9s %-7s %6d %9.3g %9.3g %8.2fx %9s %8s %8s %9s %9.0f %9s\n", N, c, K, o1, o2, o1/o2, l1,
              (l1 == "-") ? "-" : sprintf("%.2fx", l1/o1), l2, br, m, lr }'
    done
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
echo "ns = nanoseconds per initial spring per step; broken = ours/LAMMPS after the run (1 thread);"
echo "B/node = our memory beyond the mesh per node (LAMMPS: peak RSS per node, whole process)"
echo "targets: ours 1t <= 2.5 ns (23k), <= 5 ns (1M); 2t/1t >= 1.8x; B/node <= 500"
