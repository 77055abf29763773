#!/bin/sh
# Shell-level tests of the example drivers sf-impact and sf-pressure: the JSON line has
# the fields the issue names; one, two and three threads end bitwise alike (the
# state_fnv hash of positions, velocities and broken flags) for impact, the wall and
# every pressure mode, with springs breaking; another seed ends elsewhere; the ledger
# balances; --out writes the ParaView and CSV files; bad flags and values exit non-zero
# with a message on stderr and no JSON; a mesh saved by sf-mesh --save and run with --mesh
# ends as the run that built it, and a missing or truncated one is refused.
# Usage: B=build sh tests/driver_test.sh   (exits non-zero on failure)
set -u
B=${B:-build}
for p in sf-impact sf-pressure sf-mesh; do
    [ -x "$B/bin/$p" ] || { echo "driver_test: $B/bin/$p missing (run make B=$B first)"; exit 1; }
done
W=$(mktemp -d "${TMPDIR:-/tmp}/sf-driver-test.XXXXXX")
trap 'rm -rf "$W"' EXIT
fails=0
ok() { echo "ok   - $1"; }
bad() { echo "FAIL - $1"; fails=$((fails + 1)); }
field() { sed -n "s/.*\"$2\":\"\{0,1\}\([^,\"}]*\).*/\1/p" "$1"; }
# N = 1500: ~0.05 s a run; v0 0.1 and P0 0.1 break springs within the 300 steps
COMMON="--nodes 1500 --seed 3 --steps 300 --progress 100000"

# threads_alike LABEL PROGRAM ARGS...: 1, 2 and 3 threads, the same final state
threads_alike() {
    label=$1; prog=$2; shift 2
    for t in 1 2 3; do
        if ! "$B/bin/$prog" $COMMON "$@" --threads $t > "$W/t$t.json" 2> "$W/t$t.err"; then
            bad "$label: $t threads failed: $(cat "$W/t$t.err")"; return
        fi
    done
    h1=$(field "$W/t1.json" state_fnv)
    [ -n "$h1" ] || { bad "$label: no state_fnv in $(cat "$W/t1.json")"; return; }
    for t in 2 3; do
        h=$(field "$W/t$t.json" state_fnv)
        [ "$h" = "$h1" ] || { bad "$label: $t threads end at $h, one thread at $h1"; return; }
    done
    br=$(field "$W/t1.json" broken)
    [ "${br:-0}" -gt 0 ] || { bad "$label: nothing broke"; return; }
    err=$(field "$W/t1.json" energy_balance_error)
    awk -v e="$err" 'BEGIN{exit !(e < 1e-3 && e > -1e-3)}' ||
        { bad "$label: energy balance error $err"; return; }
    ok "$label: 1, 2, 3 threads bitwise alike ($br broken, balance error $err)"
}

threads_alike "impact" sf-impact --v0 0.1
threads_alike "impact, dashpots off, wall" sf-impact --v0 0.05 --zeta 0 --wall --wall-speed 0.1
threads_alike "pressure intact" sf-pressure --p0 0.1 --mode intact
threads_alike "pressure all" sf-pressure --p0 0.1 --mode all
threads_alike "pressure pulse" sf-pressure --p0 0.1 --mode pulse:0.3
threads_alike "pressure with bending" sf-pressure --p0 0.1 --bending --thickness 0.05

# the fields of the issue, and a hash that depends on the run
"$B/bin/sf-impact" $COMMON --v0 0.1 > "$W/a.json" 2>/dev/null
missing=""
for f in nodes springs broken steps dt t_end energy_in energy_balance_error \
         ns_per_spring_step wall_s state_fnv; do
    grep -q "\"$f\":" "$W/a.json" || missing="$missing $f"
done
[ -z "$missing" ] && ok "JSON has the fields" || bad "JSON lacks$missing: $(cat "$W/a.json")"
[ "$(field "$W/a.json" steps)" = 300 ] && ok "--steps 300: 300 steps" ||
    bad "steps $(field "$W/a.json" steps), want 300"
"$B/bin/sf-impact" --nodes 1500 --seed 4 --steps 300 --progress 100000 --v0 0.1 > "$W/b.json" 2>/dev/null
[ "$(field "$W/a.json" state_fnv)" != "$(field "$W/b.json" state_fnv)" ] &&
    ok "another seed, another state" || bad "seeds 3 and 4 end alike"

# output files
if "$B/bin/sf-impact" $COMMON --v0 0.1 --out "$W/out" --vtp-every 100 > /dev/null 2>&1; then
    miss=""
    for f in sim.pvd sim_00000100.vtp sim_00000300.vtp final.vtp fragments.csv series.csv; do
        [ -s "$W/out/$f" ] || miss="$miss $f"
    done
    [ -z "$miss" ] && ok "--out: ParaView and CSV files" || bad "--out lacks$miss"
    [ "$(grep -c '<DataSet ' "$W/out/sim.pvd")" = 3 ] && ok "sim.pvd lists 3 snapshots" ||
        bad "sim.pvd: $(grep -c '<DataSet ' "$W/out/sim.pvd") snapshots, want 3"
else
    bad "--out run failed"
fi

# a mesh saved by sf-mesh --save: the run on it ends as the run that built the same mesh
if "$B/bin/sf-mesh" --nodes 1500 --seed 3 --save "$W/m.mesh" > /dev/null 2>&1 &&
   "$B/bin/sf-impact" --mesh "$W/m.mesh" --seed 3 --steps 300 --progress 100000 --v0 0.1 \
       > "$W/m.json" 2>/dev/null; then
    [ "$(field "$W/m.json" state_fnv)" = "$(field "$W/a.json" state_fnv)" ] &&
        ok "--mesh FILE (sf-mesh --save): the same run as --nodes" ||
        bad "--mesh: ends at $(field "$W/m.json" state_fnv), --nodes at $(field "$W/a.json" state_fnv)"
    head -c 1000 "$W/m.mesh" > "$W/short.mesh"
else
    bad "sf-mesh --save, then sf-impact --mesh failed"
fi

# bad input: non-zero exit, a message naming the value, no JSON
rejects() { # LABEL WORD PROGRAM ARGS...: stderr must contain WORD
    label=$1; word=$2; prog=$3; shift 3
    if "$B/bin/$prog" "$@" > "$W/bad.out" 2> "$W/bad.err"; then
        bad "$label: accepted"
    elif [ -s "$W/bad.out" ] || ! grep -qF -- "$word" "$W/bad.err"; then
        bad "$label: stdout '$(cat "$W/bad.out")', stderr '$(head -n 1 "$W/bad.err")'"
    else
        ok "$label: rejected ($(head -n 1 "$W/bad.err"))"
    fi
}
rejects "v0 NaN" "v0=nan" sf-impact --nodes 1500 --seed 3 --v0 nan --steps 3
rejects "unknown mode" "--mode bogus" sf-pressure --nodes 1500 --seed 3 --p0 0.1 --mode bogus
rejects "unknown flag" "unknown flag --frobnicate" sf-impact --nodes 1500 --frobnicate 1
rejects "negative P0" "p0=-1" sf-pressure --nodes 1500 --seed 3 --p0 -1 --steps 3
rejects "too few nodes" "--nodes 2: need an integer >= 4" sf-impact --nodes 2 --v0 0.1
rejects "a flag without its value" "--steps (missing)" sf-impact --nodes 1500 --steps
rejects "a threshold rule" "--thresholds weibull:x" sf-impact --nodes 1500 --thresholds weibull:x
rejects "too many threads" "--threads 1e12" sf-impact --nodes 1500 --threads 1e12
rejects "too many steps" "--steps 1e30" sf-impact --nodes 1500 --steps 1e30
rejects "--mesh with --nodes" "not accepted with it" sf-impact --mesh "$W/m.mesh" --nodes 1500
rejects "a missing mesh file" "cannot open" sf-pressure --mesh "$W/none.mesh" --p0 0.1
rejects "a truncated mesh file" "truncated" sf-impact --mesh "$W/short.mesh" --steps 3
rejects "sf-mesh --save where it cannot write" "sf_mesh_save" sf-mesh --nodes 100 --save "$W/no/dir/m.mesh"

[ $fails = 0 ] && echo "driver_test: all passed" || echo "driver_test: $fails failed"
[ $fails = 0 ]
