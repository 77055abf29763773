/* Log-binned densities, binned means and least-squares fits in log-log. */
#include <stdlib.h>

#include "sf_stats_internal.h"

/* Range of the kept values: positive, above dust, finite (NaN is an error). */
static int kept_range(const double *x, size_t n, double dust, double *lo, double *hi,
                      size_t *kept)
{
    double a = INFINITY, b = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (!sf__finite(x[i]))
            return sf__fail(NULL, SF_EINVAL, "x[%zu]=%g, need finite values", i, x[i]);
        if (!(x[i] > 0) || x[i] <= dust) continue;
        if (x[i] < a) a = x[i];
        if (x[i] > b) b = x[i];
        k++;
    }
    *lo = a;
    *hi = b;
    *kept = k;
    return SF_OK;
}

int sf__hist_build(sf__loghist *h, const double *x, size_t n, const sf_hist_options *o)
{
    memset(h, 0, sizeof *h);
    if (!x) return sf__fail(NULL, SF_EINVAL, "histogram values are NULL");
    double a = 0, b = 0;
    size_t kept = 0;
    int rc = kept_range(x, n, o->dust_mass, &a, &b, &kept);
    if (rc) return rc;
    if (kept == 0)
        return sf__fail(NULL, SF_EINVAL, "histogram of n=%zu values: none > 0 and > dust_mass=%g",
                        n, o->dust_mass);
    double lo = o->lo > 0 ? o->lo : a;
    double hi = o->hi > 0 ? o->hi : b * (1.0 + 1e-12);
    if (!(hi > lo)) hi = lo * o->base;
    rc = sf__loghist_init(h, lo, hi, o->base);
    if (rc) return rc;
    for (size_t i = 0; i < n; i++)
        if (x[i] > 0 && x[i] > o->dust_mass) sf__loghist_add(h, x[i], 1.0);
    return SF_OK;
}

int sf_stats_histogram(const double *x, size_t n, const sf_hist_options *opts, double *out,
                       size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!n_out) return sf__fail(NULL, SF_EINVAL, "sf_stats_histogram: n_out is NULL");
    sf_hist_options o;
    int rc = sf__hist_options_load(&o, opts);
    if (rc) return rc;
    sf__loghist h;
    if ((rc = sf__hist_build(&h, x, n, &o))) return rc;
    *n_out = h.nbins;
    if (!out || cap < h.nbins) {
        sf__loghist_free(&h);
        return sf__fail(NULL, SF_ERANGE, "histogram needs %u rows, buffer holds %zu", h.nbins,
                        out ? cap : 0);
    }
    for (uint32_t k = 0; k < h.nbins; k++) {
        double *r = out + (size_t)k * SF_HIST_NCOL, wd = sf__loghist_width(&h, k);
        r[SF_HIST_LO] = sf__loghist_edge(&h, k);
        r[SF_HIST_HI] = sf__loghist_edge(&h, k + 1);
        r[SF_HIST_CENTER] = sf__loghist_center(&h, k);
        r[SF_HIST_COUNT] = h.count[k];
        r[SF_HIST_DENSITY] = h.count[k] / (wd * o.n_realizations);
        r[SF_HIST_ERR] = sqrt(h.count[k]) / (wd * o.n_realizations);
    }
    sf__loghist_free(&h);
    return SF_OK;
}

int sf_stats_binned_mean(const double *x, const double *y, size_t n, const sf_hist_options *opts,
                         double *out, size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!x || !y || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_stats_binned_mean: NULL %s",
                        !x ? "x" : !y ? "y" : "n_out");
    sf_hist_options o;
    int rc = sf__hist_options_load(&o, opts);
    if (rc) return rc;
    o.dust_mass = 0;
    for (size_t i = 0; i < n; i++)
        if (!sf__finite(y[i]))
            return sf__fail(NULL, SF_EINVAL, "y[%zu]=%g, need finite values", i, y[i]);
    sf__loghist h;
    if ((rc = sf__hist_build(&h, x, n, &o))) return rc;
    /* sums per bin: n, x, y, y^2 (about a shift for stability: the bin's first y) */
    double *acc = calloc(5 * (size_t)h.nbins, sizeof *acc);
    if (!acc) {
        sf__loghist_free(&h);
        return sf__fail(NULL, SF_ENOMEM, "binned mean over %u bins", h.nbins);
    }
    for (size_t i = 0; i < n; i++) {
        if (!(x[i] > 0) || x[i] < h.lo || x[i] >= h.hi) continue;
        long k = (long)floor((log(x[i]) - h.log_lo) * h.inv_log_base);
        if (k < 0) k = 0;
        if (k >= (long)h.nbins) k = (long)h.nbins - 1;
        double *a = acc + 5 * k;
        if (a[0] == 0) a[4] = y[i];
        double d = y[i] - a[4];
        a[0] += 1;
        a[1] += x[i];
        a[2] += d;
        a[3] += d * d;
    }
    size_t used = 0;
    for (uint32_t k = 0; k < h.nbins; k++) used += acc[5 * k] > 0;
    *n_out = used;
    if (!out || cap < used) {
        free(acc);
        sf__loghist_free(&h);
        return sf__fail(NULL, SF_ERANGE, "binned mean needs %zu rows, buffer holds %zu", used,
                        out ? cap : 0);
    }
    size_t r = 0;
    for (uint32_t k = 0; k < h.nbins; k++) {
        const double *a = acc + 5 * k;
        if (!(a[0] > 0)) continue;
        double *row = out + r++ * SF_BINNED_NCOL;
        double md = a[2] / a[0], var = a[0] > 1 ? (a[3] - a[0] * md * md) / (a[0] - 1) : 0;
        row[SF_BINNED_CENTER] = sf__loghist_center(&h, k);
        row[SF_BINNED_COUNT] = a[0];
        row[SF_BINNED_XMEAN] = a[1] / a[0];
        row[SF_BINNED_MEAN] = a[4] + md;
        row[SF_BINNED_ERR] = var > 0 ? sqrt(var / a[0]) : 0;
    }
    free(acc);
    sf__loghist_free(&h);
    return SF_OK;
}

int sf_stats_fit_loglog(const double *x, const double *y, const double *w, size_t n, double xmin,
                        double xmax, sf_ls_fit *fit)
{
    if (!x || !y || !fit)
        return sf__fail(NULL, SF_EINVAL, "sf_stats_fit_loglog: NULL %s",
                        !x ? "x" : !y ? "y" : "fit");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_ls_fit");
    if (rc) return rc;
    double *buf = malloc(3 * (n ? n : 1) * sizeof *buf);
    if (!buf) return sf__fail(NULL, SF_ENOMEM, "log-log fit of %zu points", n);
    double *lx = buf, *ly = buf + n, *lw = buf + 2 * n;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (!(x[i] > 0) || !(y[i] > 0) || x[i] < xmin || x[i] > xmax) continue;
        if (!sf__finite(x[i]) || !sf__finite(y[i])) continue;
        lx[k] = log(x[i]);
        ly[k] = log(y[i]);
        lw[k] = w ? w[i] : 1.0;
        k++;
    }
    sf_ls_fit r = {.struct_size = fit->struct_size};
    rc = sf__linfit(lx, ly, lw, k, &r.intercept, &r.slope, &r.slope_err, &r.r2);
    free(buf);
    if (rc)
        return sf__fail(NULL, rc, "log-log fit in [%g, %g]: %zu usable points, need >= 3 with "
                                  "distinct x", xmin, xmax, k);
    r.n_used = (uint32_t)k;
    *fit = r;
    return SF_OK;
}

int sf_stats_fit_powerlaw_ls(const double *x, size_t n, const sf_hist_options *hist, double xmin,
                             double xmax, sf_ls_fit *fit)
{
    if (!fit) return sf__fail(NULL, SF_EINVAL, "sf_stats_fit_powerlaw_ls: fit is NULL");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_ls_fit");
    if (rc) return rc;
    sf_hist_options o;
    if ((rc = sf__hist_options_load(&o, hist))) return rc;
    sf__loghist h;
    if ((rc = sf__hist_build(&h, x, n, &o))) return rc;
    double tau = 0, err = 0;
    size_t used = 0;
    rc = sf__loghist_fit_powerlaw(&h, xmin, xmax, &tau, &err, &used);
    if (rc == SF_OK) {
        /* intercept and r2 from the same weighted line (ln F against ln m) */
        sf_ls_fit r = {.struct_size = fit->struct_size};
        double *lx = malloc(3 * (size_t)h.nbins * sizeof *lx);
        if (!lx) rc = sf__fail(NULL, SF_ENOMEM, "power-law fit over %u bins", h.nbins);
        else {
            double *ly = lx + h.nbins, *w = lx + 2 * (size_t)h.nbins;
            size_t k = 0;
            for (uint32_t b = 0; b < h.nbins; b++) {
                double c = sf__loghist_center(&h, b);
                if (c < xmin || c > xmax || !(h.count[b] > 0)) continue;
                lx[k] = log(c);
                ly[k] = log(h.count[b] / (sf__loghist_width(&h, b) * o.n_realizations));
                w[k++] = h.count[b];
            }
            rc = sf__linfit(lx, ly, w, k, &r.intercept, &r.slope, &r.slope_err, &r.r2);
            free(lx);
            r.n_used = (uint32_t)used;
            r.slope = -tau;
            r.slope_err = err;
            if (!rc) *fit = r;
        }
    }
    sf__loghist_free(&h);
    return rc;
}

int sf_stats_fit_cutoff_ls(const double *x, size_t n, const sf_hist_options *hist, double xmin,
                           double xmax, sf_cutoff_fit *fit)
{
    if (!fit) return sf__fail(NULL, SF_EINVAL, "sf_stats_fit_cutoff_ls: fit is NULL");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_cutoff_fit");
    if (rc) return rc;
    sf_hist_options o;
    if ((rc = sf__hist_options_load(&o, hist))) return rc;
    sf__loghist h;
    if ((rc = sf__hist_build(&h, x, n, &o))) return rc;
    /* weighted normal equations for ln F = c0 + c1 ln m + c2 m */
    double A[3][3] = {{0}}, bvec[3] = {0}, sw = 0, syy = 0;
    size_t used = 0;
    for (uint32_t k = 0; k < h.nbins; k++) {
        double c = sf__loghist_center(&h, k), cnt = h.count[k];
        if (c < xmin || c > xmax || !(cnt > 0)) continue;
        double f[3] = {1.0, log(c), c};
        double yv = log(cnt / (sf__loghist_width(&h, k) * o.n_realizations));
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) A[i][j] += cnt * f[i] * f[j];
            bvec[i] += cnt * f[i] * yv;
        }
        sw += cnt;
        syy += cnt * yv * yv;
        used++;
    }
    sf__loghist_free(&h);
    if (used < 4)
        return sf__fail(NULL, SF_EINVAL, "cut-off fit in [%g, %g]: %zu non-empty bins, need >= 4",
                        xmin, xmax, used);
    /* invert the 3x3 matrix (cofactors) */
    double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                 A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                 A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    if (!(fabs(det) > 0) || !sf__finite(det))
        return sf__fail(NULL, SF_EINVAL, "cut-off fit: singular normal equations");
    double inv[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
            inv[i][j] = (A[r0][c0] * A[r1][c1] - A[r0][c1] * A[r1][c0]) / det;
        }
    double c[3];
    for (int i = 0; i < 3; i++) c[i] = inv[i][0] * bvec[0] + inv[i][1] * bvec[1] + inv[i][2] * bvec[2];
    double ss = syy - (c[0] * bvec[0] + c[1] * bvec[1] + c[2] * bvec[2]);
    if (ss < 0) ss = 0;
    if (!(c[2] < 0))
        return sf__fail(NULL, SF_EINVAL, "cut-off fit: 1/m_star=%g, need > 0 (no cut-off in the "
                                         "range)", -c[2]);
    /* residual variance per unit weight, as in sf__linfit */
    double s2 = ss / sw * (double)used / (double)(used - 3);
    double scale = s2 * sw / (double)used;
    sf_cutoff_fit r = {.struct_size = fit->struct_size};
    r.n_used = (uint32_t)used;
    r.tau = -c[1];
    r.tau_err = sqrt(inv[1][1] * scale);
    r.m_star = -1.0 / c[2];
    r.m_star_err = sqrt(inv[2][2] * scale) / (c[2] * c[2]);
    r.amplitude = exp(c[0]);
    r.loglik = ss;
    *fit = r;
    return SF_OK;
}
