#!/bin/sh
# Shell-level tests of sf-sweep: a small impact sweep run serially, with two forked
# workers, with `mpirun -np 2` and with the MPI build run without mpirun gives identical
# aggregates; a sweep killed (SIGKILL of its whole process group) part-way and re-run
# gives the identical aggregate; corrupt and truncated result files are reported, set
# aside and recomputed; a sweep with other options refuses a folder holding another
# sweep's results.
# Usage: B=build sh tests/sweep_test.sh   (needs $B/bin/sf-sweep; exits non-zero on failure)
set -u
B=${B:-build}
SWEEP=$B/bin/sf-sweep
[ -x "$SWEEP" ] || { echo "sweep_test: $SWEEP missing (run make B=$B first)"; exit 1; }
W=$(mktemp -d "${TMPDIR:-/tmp}/sf-sweep-test.XXXXXX")
trap 'rm -rf "$W"' EXIT
fails=0
ok() { echo "ok   - $1"; }
bad() { echo "FAIL - $1"; fails=$((fails + 1)); }

# ~0.1 s per job at N = 1500 on one core (three breathing periods at most)
ARGS="--load impact --values 0.03:0.3:6:log --realizations 3 --nodes 1500 --seed 5
      --dt-safety 0.3 --t-max 13.3 --quiet-time 4.4 --bootstrap 30"
TABLES="order_parameters.csv realizations.csv fm.csv collapse.csv"
# The aggregate: the four tables and the JSON line without counters and timings.
fits() { sed -e 's/,"ran":.*//' -e 's/"corrupt":[0-9]*,//' "$1"; }
same() { # same LABEL DIR JSON: tables and fits equal to the reference run
    for t in $TABLES; do
        cmp -s "$W/ref/$t" "$2/$t" || { bad "$1: $t differs from the serial run"; return; }
    done
    [ "$(fits "$W/ref.json")" = "$(fits "$3")" ] || { bad "$1: JSON fits differ"; return; }
    ok "$1: identical aggregate"
}

# 1. serial reference
if $SWEEP $ARGS --out "$W/ref" > "$W/ref.json" 2> "$W/ref.err"; then
    n=$(ls "$W/ref" | grep -c '^res_v.*\.sfr$')
    [ "$n" = 18 ] && ok "serial: 18 result files" || bad "serial: $n result files, want 18"
    grep -q '"done":18,"missing":0' "$W/ref.json" && ok "serial: JSON counts" || bad "serial: JSON $(cat "$W/ref.json")"
else
    bad "serial run failed: $(cat "$W/ref.err")"; exit 1
fi
# re-running a finished sweep runs nothing and changes nothing
$SWEEP $ARGS --out "$W/ref" > "$W/again.json" 2>&1
grep -q '"ran":0,' "$W/again.json" && ok "re-run skips every finished job" || bad "re-run: $(cat "$W/again.json")"
same "re-run" "$W/ref" "$W/again.json"

# 2. two forked workers
$SWEEP $ARGS --out "$W/w2" --workers 2 > "$W/w2.json" 2> "$W/w2.err" || bad "workers=2 failed: $(cat "$W/w2.err")"
same "two workers" "$W/w2" "$W/w2.json"

# 3. MPI, two ranks (the driver built with mpicc against this build's library)
if command -v mpicc > /dev/null 2>&1 && command -v mpirun > /dev/null 2>&1; then
    MPIBIN=$W/sf-sweep-mpi
    if mpicc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -DSF_USE_MPI -Iinclude examples/sf-sweep.c \
         -o "$MPIBIN" -L"$B/lib" -lshellfrag -Wl,-rpath,"$(cd "$B/lib" && pwd)" -lm 2> "$W/mpicc.err"; then
        if mpirun --allow-run-as-root --oversubscribe -np 2 "$MPIBIN" $ARGS --out "$W/mpi" \
             > "$W/mpi.json" 2> "$W/mpi.err"; then
            grep -q '"ranks":2' "$W/mpi.json" && ok "mpi: two ranks" || bad "mpi: $(cat "$W/mpi.json")"
            same "mpirun -np 2" "$W/mpi" "$W/mpi.json"
        else
            bad "mpirun -np 2 failed: $(tail -5 "$W/mpi.err")"
        fi
        # the MPI build without mpirun: a plain program (no MPI start-up), forked workers
        # work (an OpenMPI helper child once made the feeder wait forever)
        if env -u OMPI_COMM_WORLD_SIZE -u PMIX_RANK -u PMI_RANK -u PMI_SIZE -u PMI_FD \
             timeout 120 "$MPIBIN" $ARGS --workers 2 --out "$W/mpiw" > "$W/mpiw.json" 2> "$W/mpiw.err"; then
            grep -q '"ranks":1,"workers":2' "$W/mpiw.json" && ok "MPI build without mpirun: 2 workers" || bad "MPI build alone: $(cat "$W/mpiw.json")"
            same "MPI build without mpirun, 2 workers" "$W/mpiw" "$W/mpiw.json"
        else
            bad "MPI build without mpirun, --workers 2 failed or hung: $(tail -5 "$W/mpiw.err")"
        fi
    else
        bad "mpicc failed: $(cat "$W/mpicc.err")"
    fi
else
    echo "skip - MPI: mpicc/mpirun not installed (make deps installs openmpi-bin libopenmpi-dev)"
fi

# 4. kill -9 part-way (whole process group, workers included), then resume
command -v setsid > /dev/null 2>&1 || { echo "sweep_test: setsid missing"; exit 1; }
setsid $SWEEP $ARGS --out "$W/kill" --workers 2 > /dev/null 2>&1 &
pid=$!
i=0
while [ $i -lt 600 ]; do # at most 30 s
    n=$(ls "$W/kill" 2> /dev/null | grep -c '^res_v.*\.sfr$')
    [ "$n" -ge 4 ] && break
    sleep 0.05; i=$((i + 1))
done
kill -s KILL -- "-$pid" 2> /dev/null || kill -s KILL "$pid"
wait $pid 2> /dev/null
done_at_kill=$(ls "$W/kill" | grep -c '^res_v.*\.sfr$')
if [ "$done_at_kill" -lt 18 ]; then ok "killed with $done_at_kill of 18 results"
else echo "note - the sweep finished before the kill; resume still checked"; fi
$SWEEP $ARGS --out "$W/kill" --workers 2 > "$W/kill.json" 2> "$W/kill.err" || bad "resume failed: $(cat "$W/kill.err")"
ran=$(sed -n 's/.*"ran":\([0-9]*\).*/\1/p' "$W/kill.json")
[ "$ran" = $((18 - done_at_kill)) ] && ok "resume ran the $ran missing jobs" || bad "resume ran $ran jobs, $done_at_kill were done"
same "kill and resume" "$W/kill" "$W/kill.json"

# 5. a corrupted and a truncated result file are reported, set aside and recomputed
cp -r "$W/ref" "$W/bad"
f1=$W/bad/res_v0002_r0001.sfr; f2=$W/bad/res_v0004_r0000.sfr
printf 'XXXX' | dd of="$f1" bs=1 seek=200 conv=notrunc 2> /dev/null
head -c 100 "$W/ref/res_v0004_r0000.sfr" > "$f2"
$SWEEP $ARGS --out "$W/bad" > "$W/bad.json" 2> "$W/bad.err"
[ "$(grep -c 'corrupt result file' "$W/bad.err")" = 2 ] && ok "two corrupt files reported" || bad "corrupt files: $(cat "$W/bad.err")"
grep -q '"corrupt":2' "$W/bad.json" && grep -q '"ran":2,' "$W/bad.json" && ok "corrupt files counted and recomputed" || bad "corrupt: $(cat "$W/bad.json")"
[ -f "$f1.bad" ] && [ -f "$f2.bad" ] && ok "corrupt files kept as .bad" || bad "no .bad files"
same "after corruption" "$W/bad" "$W/bad.json"

# 6. another configuration in the same folder: refused, nothing changed
before=$(ls -l "$W/ref" | md5sum)
if $SWEEP $ARGS --eps-c 0.03 --out "$W/ref" > "$W/foreign.json" 2> "$W/foreign.err"; then
    bad "a foreign folder was accepted"
else
    grep -q 'another sweep' "$W/foreign.err" && ok "foreign result files refused" || bad "foreign: $(cat "$W/foreign.err")"
fi
[ "$before" = "$(ls -l "$W/ref" | md5sum)" ] && ok "foreign run left the folder unchanged" || bad "foreign run changed the folder"

# 7. --mesh (one saved mesh) refused: each realization builds its own from its seed
if $SWEEP $ARGS --mesh "$W/any.mesh" --out "$W/mesh" > "$W/mesh.json" 2> "$W/mesh.err"; then
    bad "sf-sweep accepted --mesh"
else
    grep -q 'one mesh per realization' "$W/mesh.err" && [ ! -s "$W/mesh.json" ] &&
        ok "--mesh refused" || bad "--mesh: $(cat "$W/mesh.err")"
fi

if [ $fails -ne 0 ]; then echo "sweep_test: $fails failure(s)"; exit 1; fi
echo "sweep_test: all passed"
