/* Analysis of a sweep's ensemble: the critical point (with the bracket chosen from the
 * data as the paper does), the data collapse above it, and the CSV tables for the
 * gallery's Fig. 7 and Fig. 8 scripts. */
#include <stdio.h>
#include <stdlib.h>

#include "sf_sweep_internal.h"

/* Index of the sweep value whose control is c (controls are distinct); n_values if none. */
static size_t value_of(const sf_sweep_t *sw, double c)
{
    for (size_t k = 0; k < sw->n_values; k++)
        if (sw->controls[k] == c) return k;
    return sw->n_values;
}

/* Copy-out with allocation: query the size, allocate, fill. */
static int order_rows(const sf_ensemble_t *ens, double **rows, size_t *g)
{
    *rows = NULL;
    int rc = sf_ensemble_copy_order_parameters(ens, NULL, 0, g);
    if (rc != SF_ERANGE) return rc ? rc : sf__fail(NULL, SF_ESTATE, "the ensemble is empty");
    *rows = malloc(*g * SF_ENS_NCOL * sizeof **rows);
    if (!*rows) return sf__fail(NULL, SF_ENOMEM, "no memory for %zu order-parameter rows", *g);
    rc = sf_ensemble_copy_order_parameters(ens, *rows, *g, g);
    if (rc) {
        free(*rows);
        *rows = NULL;
    }
    return rc;
}

/* The paper's choice of window and bracket (see sf_sweep_analyse in sf_sweep.h). */
static void critical_window(const sf_sweep_t *sw, const double *rows, size_t g,
                            sf_ensemble_critical_options *co)
{
    co->n_bootstrap = sw->opts.n_bootstrap;
    if (sw->opts.load == SF_SWEEP_IMPACT) {
        size_t kmax = 0;
        for (size_t i = 1; i < g; i++)
            if (rows[i * SF_ENS_NCOL + SF_ENS_MAVG] > rows[kmax * SF_ENS_NCOL + SF_ENS_MAVG])
                kmax = i;
        co->side = SF_CRITICAL_BOTH;
        double lo = rows[(kmax ? kmax - 1 : 0) * SF_ENS_NCOL + SF_ENS_CONTROL];
        double hi = rows[(kmax + 1 < g ? kmax + 1 : g - 1) * SF_ENS_NCOL + SF_ENS_CONTROL];
        /* strictly between the grid points: no point may sit on x_c (log|x - x_c|) */
        co->xc_lo = hi > lo ? lo + 1e-3 * (hi - lo) : 0;
        co->xc_hi = hi > lo ? hi - 1e-3 * (hi - lo) : 0;
        return;
    }
    co->side = SF_CRITICAL_ABOVE;
    size_t last_intact = g;
    for (size_t i = 0; i < g; i++)
        if (rows[i * SF_ENS_NCOL + SF_ENS_MMAX] > 0.99) last_intact = i;
    if (last_intact == g || last_intact + 1 >= g) return; /* automatic bracket, all points */
    double lo = rows[last_intact * SF_ENS_NCOL + SF_ENS_CONTROL];
    double first = rows[(last_intact + 1) * SF_ENS_NCOL + SF_ENS_CONTROL];
    co->x_lo = first;
    co->x_hi = rows[(g - 1) * SF_ENS_NCOL + SF_ENS_CONTROL];
    co->xc_lo = lo + 1e-3 * (first - lo);
    co->xc_hi = first - 1e-3 * (first - lo);
}

static void nan_summary(sf_sweep_summary *s)
{
    double *f[] = {&s->xc, &s->xc_err, &s->alpha_mmax, &s->alpha_mmax_err, &s->beta_mmax,
                   &s->beta_mmax_err, &s->gamma_mavg, &s->gamma_mavg_err, &s->gamma_mavg_below,
                   &s->gamma_mavg_below_err, &s->delta_collapse, &s->delta_collapse_err};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) *f[i] = NAN;
}

/* ---- tables ---- */

typedef struct {
    const sf_sweep_t *sw;
    const sf_ensemble_t *ens;
    const double *rows; /* order parameters, g rows */
    size_t g;
    const double *data; /* realizations, histogram or collapse rows */
    const uint64_t *ids;
    const size_t *offsets; /* histogram rows per control value: [g + 1] */
    size_t n;
} table_ctx;

static const char *const order_names[SF_ENS_NCOL] = {
    "control", "n", "mmax", "mmax_err", "m2nd", "m2nd_err", "nfrag", "nfrag_err", "ndust",
    "ndust_err", "mavg", "mavg_err", "mavg_all", "mavg_all_err", "dust_frac", "dust_frac_err",
    "mtot", "mtot_err"};

static int write_order(FILE *f, const void *ctx)
{
    const table_ctx *t = ctx;
    fprintf(f, "value");
    for (int c = 0; c < SF_ENS_NCOL; c++) fprintf(f, ",%s", order_names[c]);
    fprintf(f, "\n");
    for (size_t i = 0; i < t->g; i++) {
        const double *r = t->rows + i * SF_ENS_NCOL;
        fprintf(f, "%.17g", sf_sweep_value(t->sw, value_of(t->sw, r[0])));
        for (int c = 0; c < SF_ENS_NCOL; c++) fprintf(f, ",%.17g", r[c]);
        fprintf(f, "\n");
    }
    return SF_OK;
}

static int write_realizations(FILE *f, const void *ctx)
{
    const table_ctx *t = ctx;
    fprintf(f, "value,control,realization,seed,nfrag,ndust,mmax,m2nd,mavg,mavg_all,dust_frac,"
               "mtot\n");
    for (size_t i = 0; i < t->n; i++) {
        const double *r = t->data + i * SF_ENS_REAL_NCOL;
        size_t k = value_of(t->sw, r[SF_ENS_REAL_CONTROL]);
        fprintf(f, "%.17g,%.17g,%llu,%llu", sf_sweep_value(t->sw, k), r[SF_ENS_REAL_CONTROL],
                (unsigned long long)t->ids[i],
                (unsigned long long)sf_sweep_seed(t->sw->opts.base_seed, (uint32_t)k,
                                                  (uint32_t)t->ids[i]));
        for (int c = SF_ENS_REAL_NFRAG; c < SF_ENS_REAL_NCOL; c++)
            fprintf(f, ",%.17g", r[c]);
        fprintf(f, "\n");
    }
    return SF_OK;
}

static int write_fm(FILE *f, const void *ctx)
{
    const table_ctx *t = ctx;
    fprintf(f, "value,control,lo,hi,center,count,density,err\n");
    for (size_t i = 0; i < t->g; i++) {
        double c = t->rows[i * SF_ENS_NCOL + SF_ENS_CONTROL];
        double v = sf_sweep_value(t->sw, value_of(t->sw, c));
        for (size_t b = t->offsets[i]; b < t->offsets[i + 1]; b++) {
            const double *h = t->data + b * SF_HIST_NCOL;
            fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", v, c, h[SF_HIST_LO],
                    h[SF_HIST_HI], h[SF_HIST_CENTER], h[SF_HIST_COUNT], h[SF_HIST_DENSITY],
                    h[SF_HIST_ERR]);
        }
    }
    return SF_OK;
}

static int write_collapse(FILE *f, const void *ctx)
{
    const table_ctx *t = ctx;
    fprintf(f, "value,control,m,F,x,y\n");
    for (size_t i = 0; i < t->n; i++) {
        const double *r = t->data + i * SF_COLLAPSE_NCOL;
        fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                sf_sweep_value(t->sw, value_of(t->sw, r[SF_COLLAPSE_CONTROL])),
                r[SF_COLLAPSE_CONTROL], r[SF_COLLAPSE_M], r[SF_COLLAPSE_F], r[SF_COLLAPSE_X],
                r[SF_COLLAPSE_Y]);
    }
    return SF_OK;
}

static int write_table(const char *dir, const char *name, sf__write_body_fn fn,
                       const table_ctx *t)
{
    size_t len = strlen(dir) + strlen(name) + 2;
    char *path = malloc(len);
    if (!path) return sf__fail(NULL, SF_ENOMEM, "sf_sweep_analyse: no memory for a path");
    snprintf(path, len, "%s/%s", dir, name);
    int rc = sf__atomic_write(path, fn, t, NULL, "sf_sweep_analyse");
    free(path);
    return rc;
}

/* F(m) of every control value on the ensemble's common bins, concatenated. */
static int histograms(const sf_ensemble_t *ens, const sf_hist_options *ho, const double *rows,
                      size_t g, double **data, size_t *offsets)
{
    *data = NULL;
    offsets[0] = 0;
    for (size_t i = 0; i < g; i++) {
        size_t nb = 0;
        double c = rows[i * SF_ENS_NCOL + SF_ENS_CONTROL];
        int rc = sf_ensemble_copy_histogram(ens, c, ho, 0, NULL, 0, &nb);
        if (rc != SF_ERANGE && rc != SF_OK) nb = 0; /* nothing to bin at this value */
        double *d = nb ? realloc(*data, (offsets[i] + nb) * SF_HIST_NCOL * sizeof *d) : *data;
        if (nb && !d) return sf__fail(NULL, SF_ENOMEM, "no memory for F(m) tables");
        *data = d;
        if (nb && (rc = sf_ensemble_copy_histogram(ens, c, ho, 0, d + offsets[i] * SF_HIST_NCOL,
                                                   nb, &nb)))
            return rc;
        offsets[i + 1] = offsets[i] + nb;
    }
    return SF_OK;
}

static int write_tables(const sf_sweep_t *sw, const sf_ensemble_t *ens, const char *dir,
                        const double *rows, size_t g, const sf_hist_options *ho, double x_lo,
                        double x_hi)
{
    table_ctx t = {.sw = sw, .ens = ens, .rows = rows, .g = g};
    int rc = write_table(dir, "order_parameters.csv", write_order, &t);
    if (rc) return rc;
    size_t n = 0;
    if ((rc = sf_ensemble_copy_realizations(ens, NULL, NULL, 0, &n)) != SF_ERANGE && rc) return rc;
    double *real = malloc(n * SF_ENS_REAL_NCOL * sizeof *real);
    uint64_t *ids = malloc(n * sizeof *ids);
    if (!real || !ids) rc = sf__fail(NULL, SF_ENOMEM, "no memory for %zu realizations", n);
    else rc = sf_ensemble_copy_realizations(ens, ids, real, n, &n);
    t.data = real;
    t.ids = ids;
    t.n = n;
    if (!rc) rc = write_table(dir, "realizations.csv", write_realizations, &t);
    free(real);
    free(ids);
    if (rc) return rc;

    size_t *off = malloc((g + 1) * sizeof *off);
    double *h = NULL;
    if (!off) return sf__fail(NULL, SF_ENOMEM, "no memory for F(m) tables");
    rc = histograms(ens, ho, rows, g, &h, off);
    t.data = h;
    t.offsets = off;
    if (!rc) rc = write_table(dir, "fm.csv", write_fm, &t);
    free(h);
    free(off);
    if (rc) return rc;

    /* collapse curves: empty table when the fit is impossible */
    sf_collapse_fit cf = {.struct_size = sizeof cf};
    double *curves = NULL;
    n = 0;
    if (sf_ensemble_fit_collapse(ens, ho, 0, x_lo, x_hi, &cf, NULL, 0, &n) == SF_OK && n) {
        curves = malloc(n * SF_COLLAPSE_NCOL * sizeof *curves);
        if (!curves) return sf__fail(NULL, SF_ENOMEM, "no memory for the collapse table");
        if (sf_ensemble_fit_collapse(ens, ho, 0, x_lo, x_hi, &cf, curves, n, &n) != SF_OK) n = 0;
    } else {
        n = 0;
    }
    t.data = curves;
    t.n = n;
    rc = write_table(dir, "collapse.csv", write_collapse, &t);
    free(curves);
    return rc;
}

int sf_sweep_analyse(const sf_sweep_t *sw, const sf_ensemble_t *ens, const char *dir,
                     sf_sweep_summary *sum)
{
    if (!sw || !ens || !sum)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_analyse: %s is NULL",
                        !sw ? "sw" : !ens ? "ens" : "sum");
    if (sum->struct_size != sizeof *sum)
        return sf__fail(NULL, SF_EVERSION, "sf_sweep_analyse: summary struct_size=%u, need %zu",
                        sum->struct_size, sizeof *sum);
    if (sf_ensemble_count(ens) == 0)
        return sf__fail(NULL, SF_ESTATE, "sf_sweep_analyse: the ensemble is empty");
    double *rows;
    size_t g;
    int rc = order_rows(ens, &rows, &g);
    if (rc) return rc;
    sf_sweep_summary s;
    memset(&s, 0, sizeof s);
    s.struct_size = sizeof s;
    s.load = sw->opts.load;
    s.n_controls = (uint32_t)g;
    s.n_realizations = (uint32_t)sf_ensemble_count(ens);
    nan_summary(&s);

    sf_ensemble_critical_options co;
    if ((rc = SF_ENSEMBLE_CRITICAL_OPTIONS_DEFAULT(&co))) goto out;
    critical_window(sw, rows, g, &co);
    sf_critical_exponents ce = {.struct_size = sizeof ce};
    s.critical_status = sf_ensemble_fit_critical(ens, &co, &ce);
    if (s.critical_status == SF_OK) {
        s.n_points = ce.n_points;
        s.xc = ce.xc;
        s.xc_err = ce.xc_err;
        s.alpha_mmax = ce.alpha_mmax;
        s.alpha_mmax_err = ce.alpha_mmax_err;
        if (co.side == SF_CRITICAL_BOTH) {
            s.beta_mmax = ce.beta_mmax;
            s.beta_mmax_err = ce.beta_mmax_err;
        }
        if (ce.mavg_status == SF_OK) {
            s.gamma_mavg = ce.gamma_mavg;
            s.gamma_mavg_err = ce.gamma_mavg_err;
            if (co.side == SF_CRITICAL_BOTH) {
                s.gamma_mavg_below = ce.gamma_mavg_below;
                s.gamma_mavg_below_err = ce.gamma_mavg_below_err;
            }
        }
    }
    /* collapse above x_c (all curves without a critical point) */
    double x_lo = 0, x_hi = 0;
    if (s.critical_status == SF_OK) {
        x_lo = nextafter(s.xc, INFINITY);
        x_hi = rows[(g - 1) * SF_ENS_NCOL + SF_ENS_CONTROL];
        if (!(x_hi >= x_lo)) x_lo = x_hi = 0;
    }
    sf_hist_options ho;
    if ((rc = SF_HIST_OPTIONS_DEFAULT(&ho))) goto out;
    ho.base = sw->opts.hist_base;
    sf_collapse_fit cf = {.struct_size = sizeof cf};
    size_t n_rows = 0;
    s.collapse_status = sf_ensemble_fit_collapse(ens, &ho, 0, x_lo, x_hi, &cf, NULL, 0, &n_rows);
    if (s.collapse_status == SF_OK) {
        s.delta_collapse = cf.delta;
        s.delta_collapse_err = cf.delta_err;
        for (size_t i = 0; i < g; i++) {
            const double *r = rows + i * SF_ENS_NCOL;
            if (r[SF_ENS_MAVG] > 0 && ((x_lo == 0 && x_hi == 0) || r[0] >= x_lo)) s.n_curves++;
        }
    }
    if (dir) rc = write_tables(sw, ens, dir, rows, g, &ho, x_lo, x_hi);
    if (!rc) *sum = s;
out:
    free(rows);
    return rc;
}
