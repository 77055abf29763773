"""Peer for bench_stats.sh: the same two jobs with numpy/scipy.
1) connected components (scipy.sparse.csgraph) plus fragment masses and R_g of a
   side x side triangular lattice with 70% of edges broken;
2) continuous power-law MLE with an x_min scan over the same number of quantile-spaced
   candidates (KS distance vectorised per candidate), as the C code's coarse pass.
Prints one JSON line."""
import json, sys, time
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

side = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
ns = int(sys.argv[2]) if len(sys.argv) > 2 else 1000000
rng = np.random.default_rng(1)
n = side * side
idx = np.arange(n).reshape(side, side)  # [j, i]
a = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel(), idx[:-1, 1:].ravel()])
b = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel(), idx[1:, :-1].ravel()])
jj, ii = np.divmod(np.arange(n), side)
x = ii + 0.5 * jj
y = 0.8660254037844386 * jj
m = np.ones(n)
keep = rng.random(a.size) >= 0.7
t0 = time.perf_counter()
g = coo_matrix((np.ones(keep.sum()), (a[keep], b[keep])), shape=(n, n))
k, lab = connected_components(g, directed=False)
M = np.bincount(lab, m)
cx = np.bincount(lab, m * x) / M
cy = np.bincount(lab, m * y) / M
rg = np.sqrt(np.bincount(lab, m * ((x - cx[lab]) ** 2 + (y - cy[lab]) ** 2)) / M)
order = np.lexsort((np.arange(k), -M))
t_frags = time.perf_counter() - t0

s = (1.0 - rng.random(ns)) ** (-2.0)
t0 = time.perf_counter()
xs = np.sort(s)
lx = np.log(xs)
suffix = np.cumsum(lx[::-1])[::-1]
cand = np.unique(np.linspace(0, ns - 50, 50).astype(int))
best = (np.inf, None, None)
for i in cand:
    nt = ns - i
    tau = 1 + nt / (suffix[i] - nt * lx[i])
    P = -np.expm1((1 - tau) * (lx[i:] - lx[i]))
    e = np.arange(nt) / nt
    ks = max(np.abs(P - e).max(), np.abs(e + 1 / nt - P).max())
    if ks < best[0]:
        best = (ks, tau, xs[i])
t_mle = time.perf_counter() - t0
print(json.dumps({"fragments": int(k), "frags_s": round(t_frags, 4), "mle_s": round(t_mle, 4),
                  "tau": round(float(best[1]), 5), "candidates": int(cand.size)}))
