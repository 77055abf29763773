/*
 * Critical point by linearity (the paper's method): for a trial x_c, fit ln y against
 * ln|x - x_c| by weighted least squares (one line per side); the x_c that minimises the
 * residual sum per degree of freedom wins. Grid scan of the bracket, then golden section
 * between the neighbours of the best grid point. Errors by bootstrap.
 */
#include <stdlib.h>

#include "sf_stats_internal.h"

typedef struct crit_eval {
    double chi2_dof, expo_above, expo_below;
    size_t n_above, n_below;
} crit_eval;

/* Weighted line through the points of one side; returns the residual sum. */
static int side_fit(const double *x, const double *ly, const double *w, size_t n, double xc,
                    int sign, double *slope, double *rss, size_t *used)
{
    double sw = 0, sx = 0, sy = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        double d = sign > 0 ? x[i] - xc : xc - x[i];
        if (!(d > 0)) continue;
        double lx = log(d);
        sw += w[i];
        sx += w[i] * lx;
        sy += w[i] * ly[i];
        k++;
    }
    *used = k;
    if (k < 3) return -1;
    double mx = sx / sw, my = sy / sw, sxx = 0, sxy = 0, syy = 0;
    for (size_t i = 0; i < n; i++) {
        double d = sign > 0 ? x[i] - xc : xc - x[i];
        if (!(d > 0)) continue;
        double dx = log(d) - mx, dy = ly[i] - my;
        sxx += w[i] * dx * dx;
        sxy += w[i] * dx * dy;
        syy += w[i] * dy * dy;
    }
    if (!(sxx > 0)) return -1;
    *slope = sxy / sxx;
    *rss = syy - *slope * sxy;
    if (*rss < 0) *rss = 0;
    return 0;
}

static double evaluate(const double *x, const double *ly, const double *w, size_t n, double xc,
                       int side, crit_eval *e)
{
    double rss = 0, s, r;
    size_t used, dof_used = 0;
    int lines = 0;
    memset(e, 0, sizeof *e);
    if (side >= 0) {
        if (side_fit(x, ly, w, n, xc, +1, &s, &r, &used)) return INFINITY;
        e->expo_above = -s;
        e->n_above = used;
        rss += r;
        dof_used += used;
        lines++;
    }
    if (side <= 0) {
        if (side_fit(x, ly, w, n, xc, -1, &s, &r, &used)) return INFINITY;
        e->expo_below = -s;
        e->n_below = used;
        rss += r;
        dof_used += used;
        lines++;
    }
    double dof = (double)dof_used - 2.0 * lines - 1.0;
    e->chi2_dof = rss / (dof > 0 ? dof : 1.0);
    return e->chi2_dof;
}

static int minimise(const double *x, const double *ly, const double *w, size_t n, double lo,
                    double hi, int side, double *xc_out, crit_eval *best)
{
    enum { GRID = 400 };
    double h = (hi - lo) / GRID, fbest = INFINITY, xbest = lo;
    for (int k = 0; k <= GRID; k++) {
        double xc = lo + h * k;
        crit_eval e;
        double f = evaluate(x, ly, w, n, xc, side, &e);
        if (f < fbest) { fbest = f; xbest = xc; }
    }
    if (!sf__finite(fbest)) return -1;
    double a = xbest - h > lo ? xbest - h : lo, b = xbest + h < hi ? xbest + h : hi;
    double g = 0.6180339887498949, c = b - g * (b - a), d = a + g * (b - a);
    crit_eval ec, ed;
    double fc = evaluate(x, ly, w, n, c, side, &ec), fd = evaluate(x, ly, w, n, d, side, &ed);
    for (int it = 0; it < 80 && b - a > 1e-13 * (fabs(a) + fabs(b) + 1e-300); it++) {
        if (fc < fd) { b = d; d = c; fd = fc; c = b - g * (b - a); fc = evaluate(x, ly, w, n, c, side, &ec); }
        else { a = c; c = d; fc = fd; d = a + g * (b - a); fd = evaluate(x, ly, w, n, d, side, &ed); }
    }
    double xm = 0.5 * (a + b);
    crit_eval em;
    double fm = evaluate(x, ly, w, n, xm, side, &em);
    if (fm <= fbest) { *xc_out = xm; *best = em; }
    else { *xc_out = xbest; evaluate(x, ly, w, n, xbest, side, best); }
    return 0;
}

int sf_stats_fit_critical(const double *x, const double *y, const double *sigma, size_t n,
                          const sf_critical_options *opts, sf_critical_fit *fit)
{
    if (!x || !y || !fit)
        return sf__fail(NULL, SF_EINVAL, "sf_stats_fit_critical: NULL %s",
                        !x ? "x" : !y ? "y" : "fit");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_critical_fit");
    if (rc) return rc;
    sf_critical_options o;
    if ((rc = sf__critical_options_load(&o, opts))) return rc;
    if (n < 3) return sf__fail(NULL, SF_EINVAL, "n=%zu points, need >= 3 per side", n);
    double xmin = INFINITY, xmax = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (!sf__finite(x[i]) || !sf__finite(y[i]) || !(y[i] > 0))
            return sf__fail(NULL, SF_EINVAL, "point %zu (x=%g, y=%g), need finite x and y > 0", i,
                            x[i], y[i]);
        if (sigma && (!(sigma[i] > 0) || !sf__finite(sigma[i])))
            return sf__fail(NULL, SF_EINVAL, "sigma[%zu]=%g, need finite and > 0", i, sigma[i]);
        if (x[i] < xmin) xmin = x[i];
        if (x[i] > xmax) xmax = x[i];
    }
    double span = xmax - xmin, lo = o.xc_lo, hi = o.xc_hi;
    if (!(span > 0)) return sf__fail(NULL, SF_EINVAL, "all x values equal (%g)", xmin);
    if (lo == 0 && hi == 0) {
        if (o.side == SF_CRITICAL_ABOVE) { lo = xmin - span; hi = xmin - 1e-9 * span; }
        else if (o.side == SF_CRITICAL_BELOW) { lo = xmax + 1e-9 * span; hi = xmax + span; }
        else { lo = xmin; hi = xmax; }
    }
    double *buf = malloc(5 * n * sizeof *buf);
    if (!buf) return sf__fail(NULL, SF_ENOMEM, "critical fit of %zu points", n);
    double *ly = buf, *w = buf + n, *bx = buf + 2 * n, *bly = buf + 3 * n, *bw = buf + 4 * n;
    for (size_t i = 0; i < n; i++) {
        ly[i] = log(y[i]);
        w[i] = sigma ? (y[i] / sigma[i]) * (y[i] / sigma[i]) : 1.0;
    }
    double xc;
    crit_eval best;
    if (minimise(x, ly, w, n, lo, hi, o.side, &xc, &best)) {
        free(buf);
        return sf__fail(NULL, SF_EINVAL, "no x_c in [%g, %g] leaves >= 3 points on each side",
                        lo, hi);
    }
    /* bootstrap: parametric with sigma, else resampled points */
    double s1[3] = {0}, s2[3] = {0};
    uint32_t ok = 0;
    for (uint32_t b = 0; b < o.n_bootstrap; b++) {
        for (size_t i = 0; i < n; i++) {
            if (sigma) {
                bx[i] = x[i];
                bly[i] = ly[i] + sigma[i] / y[i] * sf__rand_normal(o.seed, b, i);
                bw[i] = w[i];
            } else {
                size_t k = (size_t)(sf__rand_u01(o.seed, b, i) * (double)n);
                if (k >= n) k = n - 1;
                bx[i] = x[k];
                bly[i] = ly[k];
                bw[i] = w[k];
            }
        }
        double bxc;
        crit_eval be;
        if (minimise(bx, bly, bw, n, lo, hi, o.side, &bxc, &be)) continue;
        double v[3] = {bxc, be.expo_above, be.expo_below};
        for (int k = 0; k < 3; k++) {
            s1[k] += v[k];
            s2[k] += v[k] * v[k];
        }
        ok++;
    }
    free(buf);
    double sd[3] = {0, 0, 0};
    if (ok > 1)
        for (int k = 0; k < 3; k++) {
            double m = s1[k] / ok, var = (s2[k] - ok * m * m) / (ok - 1);
            sd[k] = var > 0 ? sqrt(var) : 0;
        }
    sf_critical_fit r = {.struct_size = fit->struct_size};
    r.n_above = (uint32_t)best.n_above;
    r.n_below = (uint32_t)best.n_below;
    r.n_bootstrap = ok;
    r.xc = xc;
    r.xc_err = sd[0];
    r.exponent_above = best.expo_above;
    r.exponent_above_err = o.side >= 0 ? sd[1] : 0;
    r.exponent_below = best.expo_below;
    r.exponent_below_err = o.side <= 0 ? sd[2] : 0;
    r.chi2_dof = best.chi2_dof;
    *fit = r;
    return SF_OK;
}
