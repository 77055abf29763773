#!/bin/sh
# Image analysis benchmark: label and measure a generated 10,000 x 10,000 "shattered
# plate" (about 62,500 fragments) with sf_image_scan_file (streamed: the picture is never
# held) and with scipy.ndimage.label plus NumPy per-label sums on the same PGM.
# Targets: >= 3x faster than SciPy (label + sums), extra memory < 1 byte per pixel.
# Env: B (build dir, default build), SF_BENCH_IMAGE_SIDE (default 10000).
set -eu
B=${B:-build}
SIDE=${SF_BENCH_IMAGE_SIDE:-10000}
PY=${PYTHON:-/usr/bin/python3}
DIR="$B/bench"
IMG="$DIR/image_plate_$SIDE.pgm"
[ -f "$IMG" ] || "$DIR/image_gen" "$IMG" "$SIDE" "$SIDE" 40 > /dev/null
THR=128
ours=$("$DIR/image_scan" "$IMG" "$THR")
otsu=$("$DIR/image_scan" "$IMG" otsu)
peer=$("$PY" bench/image_scipy.py "$IMG" "$THR")
echo "contour-length and R_g accuracy on digital discs (documented in sf_image.h):"
"$DIR/image_perimeter"
echo "ours (threshold $THR): $ours"
echo "ours (Otsu, two passes): $otsu"
echo "scipy: $peer"
"$PY" - "$ours" "$otsu" "$peer" "$SIDE" <<'PYEOF'
import json, sys
o, ot, p, side = json.loads(sys.argv[1]), json.loads(sys.argv[2]), json.loads(sys.argv[3]), int(sys.argv[4])
px = side * side
if o["fragments"] != p["fragments"] or o["largest"] != p["largest"]:
    sys.exit("bench_image: fragment counts differ: ours %d/%g, scipy %d/%g"
             % (o["fragments"], o["largest"], p["fragments"], p["largest"]))
peer_core = p["label_s"] + p["sums_s"]
peer_all = peer_core + p["read_threshold_s"]
extra = (o["peak_rss_kb"] - o["start_rss_kb"]) * 1024.0 / px
print("fragments %d (both)" % o["fragments"])
print("speed: ours %.3f s (read + threshold + label + measure + fits) vs scipy label+sums %.3f s"
      " -> %.1fx (target >= 3x); vs scipy incl. read+threshold %.3f s -> %.1fx"
      % (o["wall_s"], peer_core, peer_core / o["wall_s"], peer_all, peer_all / o["wall_s"]))
print("Otsu (two passes over the file): %.3f s -> %.1fx vs scipy label+sums"
      % (ot["wall_s"], peer_core / ot["wall_s"]))
print("memory: ours peak RSS %.1f MB = %.4f bytes/pixel above start (target < 1); scipy peak %.0f MB = %.2f bytes/pixel"
      % (o["peak_rss_kb"] / 1024.0, extra, p["peak_rss_kb"] / 1024.0, p["peak_rss_kb"] * 1024.0 / px))
PYEOF
