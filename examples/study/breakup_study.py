#!/usr/bin/env python3
"""The binary break-up model against the paper (section 3.1, Fig. 5): tau = 2 + ln p/ln 2
over a range of p; alpha (<m> ~ R_g^alpha) for r = 1, 20, 1000, globally and as the local
slope per decade of R_g; beta of f(S) ~ S^-beta in its two regimes. Writes
DATA/breakup.json and DATA/breakup.md (tables of docs/reproduction.md).

  breakup_study.py [--data DIR] [--n-initial N]"""
import argparse
import json
import math
import os

import shellfrag


def local_slopes(x, y, decade=1.0):
    """Least-squares slope of ln y against ln x over windows of `decade` decades, one
    window starting at each point: [(x_lo, x_hi, slope)]."""
    pts = [(math.log(a), math.log(b)) for a, b in zip(x, y) if a > 0 and b > 0]
    out = []
    for i, (u0, _) in enumerate(pts):
        w = [p for p in pts[i:] if p[0] <= u0 + decade * math.log(10)]
        if len(w) < 4 or w[-1][0] < u0 + 0.9 * decade * math.log(10):
            continue
        mu, mv = sum(p[0] for p in w) / len(w), sum(p[1] for p in w) / len(w)
        s = sum((p[0] - mu) * (p[1] - mv) for p in w) / sum((p[0] - mu) ** 2 for p in w)
        out.append((math.exp(w[0][0]), math.exp(w[-1][0]), s))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=os.path.join("build", "study"))
    ap.add_argument("--n-initial", type=int, default=3000)
    a = ap.parse_args()
    os.makedirs(a.data, exist_ok=True)
    res = {"tau": [], "shape": []}
    md = ["| p | tau (measured) | 2 + ln p / ln 2 | fragments |", "|---|---|---|---|"]
    for p in (0.5, 0.55, 0.6, 0.64, 0.7, 0.75):
        with shellfrag.Breakup(p=p, aspect_ratio=1, n_initial=a.n_initial, mode="stream", seed=1) as b:
            r = b.run().results()
        res["tau"].append({"p": p, "tau": r["tau"], "tau_err": r["tau_err"], "theory": r["tau_theory"],
                           "fragments": r["n_fragments"]})
        md.append("| %.2f | %.4f ± %.4f | %.4f | %d |" % (p, r["tau"], r["tau_err"], r["tau_theory"],
                                                         r["n_fragments"]))
    md += ["", "| r | alpha (library window) | alpha, top two decades of R_g | local alpha per "
           "decade of R_g, small to large (R_g window) | beta, S in 2..30 | beta, S in 100..1000 "
           "| tau |", "|---|---|---|---|---|---|---|"]
    for ratio in (1, 20, 1000):
        with shellfrag.Breakup(p=0.64, aspect_ratio=ratio, n_initial=a.n_initial, mode="stream",
                               seed=1) as b:
            r = b.run().results()
            mm = b.table("mean_mass")
        sl = local_slopes(mm["center"], mm["mean"])
        # the large fragments (the crossover the paper discusses): the top two decades
        # of R_g, as the gallery's Fig. 5
        pts = [(x, y) for x, y in zip(mm["center"], mm["mean"]) if y == y and y > 0]
        top = shellfrag.stats.fit_loglog([q[0] for q in pts], [q[1] for q in pts],
                                         xmin=pts[-1][0] / 100.0)
        res["shape"].append({"r": ratio, "alpha": r["alpha_shape"], "alpha_err": r["alpha_shape_err"],
                             "local": sl, "alpha_top2": top["slope"],
                             "alpha_top2_err": top["slope_err"], "beta_small_s": r["beta_small_s"],
                             "beta_large_s": r["beta_large_s"], "tau": r["tau"]})
        picks = sl[::max(1, len(sl) // 6)] + sl[-1:] if sl else []
        md.append("| %g | %.3f ± %.3f | %.3f ± %.3f | %s | %s | %s | %.3f |" % (
            ratio, r["alpha_shape"], r["alpha_shape_err"], top["slope"], top["slope_err"],
            ", ".join("%.2f (%.2g-%.2g)" % (s, lo, hi) for lo, hi, s in picks),
            "%.2f" % r["beta_small_s"] if r["beta_small_s"] == r["beta_small_s"] else "-",
            "%.2f" % r["beta_large_s"] if r["beta_large_s"] == r["beta_large_s"] else "-", r["tau"]))
    with open(os.path.join(a.data, "breakup.json"), "w") as f:
        json.dump(res, f, indent=1)
    with open(os.path.join(a.data, "breakup.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
