/*
 * Critical point and data collapse of an ensemble: the order-parameter means per control
 * value become (x, y, sigma) series for sf_stats_fit_critical(), and the per-control F(m)
 * with its mean <M> feeds sf_stats_fit_collapse().
 */
#include <stdio.h>
#include <stdlib.h>

#include "sf_ensemble_internal.h"
#include "sf_stats_internal.h"

_Static_assert(sizeof(sf_ensemble_critical_options) == 56,
               "ABI: sf_ensemble_critical_options layout of 0.1.0");
_Static_assert(sizeof(sf_critical_exponents) == 144, "ABI: sf_critical_exponents layout of 0.1.0");
#define CRIT_OPTIONS_V1_SIZE (offsetof(sf_ensemble_critical_options, x_hi) + sizeof(double))

static const sf_ensemble_critical_options crit_defaults = {
    .struct_size = sizeof(sf_ensemble_critical_options),
    .side = SF_CRITICAL_ABOVE,
    .n_bootstrap = 200,
    .seed = 1,
};

int sf_ensemble_critical_options_default(sf_ensemble_critical_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, CRIT_OPTIONS_V1_SIZE, sizeof *opts,
                               &crit_defaults, "sf_ensemble_critical_options");
}

/* Both 0: no window; else finite lo <= hi. */
static int check_window(double lo, double hi, const char *what)
{
    if (lo == 0 && hi == 0) return SF_OK;
    if (!sf__finite(lo) || !sf__finite(hi) || !(hi >= lo))
        return sf__fail(NULL, SF_EINVAL, "%s window [%g, %g], need finite lo <= hi (or both 0)",
                        what, lo, hi);
    return SF_OK;
}

static int in_window(double x, double lo, double hi)
{
    return (lo == 0 && hi == 0) || (x >= lo && x <= hi);
}

/* One critical fit of column `col` over the rows in the window with y > 0. */
static int fit_series(const double *rows, size_t g, int col, const sf_ensemble_critical_options *o,
                      const sf_critical_options *co, sf_critical_fit *f, uint32_t *n_used,
                      uint32_t *weighted)
{
    double *buf = malloc(3 * (g ? g : 1) * sizeof *buf);
    if (!buf) return sf__fail(NULL, SF_ENOMEM, "critical fit of %zu points", g);
    double *x = buf, *y = buf + g, *s = buf + 2 * g;
    size_t k = 0;
    int all_sigma = 1;
    for (size_t i = 0; i < g; i++) {
        const double *r = rows + i * SF_ENS_NCOL;
        if (!in_window(r[SF_ENS_CONTROL], o->x_lo, o->x_hi) || !(r[col] > 0)) continue;
        x[k] = r[SF_ENS_CONTROL];
        y[k] = r[col];
        s[k] = r[col + 1];
        if (!(s[k] > 0) || r[SF_ENS_N] < 2) all_sigma = 0;
        k++;
    }
    *n_used = (uint32_t)k;
    *weighted = (uint32_t)all_sigma;
    f->struct_size = sizeof *f;
    int rc = sf_stats_fit_critical(x, y, all_sigma ? s : NULL, k, co, f);
    free(buf);
    return rc;
}

int sf_ensemble_fit_critical(const sf_ensemble_t *ens, const sf_ensemble_critical_options *opts,
                             sf_critical_exponents *fit)
{
    if (!ens || !fit)
        return sf__fail(NULL, SF_EINVAL, "sf_ensemble_fit_critical: %s is NULL",
                        ens ? "fit" : "ensemble");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit,
                                   "sf_critical_exponents");
    if (rc) return rc;
    sf_ensemble_critical_options o;
    if ((rc = sf__options_load(&o, opts, CRIT_OPTIONS_V1_SIZE, sizeof o, &crit_defaults,
                               "sf_ensemble_critical_options")))
        return rc;
    if (o.flags)
        return sf__fail(NULL, SF_EINVAL, "sf_ensemble_critical_options.flags=%u, need 0", o.flags);
    if ((rc = check_window(o.x_lo, o.x_hi, "control"))) return rc;
    if (ens->n == 0) return sf__fail(NULL, SF_ESTATE, "the ensemble is empty");
    sf_critical_options co;
    if ((rc = SF_CRITICAL_OPTIONS_DEFAULT(&co))) return rc;
    co.side = o.side;
    co.n_bootstrap = o.n_bootstrap;
    co.seed = o.seed;
    co.xc_lo = o.xc_lo;
    co.xc_hi = o.xc_hi;
    double *rows;
    size_t g;
    if ((rc = sf__ens_order_rows(ens, &rows, &g))) return rc;
    sf_critical_fit fm, fa;
    sf_critical_exponents r = {.struct_size = fit->struct_size};
    r.side = o.side;
    uint32_t w_mavg = 0;
    rc = fit_series(rows, g, SF_ENS_MMAX, &o, &co, &fm, &r.n_points, &r.weighted);
    if (rc) {
        free(rows);
        char why[SF__ERRMSG_LEN];
        snprintf(why, sizeof why, "%s", sf_last_error());
        return sf__fail(NULL, rc, "M_max fit over %u control values: %s", r.n_points, why);
    }
    r.mavg_status = fit_series(rows, g, SF_ENS_MAVG, &o, &co, &fa, &r.n_points_mavg, &w_mavg);
    free(rows);
    r.n_bootstrap = fm.n_bootstrap;
    r.xc = fm.xc;
    r.xc_err = fm.xc_err;
    if (o.side >= 0) {
        r.alpha_mmax = fm.exponent_above;
        r.alpha_mmax_err = fm.exponent_above_err;
    }
    if (o.side <= 0) { /* y ~ (x_c - x)^beta: the fit's exponent is -beta */
        r.beta_mmax = -fm.exponent_below;
        r.beta_mmax_err = fm.exponent_below_err;
    }
    r.chi2_dof_mmax = fm.chi2_dof;
    if (r.mavg_status == SF_OK) {
        r.xc_mavg = fa.xc;
        r.xc_mavg_err = fa.xc_err;
        if (o.side == SF_CRITICAL_BELOW) {
            r.gamma_mavg = fa.exponent_below;
            r.gamma_mavg_err = fa.exponent_below_err;
        } else {
            r.gamma_mavg = fa.exponent_above;
            r.gamma_mavg_err = fa.exponent_above_err;
        }
        if (o.side == SF_CRITICAL_BOTH) {
            r.gamma_mavg_below = fa.exponent_below;
            r.gamma_mavg_below_err = fa.exponent_below_err;
        }
        r.chi2_dof_mavg = fa.chi2_dof;
    }
    uint32_t size = fit->struct_size;
    memcpy(fit, &r, size);
    fit->struct_size = size;
    return SF_OK;
}

int sf_ensemble_fit_collapse(const sf_ensemble_t *ens, const sf_hist_options *hist,
                             uint32_t exclude_dust, double x_lo, double x_hi,
                             sf_collapse_fit *fit, double *curves, size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!ens || !fit || (curves && !n_out))
        return sf__fail(NULL, SF_EINVAL, "sf_ensemble_fit_collapse: %s is NULL",
                        !ens ? "ensemble" : !fit ? "fit" : "n_out");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_collapse_fit");
    if (rc) return rc;
    if ((rc = check_window(x_lo, x_hi, "control"))) return rc;
    if (exclude_dust > 1)
        return sf__fail(NULL, SF_EINVAL, "exclude_dust=%u, need 0 or 1", exclude_dust);
    if (ens->n == 0) return sf__fail(NULL, SF_ESTATE, "the ensemble is empty");
    if ((rc = sf__ens_need_values(ens, 0, 0, SF_ENS_VALUE_MASS))) return rc;
    sf_hist_options o;
    if ((rc = sf__ens_hist_options(ens, hist, SF_ENS_VALUE_MASS, exclude_dust, &o))) return rc;
    double *rows;
    size_t g;
    if ((rc = sf__ens_order_rows(ens, &rows, &g))) return rc;
    /* histogram rows of every curve, concatenated; empty bins dropped */
    size_t nb = 0, np = 0, nc = 0;
    double *m = NULL, *F = NULL, *ctl = NULL, *mavg = NULL, *h = NULL, *scaled = NULL;
    size_t *off = malloc((g + 1) * sizeof *off);
    mavg = malloc((g ? g : 1) * 2 * sizeof *mavg);
    if (!off || !mavg) goto nomem;
    ctl = mavg + g;
    off[0] = 0;
    for (size_t i = 0; i < g; i++) {
        const double *r = rows + i * SF_ENS_NCOL;
        double c = r[SF_ENS_CONTROL];
        if (!in_window(c, x_lo, x_hi) || !(r[SF_ENS_MAVG] > 0)) continue;
        rc = sf_ensemble_copy_histogram(ens, c, &o, exclude_dust, NULL, 0, &nb);
        if (rc == SF_EINVAL) continue; /* nothing left to bin at this value (all dust) */
        if (rc != SF_ERANGE) goto fail;
        double *hh = realloc(h, nb * SF_HIST_NCOL * sizeof *hh);
        double *mm = realloc(m, (np + nb) * 2 * sizeof *mm);
        if (hh) h = hh;
        if (mm) m = mm;
        if (!hh || !mm) goto nomem;
        if ((rc = sf_ensemble_copy_histogram(ens, c, &o, exclude_dust, h, nb, &nb))) goto fail;
        size_t start = np;
        for (size_t k = 0; k < nb; k++) {
            const double *b = h + k * SF_HIST_NCOL;
            if (!(b[SF_HIST_COUNT] > 0)) continue;
            m[2 * np] = b[SF_HIST_CENTER];
            m[2 * np + 1] = b[SF_HIST_DENSITY];
            np++;
        }
        if (np == start) continue;
        mavg[nc] = r[SF_ENS_MAVG];
        ctl[nc] = c;
        off[++nc] = np;
    }
    /* split the interleaved (m, F) pairs for the collapse call */
    double *mv = malloc((np ? np : 1) * 2 * sizeof *mv);
    scaled = malloc((np ? np : 1) * 2 * sizeof *scaled);
    if (!mv || !scaled) {
        free(mv);
        goto nomem;
    }
    F = mv + np;
    for (size_t k = 0; k < np; k++) {
        mv[k] = m[2 * k];
        F[k] = m[2 * k + 1];
    }
    free(m);
    m = mv;
    size_t need = np;
    if (n_out) *n_out = need;
    if (curves && cap < need) {
        rc = sf__fail(NULL, SF_ERANGE, "collapse has %zu curve points, buffer holds %zu", need,
                      cap);
        goto out;
    }
    sf_collapse_fit cf = {.struct_size = sizeof cf};
    if (nc < 2) {
        rc = sf__fail(NULL, SF_EINVAL, "collapse: %zu control values with <M> > 0 and a "
                      "non-empty F(m) in the window, need >= 2", nc);
        goto out;
    }
    if ((rc = sf_stats_fit_collapse(m, F, off, nc, mavg, &cf, scaled))) goto out;
    uint32_t size = fit->struct_size;
    memcpy(fit, &cf, size);
    fit->struct_size = size;
    if (curves)
        for (size_t c = 0; c < nc; c++)
            for (size_t k = off[c]; k < off[c + 1]; k++) {
                double *row = curves + k * SF_COLLAPSE_NCOL;
                row[SF_COLLAPSE_CONTROL] = ctl[c];
                row[SF_COLLAPSE_M] = m[k];
                row[SF_COLLAPSE_F] = F[k];
                row[SF_COLLAPSE_X] = scaled[2 * k];
                row[SF_COLLAPSE_Y] = scaled[2 * k + 1];
            }
    rc = SF_OK;
    goto out;
nomem:
    rc = sf__fail(NULL, SF_ENOMEM, "collapse over %zu control values", g);
    goto out;
fail:
out:
    free(scaled);
    free(h);
    free(m);
    free(off);
    free(mavg);
    free(rows);
    return rc;
}
