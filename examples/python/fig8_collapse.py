#!/usr/bin/env python3
"""Fig. 8 of the paper: the fragment mass distribution F(m) of the impact and pressure runs
at several E0 and P0, and its data collapse F(m) <M>^delta against m/<M> above the critical point, with delta
fitted by sf_stats_fit_collapse (the paper: delta = 1.6 +- 0.03). Reads sweep.py's output."""
import os

from _gallery import parser, plt, save, shellfrag
from fig7_critical import critical_point
from sweep import load_ensemble


def row(ax1, ax2, ens, loading, data):
    means = ens.means()
    xc, _ = critical_point(means, loading)
    # collapse the curves past the maximum of <M> (in a finite system the transition is
    # smeared over x_c .. the maximum; the scaling form holds beyond it)
    mavgs = [d["mavg"] for d in means]
    x_from = max(xc, means[mavgs.index(max(mavgs))]["control"])
    curves, mavg, colours = [], [], []
    cmap = plt.get_cmap("viridis")
    name = "E0" if loading == "impact" else "P0"
    for i, d in enumerate(means):
        h = ens.histogram(d["control"], base=2.0)
        pts = [(c, y) for c, y in zip(list(h["center"]), list(h["density"])) if y > 0]
        if not pts:
            continue
        m, F = zip(*pts)
        colour = cmap(i / max(1, len(means) - 1))
        ax1.loglog(m, F, "o-", ms=3, lw=0.8, color=colour,
                   label="%s = %.3g%s" % (name, d["control"], "" if d["control"] > xc else " (< x_c)"))
        if d["control"] >= x_from and d["mavg"] > 0:
            curves.append((m, F))
            mavg.append(d["mavg"])
            colours.append(colour)
    ax1.set_xlabel("m")
    ax1.set_ylabel("F(m)")
    ax1.legend(fontsize=5, ncol=2)
    ax1.set_title("%s, N = %d, %d realizations" % (loading, data["nodes"], data["loads"][loading].get("realizations", data["realizations"])), fontsize=9)
    if len(curves) >= 2:
        fit = shellfrag.stats.fit_collapse(curves, mavg)
        for (xs, ys), colour in zip(fit["scaled"], colours):
            ax2.loglog(list(xs), list(ys), "o-", ms=3, lw=0.8, color=colour)
        ax2.set_title(r"%s, collapse for $%s_0 \geq$ %.3g: $\delta$ = %.2f $\pm$ %.2f" % (
            loading, name[0], x_from, fit["delta"], fit["delta_err"]), fontsize=9)
        print("%s: delta_collapse = %.3f +- %.3f over %d curves" % (loading, fit["delta"], fit["delta_err"],
                                                                   len(curves)))
    else:
        ax2.set_title("fewer than two curves above x_c: no collapse", fontsize=9)
    ax2.set_xlabel(r"$m / \langle M \rangle$")
    ax2.set_ylabel(r"$F(m)\,\langle M \rangle^{\delta}$")


def main():
    p = parser(__doc__)
    p.add_argument("--data", default=os.path.join("build", "figures", "sweep"))
    a = p.parse_args()
    fig, axes = plt.subplots(2, 2, figsize=(9, 7.4))
    for k, loading in enumerate(("impact", "pressure")):
        ens, data = load_ensemble(a.data, loading)
        row(axes[k][0], axes[k][1], ens, loading, data)
    fig.tight_layout()
    save(fig, a.out, "fig8_collapse.png")


if __name__ == "__main__":
    main()
