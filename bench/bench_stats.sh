#!/bin/sh
# Fragments of 10^6 nodes and MLE power-law fit of 10^6 values: libshellfrag against a
# numpy/scipy peer (bench/stats_peer.py). Targets: fragments well under 1 s, MLE < 2 s.
set -e
B=${B:-build}
SIDE=${SIDE:-1000}
NS=${NS:-1000000}
c=$("$B/bench/stats_bench" "$SIDE" "$NS")
p=$(/usr/bin/python3 bench/stats_peer.py "$SIDE" "$NS")
echo "libshellfrag: $c"
echo "numpy/scipy : $p"
/usr/bin/python3 - "$c" "$p" <<'PY'
import json, sys
c, p = json.loads(sys.argv[1]), json.loads(sys.argv[2])
print("fragments: %d nodes, %d edges, %.3f s (target < 1 s: %s); peer %.3f s, ratio peer/C %.1f"
      % (c["nodes"], c["edges"], c["frags_s"], "met" if c["frags_s"] < 1 else "NOT met",
         p["frags_s"], p["frags_s"] / c["frags_s"]))
print("MLE x_min scan: %d samples, %d candidates, %.3f s (target < 2 s: %s); peer (%d candidates, "
      "coarse pass only) %.3f s, ratio peer/C %.1f"
      % (c["samples"], c["candidates"], c["mle_s"], "met" if c["mle_s"] < 2 else "NOT met",
         p["candidates"], p["mle_s"], p["mle_s"] / c["mle_s"]))
PY
