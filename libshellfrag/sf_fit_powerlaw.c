/*
 * Maximum-likelihood power law (Clauset, Shalizi, Newman 2009): x_min by the
 * Kolmogorov-Smirnov distance, standard error, semi-parametric bootstrap p-value.
 *
 * Cost: the values are sorted once; suffix sums of ln x give the continuous MLE of
 * every x_min candidate in O(1); the KS distance of a candidate costs O(n_tail) (one
 * exp per value). Scanning every distinct value would be O(n^2), so above
 * max_candidates distinct values we scan max_candidates/2 quantile-spaced candidates,
 * then max_candidates/2 more between the neighbours of the best one.
 */
#include <stdlib.h>

#include "sf_stats_internal.h"

typedef struct pl_work {
    size_t n;         /* positive values */
    double *xs, *lx;  /* [n] sorted values and their logs */
    double *suffix;   /* [n + 1] sum of lx[j], j >= i */
    size_t *cand;     /* [n] first index of each distinct value */
} pl_work;

typedef struct pl_result {
    double tau, err, xmin, ks, loglik;
    size_t n_tail;
} pl_result;

static int work_alloc(pl_work *w, size_t n)
{
    memset(w, 0, sizeof *w);
    w->xs = malloc((3 * n + 1) * sizeof(double));
    w->cand = malloc(n * sizeof *w->cand);
    if (!w->xs || !w->cand) {
        free(w->xs);
        free(w->cand);
        return SF_ENOMEM;
    }
    w->lx = w->xs + n;
    w->suffix = w->xs + 2 * n;
    return SF_OK;
}

static void work_free(pl_work *w)
{
    free(w->xs);
    free(w->cand);
}

/* After w->xs[0..n) is filled and sorted: logs and suffix sums. */
static void work_prepare(pl_work *w)
{
    size_t n = w->n;
    for (size_t i = 0; i < n; i++) w->lx[i] = log(w->xs[i]);
    w->suffix[n] = 0;
    for (size_t i = n; i-- > 0;) w->suffix[i] = w->suffix[i + 1] + w->lx[i];
}

/* ---- one candidate ------------------------------------------------------------------ */

static double ks_continuous(const pl_work *w, size_t i, double tau, double lxmin)
{
    size_t nt = w->n - i;
    double inv = 1.0 / (double)nt, d = 0, e = 1.0 - tau;
    for (size_t j = i; j < w->n; j++) {
        double P = -expm1(e * (w->lx[j] - lxmin));
        double lo = (double)(j - i) * inv, hi = lo + inv;
        double a = fabs(P - lo), b = fabs(hi - P);
        if (a > d) d = a;
        if (b > d) d = b;
    }
    return d;
}

static double nll_discrete(double s, double nt, double sumlog, double xmin)
{
    return nt * sf__log_hzeta(s, xmin) + s * sumlog;
}

/* Discrete MLE by golden-section search over s in (1, 20]: the negative log-likelihood
 * is convex in s (ln zeta is log-convex). */
static double tau_discrete(double nt, double sumlog, double xmin)
{
    double a = 1.0 + 1e-9, b = 20.0, g = 0.6180339887498949;
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = nll_discrete(c, nt, sumlog, xmin), fd = nll_discrete(d, nt, sumlog, xmin);
    for (int it = 0; it < 90 && b - a > 1e-11; it++) {
        if (fc < fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = nll_discrete(c, nt, sumlog, xmin);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = nll_discrete(d, nt, sumlog, xmin);
        }
    }
    return 0.5 * (a + b);
}

static double ks_discrete(const pl_work *w, size_t i, double s, double xmin)
{
    size_t nt = w->n - i;
    double inv = 1.0 / (double)nt, d = 0, lz0 = sf__log_hzeta(s, xmin);
    /* r = zeta(s, v) / zeta(s, xmin) = P(X >= v), walked upward over the values */
    double v = xmin, r = 1.0;
    size_t j = i;
    while (j < w->n) {
        double val = w->xs[j];
        size_t k = j;
        while (k < w->n && w->xs[k] == val) k++;
        if (val - v <= 16) {
            for (; v < val; v += 1.0) r -= exp(-s * log(v) - lz0);
        } else {
            v = val;
            r = exp(sf__log_hzeta(s, v) - lz0);
        }
        double r_next = r - exp(-s * log(val) - lz0); /* P(X >= val + 1) */
        double below = (double)(j - i) * inv, upto = (double)(k - i) * inv;
        double a = fabs((1.0 - r) - below), b = fabs(upto - (1.0 - r_next));
        if (a > d) d = a;
        if (b > d) d = b;
        v = val + 1.0;
        r = r_next;
        j = k;
    }
    return d;
}

/* Fit the tail starting at sorted index i with lower bound xmin (<= xs[i]). */
static void fit_tail(const pl_work *w, size_t i, double xmin, int discrete, pl_result *r)
{
    double nt = (double)(w->n - i), sumlog = w->suffix[i], lxmin = log(xmin);
    r->xmin = xmin;
    r->n_tail = w->n - i;
    if (!discrete) {
        double denom = sumlog - nt * lxmin;
        r->tau = denom > 0 ? 1.0 + nt / denom : INFINITY;
        r->err = (r->tau - 1.0) / sqrt(nt);
        r->loglik = nt * log((r->tau - 1.0) / xmin) - r->tau * denom;
        r->ks = sf__finite(r->tau) ? ks_continuous(w, i, r->tau, lxmin) : 1.0;
    } else {
        r->tau = tau_discrete(nt, sumlog, xmin);
        double h = 1e-4;
        double f0 = sf__log_hzeta(r->tau, xmin);
        double fp = sf__log_hzeta(r->tau + h, xmin), fm = sf__log_hzeta(r->tau - h, xmin);
        double curv = (fp - 2 * f0 + fm) / (h * h);
        r->err = curv > 0 ? 1.0 / sqrt(nt * curv) : INFINITY;
        r->loglik = -nt * f0 - r->tau * sumlog;
        r->ks = ks_discrete(w, i, r->tau, xmin);
    }
}

/* x_min scan over the prepared, sorted data. */
static int scan(const pl_work *w, const sf_powerlaw_options *o, pl_result *best)
{
    size_t n = w->n;
    if (o->xmin > 0) {
        size_t i = 0;
        while (i < n && w->xs[i] < o->xmin) i++;
        if (n - i < o->min_tail)
            return sf__fail(NULL, SF_EINVAL, "xmin=%g leaves %zu values, need >= min_tail=%u",
                            o->xmin, n - i, o->min_tail);
        fit_tail(w, i, o->xmin, (int)o->discrete, best);
        return SF_OK;
    }
    size_t C = 0;
    for (size_t i = 0; i < n && n - i >= o->min_tail; i++)
        if (i == 0 || w->xs[i] != w->xs[i - 1]) w->cand[C++] = i;
    if (C == 0)
        return sf__fail(NULL, SF_EINVAL, "%zu positive values, need >= min_tail=%u", n,
                        o->min_tail);
    best->ks = INFINITY;
    size_t lo = 0, hi = C - 1, best_c = 0;
    int passes = (o->max_candidates == 0 || C <= o->max_candidates) ? 1 : 2;
    size_t per_pass = passes == 1 ? C : o->max_candidates / 2;
    for (int pass = 0; pass < passes; pass++) {
        size_t span = hi - lo + 1, m = per_pass < span ? per_pass : span;
        size_t prev = (size_t)-1;
        for (size_t k = 0; k < m; k++) {
            size_t c = m == 1 ? lo : lo + (size_t)((double)k * (double)(span - 1) / (double)(m - 1) + 0.5);
            if (c == prev) continue;
            prev = c;
            pl_result r;
            fit_tail(w, w->cand[c], w->xs[w->cand[c]], (int)o->discrete, &r);
            if (r.ks < best->ks) {
                *best = r;
                best_c = c;
            }
        }
        /* the fine pass looks between the neighbours of the best coarse candidate */
        size_t step = (span - 1) / (m > 1 ? m - 1 : 1) + 1;
        lo = best_c > step ? best_c - step : 0;
        hi = best_c + step < C - 1 ? best_c + step : C - 1;
    }
    return SF_OK;
}

/* Synthetic data set (CSN section 4.1): tail from the fit, body resampled. */
static void synth(const pl_work *w, const pl_result *fit, size_t i_tail, int discrete,
                  uint64_t seed, uint64_t rep, double *out)
{
    size_t n = w->n, n_body = i_tail;
    double p_tail = (double)fit->n_tail / (double)n, e = -1.0 / (fit->tau - 1.0);
    for (size_t i = 0; i < n; i++) {
        double u = sf__rand_u01(seed, rep, 3 * i), u2 = sf__rand_u01(seed, rep, 3 * i + 1);
        double x;
        if (u < p_tail || n_body == 0) {
            if (discrete)
                x = floor((fit->xmin - 0.5) * pow(1.0 - u2, e) + 0.5);
            else
                x = fit->xmin * pow(1.0 - u2, e);
            if (!(x <= 1e300)) x = 1e300;
        } else {
            size_t k = (size_t)(sf__rand_u01(seed, rep, 3 * i + 2) * (double)n_body);
            x = w->xs[k < n_body ? k : n_body - 1];
        }
        out[i] = x;
    }
}

int sf_stats_fit_powerlaw(const double *x, size_t n, const sf_powerlaw_options *opts,
                          sf_powerlaw_fit *fit)
{
    if (!x || !fit)
        return sf__fail(NULL, SF_EINVAL, "sf_stats_fit_powerlaw: %s is NULL", x ? "fit" : "x");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_powerlaw_fit");
    if (rc) return rc;
    sf_powerlaw_options o;
    if ((rc = sf__powerlaw_options_load(&o, opts))) return rc;
    size_t np = 0;
    for (size_t i = 0; i < n; i++) {
        if (!sf__finite(x[i]))
            return sf__fail(NULL, SF_EINVAL, "x[%zu]=%g, need finite values", i, x[i]);
        if (x[i] > 0) {
            if (o.discrete && (x[i] != floor(x[i]) || x[i] < 1 || x[i] > 9007199254740992.0))
                return sf__fail(NULL, SF_EINVAL,
                                "x[%zu]=%g, discrete data need integers in [1, 2^53]", i, x[i]);
            np++;
        }
    }
    if (np < o.min_tail)
        return sf__fail(NULL, SF_EINVAL, "%zu positive values of n=%zu, need >= min_tail=%u", np,
                        n, o.min_tail);
    pl_work w;
    if (work_alloc(&w, np)) return sf__fail(NULL, SF_ENOMEM, "power-law fit of %zu values", np);
    w.n = np;
    np = 0;
    for (size_t i = 0; i < n; i++)
        if (x[i] > 0) w.xs[np++] = x[i];
    sf__sort_doubles(w.xs, w.n);
    work_prepare(&w);
    pl_result best;
    rc = scan(&w, &o, &best);
    if (rc) {
        work_free(&w);
        return rc;
    }
    double p_value = -1;
    uint64_t done = 0;
    if (o.n_bootstrap > 0) {
        pl_work sw;
        if (work_alloc(&sw, w.n)) {
            work_free(&w);
            return sf__fail(NULL, SF_ENOMEM, "bootstrap of %zu values", w.n);
        }
        sw.n = w.n;
        size_t i_tail = w.n - best.n_tail;
        uint64_t larger = 0;
        for (uint32_t b = 0; b < o.n_bootstrap; b++) {
            synth(&w, &best, i_tail, (int)o.discrete, o.seed, b, sw.xs);
            sf__sort_doubles(sw.xs, sw.n);
            work_prepare(&sw);
            pl_result r;
            if (scan(&sw, &o, &r) != SF_OK) continue;
            done++;
            larger += r.ks >= best.ks;
        }
        work_free(&sw);
        sf_clear_error();
        p_value = done ? (double)larger / (double)done : -1;
    }
    work_free(&w);
    sf_powerlaw_fit r = {.struct_size = fit->struct_size};
    r.discrete = o.discrete;
    r.n = np;
    r.n_tail = best.n_tail;
    r.n_bootstrap = done;
    r.tau = best.tau;
    r.tau_err = best.err;
    r.xmin = best.xmin;
    r.ks = best.ks;
    r.p_value = p_value;
    r.loglik = best.loglik;
    *fit = r;
    return SF_OK;
}
