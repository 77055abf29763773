/*
 * Log-binned histograms and least-squares line fits, shared by the statistics, the
 * break-up model and the image analysis so that all three measure tau the same way.
 */
#include <stdlib.h>
#include <time.h>

#include "sf_internal.h"

int sf__loghist_init(sf__loghist *h, double lo, double hi, double base)
{
    memset(h, 0, sizeof *h);
    if (!(lo > 0) || !sf__finite(lo) || !(hi > lo) || !sf__finite(hi))
        return sf__fail(NULL, SF_EINVAL, "histogram range lo=%g hi=%g, need 0 < lo < hi < inf",
                        lo, hi);
    if (!(base > 1.0) || !(base <= 1e6))
        return sf__fail(NULL, SF_EINVAL, "histogram bin factor=%g, need 1 < factor <= 1e6", base);
    double nb = ceil(log(hi / lo) / log(base) - 1e-9);
    if (nb < 1) nb = 1;
    if (nb > 1e7)
        return sf__fail(NULL, SF_ERANGE, "histogram would need %.0f bins, need <= 1e7", nb);
    h->nbins = (uint32_t)nb;
    h->count = calloc(h->nbins, sizeof *h->count);
    if (!h->count) return sf__fail(NULL, SF_ENOMEM, "histogram of %u bins", h->nbins);
    h->lo = lo;
    h->base = base;
    h->hi = lo * pow(base, (double)h->nbins);
    h->log_lo = log(lo);
    h->inv_log_base = 1.0 / log(base);
    return SF_OK;
}

void sf__loghist_free(sf__loghist *h)
{
    if (!h) return;
    free(h->count);
    h->count = NULL;
}

double sf__loghist_edge(const sf__loghist *h, uint32_t k) { return h->lo * pow(h->base, (double)k); }

double sf__loghist_center(const sf__loghist *h, uint32_t k)
{
    return h->lo * pow(h->base, (double)k + 0.5);
}

double sf__loghist_width(const sf__loghist *h, uint32_t k)
{
    return sf__loghist_edge(h, k + 1) - sf__loghist_edge(h, k);
}

int sf__linfit(const double *x, const double *y, const double *w, size_t n, double *a, double *b,
               double *slope_err, double *r2)
{
    double sw = 0, sx = 0, sy = 0;
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1.0;
        if (!(wi > 0) || !sf__finite(x[i]) || !sf__finite(y[i])) continue;
        sw += wi;
        sx += wi * x[i];
        sy += wi * y[i];
        used++;
    }
    if (used < 3)
        return sf__fail(NULL, SF_EINVAL, "line fit with %zu usable points, need >= 3", used);
    double mx = sx / sw, my = sy / sw, sxx = 0, sxy = 0, syy = 0;
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1.0;
        if (!(wi > 0) || !sf__finite(x[i]) || !sf__finite(y[i])) continue;
        double dx = x[i] - mx, dy = y[i] - my;
        sxx += wi * dx * dx;
        sxy += wi * dx * dy;
        syy += wi * dy * dy;
    }
    if (!(sxx > 0)) return sf__fail(NULL, SF_EINVAL, "line fit: all x values are equal");
    double slope = sxy / sxx, icpt = my - slope * mx;
    double ss_res = syy - slope * sxy;
    if (ss_res < 0) ss_res = 0;
    /* standard error with the weights rescaled to the residual scatter (n_eff = used) */
    double var = ss_res / sw * (double)used / (double)(used - 2);
    double se = sqrt(var / (sxx / sw) / (double)used);
    if (a) *a = icpt;
    if (b) *b = slope;
    if (slope_err) *slope_err = se;
    if (r2) *r2 = syy > 0 ? 1.0 - ss_res / syy : 1.0;
    return SF_OK;
}

int sf__loghist_fit_powerlaw(const sf__loghist *h, double xmin, double xmax, double *tau,
                             double *tau_err, size_t *n_bins_used)
{
    double *buf = malloc(3 * (size_t)h->nbins * sizeof *buf);
    if (!buf) return sf__fail(NULL, SF_ENOMEM, "power-law fit over %u bins", h->nbins);
    double *lx = buf, *ly = buf + h->nbins, *w = buf + 2 * (size_t)h->nbins;
    size_t n = 0;
    for (uint32_t k = 0; k < h->nbins; k++) {
        double c = sf__loghist_center(h, k);
        if (c < xmin || c > xmax || !(h->count[k] > 0)) continue;
        lx[n] = log(c);
        ly[n] = log(h->count[k] / sf__loghist_width(h, k));
        w[n] = h->count[k];
        n++;
    }
    double b = 0, se = 0;
    int rc = sf__linfit(lx, ly, w, n, NULL, &b, &se, NULL);
    free(buf);
    if (n_bins_used) *n_bins_used = n;
    if (rc)
        return sf__fail(NULL, rc, "power-law fit in [%g, %g]: %zu non-empty bins, need >= 3",
                        xmin, xmax, n);
    *tau = -b;
    if (tau_err) *tau_err = se;
    return SF_OK;
}

double sf__wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
