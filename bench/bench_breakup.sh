#!/bin/sh
# Binary break-up model: libshellfrag against the vectorised NumPy peer (perf-anchors 4),
# same model: M0 = 3000 initial fragments, r = 20, p = 2^-0.65, G = 30 (~10^7 fragments).
# Targets: streaming >= 1e8 fragments/s on 1 thread and >= 1.8x that on 2; full mode
# <= 24 bytes per fragment; 10^9 fragments in streaming mode under 100 MB.
# The machine is shared: best of 3 runs; read the numbers as noisy.
set -e
B=${B:-build}
BIN=$B/bench/breakup_speed
PY=${PYTHON:-/usr/bin/python3}
P=0.6372803136596311
field() { sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p" "$1"; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

$PY bench/breakup_numpy.py --initial 3000 --r 20 --p $P --generations 30 --reps 3 > "$T/np"
$BIN full 1 3000 30 $P 20 3 > "$T/full"
$BIN stream 1 3000 30 $P 20 3 > "$T/s1small"
$BIN stream 1 30000 30 $P 20 3 > "$T/s1"
$BIN stream 2 30000 30 $P 20 3 > "$T/s2"
$BIN stream 2 300000 30 $P 20 1 > "$T/s2big"
for f in np full s1small s1 s2 s2big; do cat "$T/$f"; done

awk -v np="$(field "$T/np" fragments_per_s)" -v npm="$(field "$T/np" peak_rss_mb)" \
    -v fu="$(field "$T/full" fragments_per_s)" -v fum="$(field "$T/full" peak_rss_mb)" \
    -v fun="$(field "$T/full" fragments)" -v fub="$(field "$T/full" handle_bytes_per_fragment)" \
    -v s1s="$(field "$T/s1small" fragments_per_s)" -v s1sm="$(field "$T/s1small" peak_rss_mb)" \
    -v s1="$(field "$T/s1" fragments_per_s)" -v s2="$(field "$T/s2" fragments_per_s)" \
    -v s1c="$(field "$T/s1" fragments_per_cpu_s)" -v load="$(cut -d' ' -f1 /proc/loadavg)" \
    -v bign="$(field "$T/s2big" fragments)" -v bigm="$(field "$T/s2big" peak_rss_mb)" \
    -v bigr="$(field "$T/s2big" fragments_per_s)" 'BEGIN {
  printf "breakup (M0=3000, r=20, p=2^-0.65, G=30); load average %s on this shared machine\n", load
  printf "  %-34s %12s %10s %8s\n", "", "fragments/s", "peak MB", "vs NumPy"
  printf "  %-34s %12.3g %10.1f %8s\n", "NumPy peer", np, npm, "1.00x"
  printf "  %-34s %12.3g %10.1f %7.2fx\n", "libshellfrag full, 1 thread", fu, fum, fu / np
  printf "  %-34s %12.3g %10.1f %7.2fx\n", "libshellfrag stream, 1 thread", s1s, s1sm, s1s / np
  printf "  %-34s %12.3g %10s %7.2fx\n", "stream, 1 thread, 10x M0", s1, "", s1 / np
  printf "  %-34s %12.3g %10s %7.2fx\n", "stream, 2 threads, 10x M0", s2, "", s2 / np
  printf "  full mode: %.2f bytes/fragment in the handle, %.2f bytes/fragment peak RSS (target <= 24): %s\n", \
    fub, fum * 1048576 / fun, (fum * 1048576 / fun <= 24) ? "met" : "NOT met"
  printf "  stream 1 thread: %.3g fragments/s wall, %.3g per CPU second (target >= 1e8): %s\n", \
    s1, s1c, (s1 >= 1e8) ? "met" : "NOT met"
  printf "  stream 2 threads: %.2fx of 1 thread (target >= 1.8x): %s\n", s2 / s1, (s2 / s1 >= 1.8) ? "met" : "NOT met"
  printf "  stream %.3g fragments: peak RSS %.1f MB (target < 100 MB): %s; %.3g fragments/s\n", \
    bign, bigm, (bign >= 1e9 && bigm < 100) ? "met" : "NOT met", bigr
}'
