#!/bin/sh
# Install into a staging tree and build every example against it with pkg-config only
# (catches headers that were never installed), then run one of them.
set -eu
stage=$(mktemp -d)
make install PREFIX=/usr/local DESTDIR="$stage" >/dev/null
export PKG_CONFIG_PATH="$stage/usr/local/lib/pkgconfig"
export PKG_CONFIG_SYSROOT_DIR="$stage"
mkdir -p "$stage/consumer"
for src in examples/*.c; do
  name=$(basename "$src" .c)
  cc -std=c99 -pedantic -Wall -Werror -D_POSIX_C_SOURCE=200809L "$src" -o "$stage/consumer/$name" \
     $(pkg-config --cflags --libs shellfrag) -lm
done
printf '#include <shellfrag.h>\nint main(void){return sf_version_number()==SF_VERSION_NUMBER?0:1;}\n' > "$stage/consumer/v.cpp"
g++ -std=c++11 "$stage/consumer/v.cpp" -o "$stage/consumer/v_cpp" $(pkg-config --cflags --libs shellfrag)
LD_LIBRARY_PATH="$stage/usr/local/lib" "$stage/consumer/v_cpp"
echo "consumer: $(ls "$stage/consumer" | wc -l) programs built against the installed tree"
make uninstall PREFIX=/usr/local DESTDIR="$stage" >/dev/null
left=$(find "$stage/usr/local" -type f | wc -l)
[ "$left" -eq 0 ] || { echo "uninstall left $left files"; exit 1; }
rm -rf "$stage"
