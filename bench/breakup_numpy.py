"""Vectorised NumPy peer of the binary break-up model (perf-anchors section 4).

Each generation every active rectangle breaks with probability p into two equal
halves; side a is cut with probability a / (a + b), otherwise side b; otherwise it
becomes final. Start: M0 rectangles, mass uniform in (0, 1], aspect ratio r. After G
generations the active ones are final. float64 sides, float32 random draws, np.repeat
for the two halves. Timed: the generation loop plus concatenating the final arrays.
Prints one JSON line: fragments, wall_s, fragments_per_s, tau, peak_rss_mb.
"""
import argparse
import json
import resource
import time

import numpy as np


def run(m0_count, r, p, generations, seed):
    rng = np.random.default_rng(seed)
    m = 1.0 - rng.random(m0_count)  # (0, 1]
    a = np.sqrt(m * r)
    b = np.sqrt(m / r)
    fa, fb = [], []
    for _ in range(generations):
        brk = rng.random(a.size, dtype=np.float32) < p
        fa.append(a[~brk])
        fb.append(b[~brk])
        a, b = a[brk], b[brk]
        cut_a = rng.random(a.size, dtype=np.float32) < a / (a + b)
        a = np.where(cut_a, 0.5 * a, a)
        b = np.where(cut_a, b, 0.5 * b)
        a = np.repeat(a, 2)
        b = np.repeat(b, 2)
    fa.append(a)
    fb.append(b)
    return np.concatenate(fa), np.concatenate(fb)


def tau_fit(mass, lo=2.0**-26, hi=2.0**-4):
    edges = 2.0 ** np.arange(-60, 1)
    counts, _ = np.histogram(mass, bins=edges)
    centres = np.sqrt(edges[1:] * edges[:-1])
    sel = (centres >= lo) & (centres <= hi) & (counts > 0)
    x = np.log(centres[sel])
    y = np.log(counts[sel] / np.diff(edges)[sel])
    return -np.polyfit(x, y, 1, w=np.sqrt(counts[sel]))[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--initial", type=int, default=3000)
    ap.add_argument("--r", type=float, default=20.0)
    ap.add_argument("--p", type=float, default=2.0**-0.65)
    ap.add_argument("--generations", type=int, default=30)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args()
    best = None
    for rep in range(args.reps):
        t0 = time.perf_counter()
        a, b = run(args.initial, args.r, args.p, args.generations, args.seed + rep)
        dt = time.perf_counter() - t0
        if best is None or dt < best[0]:
            best = (dt, a.size, tau_fit(a * b))
        del a, b
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps({"impl": "numpy", "fragments": int(best[1]), "wall_s": best[0],
                      "fragments_per_s": best[1] / best[0], "tau": best[2],
                      "peak_rss_mb": peak}))


if __name__ == "__main__":
    main()
