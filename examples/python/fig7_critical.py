#!/usr/bin/env python3
"""Fig. 7 of the paper: M_max/M_tot (and the second largest) and <M> against the pressure
P0 and the impact energy E0, with insets against the distance to the critical point found
by the paper's method (x_c that makes the log-log plot straightest, sf_stats_fit_critical).
Reads the sweep written by sweep.py."""
import math
import os

from matplotlib.ticker import NullFormatter

from _gallery import parser, plt, save, shellfrag
from sweep import load_ensemble


def critical_point(means, loading):
    """x_c by the paper's method. Impact: <M> on both sides of its maximum, x_c searched
    between the neighbours of the maximum. Pressure: M_max/M_tot above P_c only (no
    fragments below), x_c searched between the last intact point and the first broken one."""
    xs = [d["control"] for d in means]
    mavg = [d["mavg"] for d in means]
    k = mavg.index(max(mavg))
    try:
        if loading == "impact":
            # strictly between the neighbours of the maximum: no point sits on x_c
            lo, hi = xs[max(0, k - 1)] * 1.001, xs[min(len(xs) - 1, k + 1)] * 0.999
            pts = [(x, y) for x, y in zip(xs, mavg) if y > 0]
            f = shellfrag.stats.fit_critical([p[0] for p in pts], [p[1] for p in pts], side="both",
                                             n_bootstrap=50, xc_lo=lo, xc_hi=hi)
        else:
            intact = [d["control"] for d in means if d["mmax_frac"] > 0.9]  # (nearly) whole shells
            lo = max(intact) if intact else 0.5 * xs[0]
            pts = [(d["control"], d["mmax_frac"]) for d in means if d["control"] > lo]
            f = shellfrag.stats.fit_critical([p[0] for p in pts], [p[1] for p in pts], side="above",
                                             n_bootstrap=50, xc_lo=lo, xc_hi=pts[0][0] * (1 - 1e-9))
        return f["xc"], f
    except (shellfrag.ShellfragError, IndexError) as e:  # too few points: the maximum of <M>
        print("%s: critical fit failed (%s); x_c = the maximum of <M>" % (loading, e))
        return xs[k], None


def panel(ax, means, xc, key, label, loading, symbol, second=None):
    x = [d["control"] for d in means]
    ax.errorbar(x, [d[key] for d in means], [d[key + "_err"] for d in means], fmt="o-", ms=4,
                label=label)
    if second:
        ax.errorbar(x, [d[second] for d in means], [d[second + "_err"] for d in means], fmt="s--",
                    ms=3, label="second largest")
    ax.axvline(xc, color="grey", lw=0.8, ls=":")
    ax.set_xscale("log")
    ax.set_xlabel(symbol)
    ax.legend(fontsize=7, loc="upper right" if key == "mmax_frac" else "upper left")
    ins = ax.inset_axes([0.08, 0.12, 0.36, 0.36] if key == "mmax_frac" else [0.60, 0.50, 0.36, 0.36])
    for side, mark in ((1, "^"), (-1, "v")):
        pts = [(abs(d["control"] - xc), d[key]) for d in means
               if (d["control"] - xc) * side > 1e-3 * xc and d[key] > 0]
        if pts:
            ins.loglog([p[0] for p in pts], [p[1] for p in pts], mark, ms=3,
                       label="above" if side > 0 else "below")
    above = [(abs(d["control"] - xc), d[key]) for d in means if d["control"] > xc * 1.001 and d[key] > 0]
    if len(above) >= 3:  # the power law above x_c, fitted on the distances shown
        f = shellfrag.stats.fit_loglog([q[0] for q in above], [q[1] for q in above])
        xs = [min(q[0] for q in above), max(q[0] for q in above)]
        ins.loglog(xs, [math.exp(f["intercept"]) * v ** f["slope"] for v in xs], "k-", lw=0.7)
        ins.text(0.95, 0.88, "slope %.2f" % f["slope"], transform=ins.transAxes, fontsize=6, ha="right")
    ins.set_xlabel(r"$|%s - %s_c|$" % (symbol.strip("$"), symbol.strip("$")[0]), fontsize=6)
    ins.tick_params(labelsize=5)
    ins.xaxis.set_minor_formatter(NullFormatter())
    if loading == "impact":
        ins.legend(fontsize=5, loc="lower left")


def main():
    p = parser(__doc__)
    p.add_argument("--data", default=os.path.join("build", "figures", "sweep"))
    a = p.parse_args()
    fig, axes = plt.subplots(2, 2, figsize=(9, 7))
    for col, (loading, symbol) in enumerate((("pressure", "$P_0$"), ("impact", "$E_0$"))):
        ens, data, lib_fit = load_ensemble(a.data, loading, analyse=True)
        means = ens.means()
        xc, fit = critical_point(means, loading)
        panel(axes[0][col], means, xc, "mmax_frac", r"$M_{max}/M_{tot}$", loading, symbol, "m2nd_frac")
        panel(axes[1][col], means, xc, "mavg", r"$\langle M \rangle = M_2/M_1$", loading, symbol)
        name = "P_c" if loading == "pressure" else "E_c"
        axes[0][col].set_title("%s: %s = %.4g, N = %d, %d realizations" % (
            loading, name, xc, data["nodes"], data["loads"][loading].get("realizations", data["realizations"])), fontsize=9)
        if fit:
            print("%s: x_c = %.4g +- %.2g, exponents above %.3f below %.3f (%s)" % (
                loading, fit["xc"], fit["xc_err"], fit["exponent_above"], fit["exponent_below"],
                "<M>" if loading == "impact" else "M_max/M_tot"))
        print("%s, sf_sweep_analyse: x_c = %.4g +- %.2g, alpha_mmax %.3f beta_mmax %.3f gamma_mavg %.3f"
              " delta_collapse %.3f" % (loading, lib_fit["xc"], lib_fit["xc_err"], lib_fit["alpha_mmax"],
                                        lib_fit["beta_mmax"], lib_fit["gamma_mavg"], lib_fit["delta_collapse"]))
    fig.tight_layout()
    save(fig, a.out, "fig7_critical.png")


if __name__ == "__main__":
    main()
