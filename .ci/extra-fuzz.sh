#!/usr/bin/env bash
# CI extra stage: libFuzzer + ASan + UBSan on every file reader of the library (PGM/PBM,
# PNG, mesh, simulation checkpoint), each for about FUZZ_SECONDS (default 60) on its seed
# corpus in tests/data/fuzz-<reader>/. Fails on any crash, leak, UB or invariant break.
# The library sources are compiled directly (no Makefile), into build-fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
SECS=${FUZZ_SECONDS:-60}
OUT=build-fuzz
CC=${FUZZ_CC:-clang}
mkdir -p "$OUT/obj"
PKGS="gsl qhull_r libpng"
SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
CFLAGS="-std=c11 -g -O1 -fopenmp -ffp-contract=off -DSF_BUILDING -D_POSIX_C_SOURCE=200809L \
  -D_DEFAULT_SOURCE -Iinclude -Ilibshellfrag $(pkg-config --cflags $PKGS)"
LIBS="$(pkg-config --libs $PKGS) -lm"

echo "fuzz: compiling the library with $CC ($SAN)"
objs=()
for src in libshellfrag/*.c; do
  obj="$OUT/obj/$(basename "${src%.c}").o"
  $CC $CFLAGS $SAN -fsanitize=fuzzer-no-link -c "$src" -o "$obj"
  objs+=("$obj")
done

# Seed corpora are committed; regenerate any that are missing with the library itself.
if ! ls tests/data/fuzz-pgm tests/data/fuzz-png tests/data/fuzz-mesh tests/data/fuzz-checkpoint >/dev/null 2>&1; then
  $CC $CFLAGS $SAN tests/fuzz_seeds.c "${objs[@]}" -o "$OUT/fuzz_seeds" $LIBS
  "$OUT/fuzz_seeds" tests/data
fi

status=0
for reader in pgm png mesh checkpoint; do
  bin="$OUT/fuzz_$reader"
  $CC $CFLAGS $SAN -fsanitize=fuzzer -Itests "tests/fuzz_$reader.c" "${objs[@]}" -o "$bin" $LIBS
  corpus="$OUT/corpus-$reader"
  rm -rf "$corpus" && mkdir -p "$corpus"   # new units go here, never into the repo
  echo "fuzz: $reader for ${SECS}s on tests/data/fuzz-$reader"
  if ! ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      "$bin" -max_total_time="$SECS" -max_len=65536 -timeout=20 -rss_limit_mb=2048 \
      -artifact_prefix="$OUT/crash-$reader-" -print_final_stats=1 \
      "$corpus" "tests/data/fuzz-$reader" > "$OUT/fuzz-$reader.log" 2>&1; then
    echo "fuzz: $reader FAILED (artifacts: $OUT/crash-$reader-*)"
    tail -n 60 "$OUT/fuzz-$reader.log"
    status=1
  else
    grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$OUT/fuzz-$reader.log" | tr '\n' ' '
    echo
  fi
done
[ "$status" -eq 0 ] && echo "fuzz: all readers survived"
exit "$status"
