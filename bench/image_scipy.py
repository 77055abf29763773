"""SciPy peer of bench_image.sh: scipy.ndimage.label (8-connectivity) plus per-label sums
in NumPy (bincount of pixel count, x, y, x^2, y^2), on the same PGM and threshold.
The sums run over blocks of rows so that the peer does not need 5 full-size arrays.
Prints one JSON line: read/threshold time, label time, sums time, peak RSS.
usage: image_scipy.py IMAGE.pgm THRESHOLD"""
import json
import resource
import sys
import time

import numpy as np
from scipy import ndimage


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    # header: magic, width, height, maxval, one whitespace (no comments in our files)
    parts, pos = [], 0
    while len(parts) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        parts.append(data[start:pos])
    pos += 1
    w, h = int(parts[1]), int(parts[2])
    return np.frombuffer(data, dtype=np.uint8, count=w * h, offset=pos).reshape(h, w)


def main():
    path, thr = sys.argv[1], int(sys.argv[2])
    t0 = time.perf_counter()
    img = read_pgm(path)
    fg = img <= thr
    t1 = time.perf_counter()
    lab, n = ndimage.label(fg, structure=np.ones((3, 3), dtype=bool))
    t2 = time.perf_counter()
    h, w = lab.shape
    cnt = np.zeros(n + 1)
    sx = np.zeros(n + 1)
    sy = np.zeros(n + 1)
    sxx = np.zeros(n + 1)
    syy = np.zeros(n + 1)
    xs = np.arange(w, dtype=np.float64)
    block = 256
    for y0 in range(0, h, block):
        lb = lab[y0:y0 + block].ravel()
        rows = lab[y0:y0 + block].shape[0]
        x = np.tile(xs, rows)
        y = np.repeat(np.arange(y0, y0 + rows, dtype=np.float64), w)
        cnt += np.bincount(lb, minlength=n + 1)
        sx += np.bincount(lb, weights=x, minlength=n + 1)
        sy += np.bincount(lb, weights=y, minlength=n + 1)
        sxx += np.bincount(lb, weights=x * x, minlength=n + 1)
        syy += np.bincount(lb, weights=y * y, minlength=n + 1)
    m = cnt[1:]
    rg = np.sqrt((sxx[1:] / m - (sx[1:] / m) ** 2) + (syy[1:] / m - (sy[1:] / m) ** 2))
    t3 = time.perf_counter()
    print(json.dumps({"fragments": int(n), "largest": float(m.max()) if n else 0.0,
                      "rg_mean": float(rg.mean()) if n else 0.0,
                      "read_threshold_s": round(t1 - t0, 4), "label_s": round(t2 - t1, 4),
                      "sums_s": round(t3 - t2, 4),
                      "peak_rss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))


if __name__ == "__main__":
    main()
