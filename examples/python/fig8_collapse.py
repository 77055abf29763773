#!/usr/bin/env python3
"""Fig. 8 of the paper: the fragment mass distribution F(m) of the impact runs at several
E0, and its data collapse F(m) <M>^delta against m/<M> above the critical point, with delta
fitted by sf_stats_fit_collapse (the paper: delta = 1.6 +- 0.03). Reads sweep.py's output."""
import json
import os

from _gallery import parser, plt, save, shellfrag
from fig7_critical import critical_point, ensemble


def main():
    p = parser(__doc__)
    p.add_argument("--data", default=os.path.join("build", "figures", "sweep.json"))
    p.add_argument("--loading", default="impact", choices=("impact", "pressure"))
    a = p.parse_args()
    with open(a.data) as f:
        data = json.load(f)
    ens = ensemble(data["runs"], a.loading)
    means = ens.means()
    xc, _ = critical_point(means, a.loading)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 4))
    curves, mavg, labels = [], [], []
    cmap = plt.get_cmap("viridis")
    for i, d in enumerate(means):
        h = ens.histogram(d["control"], base=2.0)
        m, F = zip(*[(c, y) for c, y in zip(list(h["center"]), list(h["density"])) if y > 0])
        colour = cmap(i / max(1, len(means) - 1))
        ax1.loglog(m, F, "o-", ms=3, lw=0.8, color=colour,
                   label="%s = %.3g%s" % ("E0" if a.loading == "impact" else "P0", d["control"],
                                          "" if d["control"] > xc else " (< x_c)"))
        if d["control"] > xc and d["mavg"] > 0:
            curves.append((m, F))
            mavg.append(d["mavg"])
            labels.append(colour)
    ax1.set_xlabel("m")
    ax1.set_ylabel("F(m)")
    ax1.legend(fontsize=6)
    ax1.set_title("%s, N = %d, %d realizations" % (a.loading, data["nodes"], data["realizations"]),
                  fontsize=9)
    if len(curves) >= 2:
        fit = shellfrag.stats.fit_collapse(curves, mavg)
        for (xs, ys), colour in zip(fit["scaled"], labels):
            ax2.loglog(list(xs), list(ys), "o-", ms=3, lw=0.8, color=colour)
        ax2.set_title(r"collapse above $x_c$: $\delta$ = %.2f $\pm$ %.2f" % (fit["delta"], fit["delta_err"]),
                      fontsize=9)
        print("delta_collapse = %.3f +- %.3f over %d curves" % (fit["delta"], fit["delta_err"], len(curves)))
    else:
        ax2.set_title("fewer than two curves above x_c: no collapse", fontsize=9)
    ax2.set_xlabel(r"$m / \langle M \rangle$")
    ax2.set_ylabel(r"$F(m)\,\langle M \rangle^{\delta}$")
    fig.tight_layout()
    save(fig, a.out, "fig8_collapse.png")


if __name__ == "__main__":
    main()
