#!/usr/bin/env python3
"""Fig. 3/5 of the paper from the binary break-up model: <m> against R_g for initial aspect
ratios r = 1, 20, 1000, and f(S). Guides: alpha = 2 (isotropic fragments) and
alpha = 1.5 (glass, r ~ 20)."""
import math

from _gallery import parser, plt, positive, save, shellfrag


def main():
    p = parser(__doc__)
    p.add_argument("--n-initial", type=int, default=3000, help="initial rectangles (paper: ~1e4)")
    p.add_argument("--p", type=float, default=2 ** -0.65, help="break probability (tau = 2 + log2 p)")
    p.add_argument("--generations", type=int, default=30)
    a = p.parse_args()
    if a.paper:
        a.n_initial = 20000
    fig, (ax, inset) = plt.subplots(1, 2, figsize=(10, 4.4))
    summary = []
    for r, colour in ((1, "tab:blue"), (20, "tab:orange"), (1000, "tab:green")):
        with shellfrag.Breakup(p=a.p, aspect_ratio=r, n_initial=a.n_initial,
                               generations=a.generations, mode="stream", seed=1) as b:
            res = b.run().results()
            mm, fs = b.table("mean_mass"), b.table("s")
        x, y = positive(mm["center"], mm["mean"])
        # alpha of the large fragments (the crossover the paper discusses): top 2 decades
        big = shellfrag.stats.fit_loglog(x, y, xmin=x[-1] / 100.0)
        ax.loglog(x, y, "o", ms=3, color=colour,
                  label="r = %g: alpha = %.2f (small), %.2f (large)" % (r, res["alpha_shape"], big["slope"]))
        xs, ys = positive(fs["center"], fs["density"])
        inset.loglog(xs, ys, "o-", ms=3, color=colour, lw=1,
                     label="r = %g: beta = %.2f (S in 2..30), %.2f (S in 100..1000)" % (
                         r, res["beta_small_s"], res["beta_large_s"]))
        summary.append((r, res["tau"], res["tau_theory"], res["alpha_shape"], big["slope"], res["beta_small_s"],
                        res["beta_large_s"]))
    # guide lines above the curves' upper end
    x0, y0 = x[-1] / 10, y[-1] / 10
    for alpha, style in ((2.0, "k--"), (1.5, "k:")):
        xs_ = [x0 / 100, x0]
        ax.loglog(xs_, [y0 * 30 * (v / x0) ** alpha for v in xs_], style, lw=0.8,
                  label="slope %.1f" % alpha)
    ax.set_xlabel("$R_g$")
    ax.set_ylabel(r"$\langle m \rangle$")
    ax.set_title("Binary break-up model, p = %.3f (tau = %.2f)" % (a.p, 2 + math.log2(a.p)), fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    inset.set_xlabel("S")
    inset.set_ylabel("f(S)")
    inset.set_title("shape factor S = R_g A / m (paper: beta = 3.8 +- 0.3; beta -> tau)", fontsize=9)
    inset.legend(fontsize=7)
    fig.tight_layout()
    save(fig, a.out, "fig5_breakup.png")
    for row in summary:
        print("r=%g tau=%.3f (theory %.3f) alpha_shape=%.3f (large R_g: %.3f) beta_small_s=%.3f beta_large_s=%.3f" % row)


if __name__ == "__main__":
    main()
