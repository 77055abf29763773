/*
 * Maximum-likelihood power law with exponential cut-off, p(m) = m^-tau e^(-m/m*) / Z
 * for m >= xmin. The sufficient statistics are sum ln m and sum m, so the likelihood
 * costs O(1) per evaluation once Z(tau, m*) is known; Z is integrated numerically
 * (Simpson in u = ln m), which also works for tau <= 1. The maximum is found by
 * Nelder-Mead in (tau, ln m*); errors come from the inverse numerical Hessian.
 * Integer data (discrete fit) use the same sufficient statistics with the normalising
 * sum Z = sum_{k >= kmin} k^-tau e^(-k/m*) instead of the integral.
 */
#include <stdlib.h>

#include "sf_stats_internal.h"

typedef struct cut_data {
    double n, sum_log, sum_x, xmin;
    int discrete;
} cut_data;

/* ln Z = ln int_xmin^inf m^-tau exp(-m/ms) dm, by Simpson on u = ln m. */
static double log_norm(double tau, double ms, double xmin)
{
    double u0 = log(xmin), e = 1.0 - tau;
    double L = log1p(60.0 * ms / xmin) + 1e-3;
    if (tau > 1.0 && 60.0 / (tau - 1.0) < L) L = 60.0 / (tau - 1.0);
    enum { K = 4000 };
    double h = L / K, gmax = -INFINITY;
    /* g(u) = (1 - tau)(u - u0) - (e^u - xmin)/ms; first pass for the maximum */
    for (int k = 0; k <= K; k += 8) {
        double u = u0 + h * k, g = e * (u - u0) - (exp(u) - xmin) / ms;
        if (g > gmax) gmax = g;
    }
    double s = 0;
    for (int k = 0; k <= K; k++) {
        double u = u0 + h * k, g = e * (u - u0) - (exp(u) - xmin) / ms;
        double wk = (k == 0 || k == K) ? 1.0 : (k & 1) ? 4.0 : 2.0;
        s += wk * exp(g - gmax);
    }
    s *= h / 3.0;
    /* the integrand is m^(1-tau) e^(-m/ms) in u; add back the factored terms */
    return log(s) + gmax + e * u0 - xmin / ms;
}

/*
 * ln Z for integers, Z = sum_{k >= kmin} k^-tau exp(-k/ms): the first DIRECT terms are
 * summed, the rest by Euler-Maclaurin from K = kmin + DIRECT on, i.e. the integral
 * (log_norm above) plus f(K)/2 - f1(K)/12 + f3(K)/720 (fj the j-th derivative). With
 * DIRECT = 200 the next correction is below 1e-12 of Z whatever ms is: for a small ms
 * the tail itself is negligible (f(K)/f(kmin) < e^(-200/ms)); for a large one the
 * derivatives scale as (tau/K)^j. Terms are shifted by g(kmin), g = ln f, so nothing
 * overflows or underflows.
 */
static double log_norm_discrete(double tau, double ms, double kmin)
{
    enum { DIRECT = 200 };
    double g0 = -tau * log(kmin) - kmin / ms, s = 0;
    for (int j = 0; j < DIRECT; j++) {
        double k = kmin + j;
        s += exp(-tau * log(k) - k / ms - g0);
    }
    double K = kmin + DIRECT, fK = exp(-tau * log(K) - K / ms - g0);
    /* a = f1/f; f3/f = a^3 + 3 a a1 + a2 with a1 = da/dk = tau/K^2, a2 = -2 tau/K^3 */
    double a = -tau / K - 1.0 / ms, a1 = tau / (K * K), a2 = -2.0 * tau / (K * K * K);
    double em = 0.5 - a / 12.0 + (a * a * a + 3 * a * a1 + a2) / 720.0;
    double tail = exp(log_norm(tau, ms, K) - g0) + fK * em;
    return log(s + tail) + g0;
}

static double nll(const cut_data *d, double tau, double ms)
{
    if (!(ms > 0) || !sf__finite(tau) || !sf__finite(ms)) return INFINITY;
    double ln_z = d->discrete ? log_norm_discrete(tau, ms, d->xmin) : log_norm(tau, ms, d->xmin);
    double v = tau * d->sum_log + d->sum_x / ms + d->n * ln_z;
    return sf__finite(v) ? v : INFINITY;
}

static double nll_p(const cut_data *d, const double p[2]) { return nll(d, p[0], exp(p[1])); }

/* Nelder-Mead in two dimensions (standard coefficients), deterministic. */
static void nelder_mead(const cut_data *d, double p[2], double step[2])
{
    double s[3][2] = {{p[0], p[1]}, {p[0] + step[0], p[1]}, {p[0], p[1] + step[1]}}, f[3];
    for (int i = 0; i < 3; i++) f[i] = nll_p(d, s[i]);
    for (int it = 0; it < 600; it++) {
        /* order: s[0] best, s[2] worst */
        for (int i = 0; i < 2; i++)
            for (int j = i + 1; j < 3; j++)
                if (f[j] < f[i]) {
                    double t = f[i]; f[i] = f[j]; f[j] = t;
                    for (int c = 0; c < 2; c++) { t = s[i][c]; s[i][c] = s[j][c]; s[j][c] = t; }
                }
        if (fabs(f[2] - f[0]) < 1e-12 * (fabs(f[0]) + 1e-300) &&
            fabs(s[2][0] - s[0][0]) + fabs(s[2][1] - s[0][1]) < 1e-9)
            break;
        double c[2] = {(s[0][0] + s[1][0]) / 2, (s[0][1] + s[1][1]) / 2}, r[2], q[2];
        for (int k = 0; k < 2; k++) r[k] = c[k] + (c[k] - s[2][k]);
        double fr = nll_p(d, r);
        if (fr < f[0]) {
            for (int k = 0; k < 2; k++) q[k] = c[k] + 2 * (c[k] - s[2][k]);
            double fe = nll_p(d, q);
            if (fe < fr) { s[2][0] = q[0]; s[2][1] = q[1]; f[2] = fe; }
            else { s[2][0] = r[0]; s[2][1] = r[1]; f[2] = fr; }
        } else if (fr < f[1]) {
            s[2][0] = r[0]; s[2][1] = r[1]; f[2] = fr;
        } else {
            for (int k = 0; k < 2; k++) q[k] = c[k] + 0.5 * (s[2][k] - c[k]);
            double fc = nll_p(d, q);
            if (fc < f[2]) { s[2][0] = q[0]; s[2][1] = q[1]; f[2] = fc; }
            else {
                for (int i = 1; i < 3; i++) {
                    for (int k = 0; k < 2; k++) s[i][k] = s[0][k] + 0.5 * (s[i][k] - s[0][k]);
                    f[i] = nll_p(d, s[i]);
                }
            }
        }
    }
    int b = 0;
    for (int i = 1; i < 3; i++) if (f[i] < f[b]) b = i;
    p[0] = s[b][0];
    p[1] = s[b][1];
}

/* The shared MLE behind the continuous and the discrete fit. */
static int fit_cutoff(const double *x, size_t n, double xmin, int discrete, sf_cutoff_fit *fit)
{
    const char *fn = discrete ? "sf_stats_fit_cutoff_discrete" : "sf_stats_fit_cutoff";
    if (!x || !fit) return sf__fail(NULL, SF_EINVAL, "%s: %s is NULL", fn, x ? "fit" : "x");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_cutoff_fit");
    if (rc) return rc;
    if (!(xmin > 0) || !sf__finite(xmin))
        return sf__fail(NULL, SF_EINVAL, "xmin=%g, need finite and > 0", xmin);
    if (discrete && (xmin != floor(xmin) || xmin > 1e15))
        return sf__fail(NULL, SF_EINVAL, "xmin=%g, need an integer >= 1 for discrete data", xmin);
    cut_data d = {0, 0, 0, xmin, discrete};
    double xmax = 0;
    for (size_t i = 0; i < n; i++) {
        if (!sf__finite(x[i]))
            return sf__fail(NULL, SF_EINVAL, "x[%zu]=%g, need finite values", i, x[i]);
        if (x[i] < xmin) continue;
        if (discrete && x[i] != floor(x[i]))
            return sf__fail(NULL, SF_EINVAL, "x[%zu]=%g, need integers for discrete data", i,
                            x[i]);
        d.n += 1;
        d.sum_log += log(x[i]);
        d.sum_x += x[i];
        if (x[i] > xmax) xmax = x[i];
    }
    if (d.n < 10)
        return sf__fail(NULL, SF_EINVAL, "%.0f values >= xmin=%g, need >= 10", d.n, xmin);
    /* start: the pure power-law MLE and a cut-off at the mean */
    /* (CSN's xmin - 1/2 approximation for integers) */
    double denom = d.sum_log - d.n * log(discrete ? xmin - 0.5 : xmin);
    double p[2] = {denom > 0 ? 1.0 + d.n / denom : 1.5, log(d.sum_x / d.n)};
    if (!(p[0] < 5)) p[0] = 2;
    double step[2] = {0.2, 1.0};
    nelder_mead(&d, p, step);
    step[0] = 0.02;
    step[1] = 0.1;
    nelder_mead(&d, p, step); /* restart: guards against a collapsed simplex */
    double tau = p[0], ms = exp(p[1]);
    double f0 = nll(&d, tau, ms);
    if (!sf__finite(f0) || ms > 1e6 * xmax)
        return sf__fail(NULL, SF_EINVAL, "cut-off fit found no maximum (m_star=%g, largest value "
                                         "%g): the data show no cut-off", ms, xmax);
    /* observed information in (tau, m*) by central differences */
    double ht = 1e-3, hm = 1e-3 * ms;
    double ftt = (nll(&d, tau + ht, ms) - 2 * f0 + nll(&d, tau - ht, ms)) / (ht * ht);
    double fmm = (nll(&d, tau, ms + hm) - 2 * f0 + nll(&d, tau, ms - hm)) / (hm * hm);
    double ftm = (nll(&d, tau + ht, ms + hm) - nll(&d, tau + ht, ms - hm) -
                  nll(&d, tau - ht, ms + hm) + nll(&d, tau - ht, ms - hm)) / (4 * ht * hm);
    double det = ftt * fmm - ftm * ftm;
    sf_cutoff_fit r = {.struct_size = fit->struct_size};
    r.n_used = (uint32_t)d.n;
    r.tau = tau;
    r.m_star = ms;
    r.tau_err = det > 0 ? sqrt(fmm / det) : INFINITY;
    r.m_star_err = det > 0 ? sqrt(ftt / det) : INFINITY;
    r.amplitude = exp(-(discrete ? log_norm_discrete(tau, ms, xmin) : log_norm(tau, ms, xmin)));
    r.loglik = -f0;
    *fit = r;
    return SF_OK;
}

int sf_stats_fit_cutoff(const double *x, size_t n, double xmin, sf_cutoff_fit *fit)
{
    return fit_cutoff(x, n, xmin, 0, fit);
}

int sf_stats_fit_cutoff_discrete(const double *x, size_t n, double xmin, sf_cutoff_fit *fit)
{
    return fit_cutoff(x, n, xmin, 1, fit);
}
