/*
 * Statistics of an ensemble, computed on demand from its records in key order:
 * order-parameter means and standard errors per control value, pooled per-fragment
 * values, F(m), f(S), <m> against R_g, and the shape exponents.
 */
#include <stdio.h>
#include <stdlib.h>

#include "sf_ensemble_internal.h"
#include "sf_stats_internal.h"

int sf__ens_order_rows(const sf_ensemble_t *ens, double **rows_out, size_t *n_groups)
{
    *rows_out = NULL;
    *n_groups = 0;
    size_t g = 0;
    for (size_t i = 0; i < ens->n; i++)
        g += i == 0 || ens->rec[i]->control != ens->rec[i - 1]->control;
    double *rows = malloc((g ? g : 1) * SF_ENS_NCOL * sizeof *rows);
    if (!rows) return sf__fail(NULL, SF_ENOMEM, "order parameters of %zu control values", g);
    /* quantity q of the output sits at column 2 + 2q; its source column in a record */
    static const int src[8] = {SF_ENS_REAL_MMAX, SF_ENS_REAL_M2ND,     SF_ENS_REAL_NFRAG,
                               SF_ENS_REAL_NDUST, SF_ENS_REAL_MAVG,     SF_ENS_REAL_MAVG_ALL,
                               SF_ENS_REAL_DUST_FRAC, SF_ENS_REAL_MTOT};
    size_t row = 0;
    for (size_t a = 0; a < ens->n;) {
        size_t b = a;
        while (b < ens->n && ens->rec[b]->control == ens->rec[a]->control) b++;
        double *r = rows + row * SF_ENS_NCOL, cnt = (double)(b - a);
        r[SF_ENS_CONTROL] = ens->rec[a]->control;
        r[SF_ENS_N] = cnt;
        for (int q = 0; q < 8; q++) {
            /* two passes in key order: mean, then the squared deviations */
            double s = 0, ss = 0;
            for (size_t k = a; k < b; k++) s += ens->rec[k]->row[src[q]];
            double mean = s / cnt;
            for (size_t k = a; k < b; k++) {
                double d = ens->rec[k]->row[src[q]] - mean;
                ss += d * d;
            }
            r[2 + 2 * q] = mean;
            r[3 + 2 * q] = b - a > 1 ? sqrt(ss / (cnt - 1) / cnt) : 0.0;
        }
        row++;
        a = b;
    }
    *rows_out = rows;
    *n_groups = g;
    return SF_OK;
}

int sf_ensemble_copy_order_parameters(const sf_ensemble_t *ens, double *buf, size_t cap,
                                      size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!ens || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_ensemble_copy_order_parameters: %s is NULL",
                        ens ? "n_out" : "ensemble");
    if (ens->n == 0) return sf__fail(NULL, SF_ESTATE, "the ensemble is empty");
    double *rows;
    size_t g;
    int rc = sf__ens_order_rows(ens, &rows, &g);
    if (rc) return rc;
    *n_out = g;
    if (!buf || cap < g) {
        free(rows);
        return sf__fail(NULL, SF_ERANGE, "%zu control values, buffer holds %zu rows", g,
                        buf ? cap : 0);
    }
    memcpy(buf, rows, g * SF_ENS_NCOL * sizeof *rows);
    free(rows);
    return SF_OK;
}

int sf_ensemble_write_csv(const sf_ensemble_t *ens, const char *path)
{
    if (!ens || !path)
        return sf__fail(NULL, SF_EINVAL, "sf_ensemble_write_csv: %s is NULL",
                        ens ? "path" : "ensemble");
    if (ens->n == 0) return sf__fail(NULL, SF_ESTATE, "the ensemble is empty");
    double *rows;
    size_t g;
    int rc = sf__ens_order_rows(ens, &rows, &g);
    if (rc) return rc;
    char comment[160];
    snprintf(comment, sizeof comment,
             "libshellfrag %s ensemble: %zu realizations at %zu control values; <M> %s the "
             "largest fragment", sf_version_string(), ens->n, g,
             ens->opts.include_largest ? "includes" : "excludes");
    rc = sf_stats_write_csv(path, comment,
                            "control,n,mmax,mmax_err,m2nd,m2nd_err,n_fragments,n_fragments_err,"
                            "n_dust,n_dust_err,mavg,mavg_err,mavg_all,mavg_all_err,dust_frac,"
                            "dust_frac_err,m_tot,m_tot_err",
                            rows, g, SF_ENS_NCOL);
    free(rows);
    return rc;
}

static const char *value_name(int32_t which)
{
    return which == SF_ENS_VALUE_MASS ? "mass" : which == SF_ENS_VALUE_RG ? "R_g" : "shape S";
}

int sf__ens_need_values(const sf_ensemble_t *ens, size_t a, size_t b, int32_t which)
{
    if (which < SF_ENS_VALUE_MASS || which > SF_ENS_VALUE_SHAPE)
        return sf__fail(NULL, SF_EINVAL, "which=%d, need 0 (mass), 1 (R_g) or 2 (shape)",
                        (int)which);
    if (!ens->opts.keep_fragments)
        return sf__fail(NULL, SF_ESTATE, "per-fragment values need an ensemble created with "
                                         "keep_fragments=1");
    for (size_t k = a; k < b; k++) {
        const sf__ens_real *r = ens->rec[k];
        if ((which == SF_ENS_VALUE_RG && !r->rg) || (which == SF_ENS_VALUE_SHAPE && !r->shape))
            return sf__fail(NULL, SF_ESTATE, "realization %llu at control %.17g has no %s",
                            (unsigned long long)r->id, r->control, value_name(which));
    }
    return SF_OK;
}

static const double *values_of(const sf__ens_real *r, int32_t which)
{
    return which == SF_ENS_VALUE_MASS ? r->mass : which == SF_ENS_VALUE_RG ? r->rg : r->shape;
}

int sf__ens_gather(const sf_ensemble_t *ens, size_t a, size_t b, int32_t which,
                   uint32_t exclude_dust, double **out, double **mass_out, size_t *n_out)
{
    *out = NULL;
    if (mass_out) *mass_out = NULL;
    *n_out = 0;
    size_t n = 0;
    for (size_t k = a; k < b; k++) {
        const sf__ens_real *r = ens->rec[k];
        for (size_t f = 0; f < r->n; f++) n += !(exclude_dust && r->dust[f]);
    }
    double *v = malloc((n ? n : 1) * (mass_out ? 2 : 1) * sizeof *v);
    if (!v) return sf__fail(NULL, SF_ENOMEM, "pooling %zu fragment values", n);
    double *m = mass_out ? v + n : NULL;
    size_t j = 0;
    for (size_t k = a; k < b; k++) {
        const sf__ens_real *r = ens->rec[k];
        const double *x = values_of(r, which);
        for (size_t f = 0; f < r->n; f++) {
            if (exclude_dust && r->dust[f]) continue;
            if (m) m[j] = r->mass[f];
            v[j++] = x[f];
        }
    }
    *out = v;
    if (mass_out) *mass_out = m;
    *n_out = n;
    return SF_OK;
}

/* Common preamble of the per-fragment queries: validate, select, check the data. */
static int prepare(const sf_ensemble_t *ens, double control, int32_t which,
                   uint32_t exclude_dust, size_t *a, size_t *b, const char *fn)
{
    if (!ens) return sf__fail(NULL, SF_EINVAL, "%s: ensemble is NULL", fn);
    if (exclude_dust > 1)
        return sf__fail(NULL, SF_EINVAL, "exclude_dust=%u, need 0 or 1", exclude_dust);
    if (!isnan(control) && !sf__finite(control))
        return sf__fail(NULL, SF_EINVAL, "control=%g, need finite or NaN (all)", control);
    int rc = sf__ens_select(ens, control, a, b);
    if (rc) return rc;
    return sf__ens_need_values(ens, *a, *b, which);
}

int sf_ensemble_copy_values(const sf_ensemble_t *ens, double control, int32_t which,
                            uint32_t exclude_dust, double *buf, size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!n_out) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_copy_values: n_out is NULL");
    size_t a, b;
    int rc = prepare(ens, control, which, exclude_dust, &a, &b, "sf_ensemble_copy_values");
    if (rc) return rc;
    size_t n = 0;
    for (size_t k = a; k < b; k++)
        for (size_t f = 0; f < ens->rec[k]->n; f++) n += !(exclude_dust && ens->rec[k]->dust[f]);
    *n_out = n;
    if (n == 0) return SF_OK;
    if (!buf || cap < n)
        return sf__fail(NULL, SF_ERANGE, "%zu values, buffer holds %zu", n, buf ? cap : 0);
    size_t j = 0;
    for (size_t k = a; k < b; k++) {
        const sf__ens_real *r = ens->rec[k];
        const double *x = values_of(r, which);
        for (size_t f = 0; f < r->n; f++)
            if (!(exclude_dust && r->dust[f])) buf[j++] = x[f];
    }
    return SF_OK;
}

int sf__ens_hist_options(const sf_ensemble_t *ens, const sf_hist_options *user, int32_t which,
                         uint32_t exclude_dust, sf_hist_options *o)
{
    int rc = sf__hist_options_load(o, user);
    if (rc) return rc;
    if (o->lo > 0 && o->hi > 0) return SF_OK;
    /* automatic edges over the whole ensemble: every control value gets the same bins */
    double dust = which == SF_ENS_VALUE_MASS ? o->dust_mass : 0.0;
    double lo = INFINITY, hi = 0;
    for (size_t k = 0; k < ens->n; k++) {
        const sf__ens_real *r = ens->rec[k];
        const double *x = values_of(r, which);
        if (!x) continue;
        for (size_t f = 0; f < r->n; f++) {
            if ((exclude_dust && r->dust[f]) || !(x[f] > 0) || x[f] <= dust) continue;
            if (x[f] < lo) lo = x[f];
            if (x[f] > hi) hi = x[f];
        }
    }
    if (!(hi > 0)) return SF_OK; /* nothing to bin: the histogram call reports it */
    if (!(o->lo > 0)) o->lo = lo;
    if (!(o->hi > 0)) o->hi = hi * (1.0 + 1e-12);
    if (!(o->hi > o->lo)) o->hi = o->lo * o->base;
    return SF_OK;
}

/* Histogram of one quantity over the selection, as sf_stats_histogram rows. */
static int ens_histogram(const sf_ensemble_t *ens, double control, const sf_hist_options *hist,
                         int32_t which, uint32_t exclude_dust, double *out, size_t cap,
                         size_t *n_out, const char *fn)
{
    if (n_out) *n_out = 0;
    if (!n_out) return sf__fail(NULL, SF_EINVAL, "%s: n_out is NULL", fn);
    size_t a, b, n;
    int rc = prepare(ens, control, which, exclude_dust, &a, &b, fn);
    if (rc) return rc;
    sf_hist_options o;
    if ((rc = sf__ens_hist_options(ens, hist, which, exclude_dust, &o))) return rc;
    if (which != SF_ENS_VALUE_MASS) o.dust_mass = 0;
    o.n_realizations = (double)(b - a);
    double *v;
    if ((rc = sf__ens_gather(ens, a, b, which, exclude_dust, &v, NULL, &n))) return rc;
    rc = sf_stats_histogram(v, n, &o, out, cap, n_out);
    free(v);
    return rc;
}

int sf_ensemble_copy_histogram(const sf_ensemble_t *ens, double control,
                               const sf_hist_options *hist, uint32_t exclude_dust, double *out,
                               size_t cap, size_t *n_out)
{
    return ens_histogram(ens, control, hist, SF_ENS_VALUE_MASS, exclude_dust, out, cap, n_out,
                         "sf_ensemble_copy_histogram");
}

int sf_ensemble_copy_shape_histogram(const sf_ensemble_t *ens, double control,
                                     const sf_hist_options *hist, uint32_t exclude_dust,
                                     double *out, size_t cap, size_t *n_out)
{
    return ens_histogram(ens, control, hist, SF_ENS_VALUE_SHAPE, exclude_dust, out, cap, n_out,
                         "sf_ensemble_copy_shape_histogram");
}

/* Binned <m>(R_g) rows into a new array. */
static int mass_vs_rg(const sf_ensemble_t *ens, double control, const sf_hist_options *hist,
                      uint32_t exclude_dust, double **rows, size_t *n_rows, const char *fn)
{
    *rows = NULL;
    *n_rows = 0;
    size_t a, b, n;
    int rc = prepare(ens, control, SF_ENS_VALUE_RG, exclude_dust, &a, &b, fn);
    if (rc) return rc;
    sf_hist_options o;
    if ((rc = sf__ens_hist_options(ens, hist, SF_ENS_VALUE_RG, exclude_dust, &o))) return rc;
    double *rg, *m;
    if ((rc = sf__ens_gather(ens, a, b, SF_ENS_VALUE_RG, exclude_dust, &rg, &m, &n))) return rc;
    size_t need = 0;
    rc = sf_stats_binned_mean(rg, m, n, &o, NULL, 0, &need);
    if (rc == SF_ERANGE) {
        double *r = malloc((need ? need : 1) * SF_BINNED_NCOL * sizeof *r);
        if (!r) rc = sf__fail(NULL, SF_ENOMEM, "%zu R_g bins", need);
        else if ((rc = sf_stats_binned_mean(rg, m, n, &o, r, need, &need))) free(r);
        else {
            *rows = r;
            *n_rows = need;
        }
    }
    free(rg);
    return rc;
}

int sf_ensemble_copy_mass_vs_rg(const sf_ensemble_t *ens, double control,
                                const sf_hist_options *hist, uint32_t exclude_dust, double *out,
                                size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!n_out) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_copy_mass_vs_rg: n_out is NULL");
    double *rows;
    size_t nr;
    int rc = mass_vs_rg(ens, control, hist, exclude_dust, &rows, &nr, "sf_ensemble_copy_mass_vs_rg");
    if (rc) return rc;
    *n_out = nr;
    if (!out || cap < nr) {
        free(rows);
        return sf__fail(NULL, SF_ERANGE, "%zu R_g bins, buffer holds %zu", nr, out ? cap : 0);
    }
    memcpy(out, rows, nr * SF_BINNED_NCOL * sizeof *rows);
    free(rows);
    return SF_OK;
}

int sf_ensemble_fit_alpha_shape(const sf_ensemble_t *ens, double control,
                                const sf_hist_options *hist, uint32_t exclude_dust,
                                double rg_min, double rg_max, sf_ls_fit *fit)
{
    if (!fit) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_fit_alpha_shape: fit is NULL");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_ls_fit");
    if (rc) return rc;
    if (isnan(rg_min) || isnan(rg_max) || !(rg_max > rg_min))
        return sf__fail(NULL, SF_EINVAL, "R_g window [%g, %g], need rg_min < rg_max", rg_min,
                        rg_max);
    double *rows;
    size_t nr;
    if ((rc = mass_vs_rg(ens, control, hist, exclude_dust, &rows, &nr,
                         "sf_ensemble_fit_alpha_shape")))
        return rc;
    /* the window selects bins by centre; the fit uses each bin's mean R_g and mean m */
    double *buf = malloc(3 * (nr ? nr : 1) * sizeof *buf);
    if (!buf) {
        free(rows);
        return sf__fail(NULL, SF_ENOMEM, "alpha_shape fit over %zu bins", nr);
    }
    double *x = buf, *y = buf + nr, *w = buf + 2 * nr;
    size_t k = 0;
    for (size_t i = 0; i < nr; i++) {
        const double *r = rows + i * SF_BINNED_NCOL;
        if (r[SF_BINNED_CENTER] < rg_min || r[SF_BINNED_CENTER] > rg_max) continue;
        x[k] = r[SF_BINNED_XMEAN];
        y[k] = r[SF_BINNED_MEAN];
        w[k++] = r[SF_BINNED_COUNT];
    }
    free(rows);
    rc = sf_stats_fit_loglog(x, y, w, k, 0.0, INFINITY, fit);
    free(buf);
    return rc;
}

int sf_ensemble_fit_beta_shape(const sf_ensemble_t *ens, double control,
                               const sf_hist_options *hist, uint32_t exclude_dust, double s_min,
                               double s_max, sf_ls_fit *fit)
{
    if (!fit) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_fit_beta_shape: fit is NULL");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_ls_fit");
    if (rc) return rc;
    if (isnan(s_min) || isnan(s_max) || !(s_max > s_min))
        return sf__fail(NULL, SF_EINVAL, "S window [%g, %g], need s_min < s_max", s_min, s_max);
    size_t a, b, n;
    if ((rc = prepare(ens, control, SF_ENS_VALUE_SHAPE, exclude_dust, &a, &b,
                      "sf_ensemble_fit_beta_shape")))
        return rc;
    sf_hist_options o;
    if ((rc = sf__ens_hist_options(ens, hist, SF_ENS_VALUE_SHAPE, exclude_dust, &o))) return rc;
    o.dust_mass = 0;
    o.n_realizations = (double)(b - a);
    double *v;
    if ((rc = sf__ens_gather(ens, a, b, SF_ENS_VALUE_SHAPE, exclude_dust, &v, NULL, &n)))
        return rc;
    rc = sf_stats_fit_powerlaw_ls(v, n, &o, s_min, s_max, fit);
    free(v);
    return rc;
}
