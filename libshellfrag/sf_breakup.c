/* The break-up handle: lifecycle, run, and the copy-out accessors (STYLE.md C8). */
#include <stdio.h>
#include <stdlib.h>

#include "sf_breakup_internal.h"

int sf_breakup_create(sf_breakup_t **out, const sf_breakup_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_breakup_create: out is NULL");
    *out = NULL;
    sf_breakup_options o;
    int rc = sf__breakup_options_load(&o, opts);
    if (rc) return rc;
    sf_breakup_t *bk = calloc(1, sizeof *bk);
    if (!bk) return sf__fail(NULL, SF_ENOMEM, "sf_breakup_create: handle");
    bk->opt = o;
    sf__breakup_tables_init(&bk->tab, &o);
    *out = bk;
    return SF_OK;
}

static void release_results(sf_breakup_t *bk)
{
    sf__bk_stats_free(&bk->st);
    free(bk->records);
    free(bk->u_init);
    bk->records = NULL;
    bk->u_init = NULL;
    bk->n_records = 0;
    bk->has_run = 0;
}

void sf_breakup_free(sf_breakup_t *bk)
{
    if (!bk) return;
    release_results(bk);
    free(bk);
}

const char *sf_breakup_errmsg(const sf_breakup_t *bk) { return bk ? bk->errmsg : ""; }

int sf_breakup_run(sf_breakup_t *bk)
{
    if (!bk) return sf__fail(NULL, SF_EINVAL, "sf_breakup_run: handle is NULL");
    bk->errmsg[0] = '\0';
    /* a fit with too few bins only gives NaN, but its helper records a message: put the
     * thread's previous message back on success so that sf_last_error() is not stale */
    char saved[SF__ERRMSG_LEN];
    snprintf(saved, sizeof saved, "%s", sf_last_error());
    const double t0 = sf__wall_seconds();
    sf__bk_stats st;
    memset(&st, 0, sizeof st);
    uint64_t *rec = NULL, *u = NULL;
    size_t n = 0;
    sf_breakup_results res;
    memset(&res, 0, sizeof res);
    res.struct_size = sizeof res;
    int rc = sf__breakup_simulate(&bk->opt, &bk->tab, &st, &rec, &u, &n, bk->errmsg);
    if (!rc) {
        rc = sf__breakup_fit(&bk->opt, &bk->tab, &st, &res);
        if (rc) sf__fail(bk->errmsg, rc, "%s", sf_last_error());
    }
    if (rc) { /* the previous results stay as they were */
        sf__bk_stats_free(&st);
        free(rec);
        free(u);
        return rc;
    }
    release_results(bk);
    bk->st = st;
    bk->records = rec;
    bk->u_init = u;
    bk->n_records = n;
    res.wall_seconds = sf__wall_seconds() - t0;
    bk->res = res;
    bk->has_run = 1;
    return sf__fail(NULL, SF_OK, "%s", saved);
}

int sf_breakup_get_options(const sf_breakup_t *bk, sf_breakup_options *out)
{
    if (!bk || !out) return sf__fail(NULL, SF_EINVAL, "sf_breakup_get_options: NULL argument");
    uint32_t s = out->struct_size;
    if (s < offsetof(sf_breakup_options, fit_s_large_max) + sizeof(double) || s > sizeof *out)
        return sf__fail(NULL, SF_EVERSION, "sf_breakup_options struct_size=%u unsupported, need %zu",
                        s, sizeof *out);
    memcpy(out, &bk->opt, s);
    out->struct_size = s;
    return SF_OK;
}

static int check_run(const sf_breakup_t *bk, const char *what)
{
    if (!bk) return sf__fail(NULL, SF_EINVAL, "%s: handle is NULL", what);
    if (!bk->has_run) return sf__fail(NULL, SF_ESTATE, "%s: call sf_breakup_run() first", what);
    return SF_OK;
}

int sf_breakup_get_results(const sf_breakup_t *bk, sf_breakup_results *out)
{
    int rc = check_run(bk, "sf_breakup_get_results");
    if (rc) return rc;
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_breakup_get_results: out is NULL");
    uint32_t s = out->struct_size;
    if (s < sizeof(uint32_t) * 2 || s > sizeof *out)
        return sf__fail(NULL, SF_EVERSION, "sf_breakup_results struct_size=%u unsupported, need %zu",
                        s, sizeof *out);
    memcpy(out, &bk->res, s);
    out->struct_size = s;
    return SF_OK;
}

int sf_breakup_copy_table(const sf_breakup_t *bk, int32_t which, double *buf, size_t cap,
                          size_t *n_out)
{
    int rc = check_run(bk, "sf_breakup_copy_table");
    if (rc) return rc;
    if (!n_out) return sf__fail(NULL, SF_EINVAL, "sf_breakup_copy_table: n_out is NULL");
    *n_out = 0;
    const sf__bk_tables *t = &bk->tab;
    const uint64_t *cnt;
    uint32_t nb;
    switch (which) {
    case SF_BREAKUP_TABLE_MASS: cnt = bk->st.hm; nb = t->nb_m; break;
    case SF_BREAKUP_TABLE_RG:
    case SF_BREAKUP_TABLE_MEAN_MASS: cnt = bk->st.hrg; nb = t->nb_rg; break;
    case SF_BREAKUP_TABLE_S: cnt = bk->st.hs; nb = t->nb_s; break;
    default:
        return sf__fail(NULL, SF_EINVAL, "table=%d, need 0..3 (enum sf_breakup_table)",
                        (int)which);
    }
    uint32_t first = 0, last = nb - 1;
    while (first < nb && !cnt[first]) first++;
    while (last > first && !cnt[last]) last--;
    size_t rows = first < nb ? (size_t)(last - first + 1) : 0;
    *n_out = rows;
    if (cap < rows)
        return sf__fail(NULL, SF_ERANGE, "table %d has %zu rows, buffer holds %zu", (int)which,
                        rows, cap);
    if (rows && !buf) return sf__fail(NULL, SF_EINVAL, "sf_breakup_copy_table: buf is NULL");
    const double nf = (double)bk->st.n_fragments;
    for (size_t r = 0; r < rows; r++) {
        uint32_t k = first + (uint32_t)r;
        double lo = sf__bk_edge(t, which, k), hi = sf__bk_edge(t, which, k + 1.0);
        double *row = buf + r * SF_BREAKUP_TABLE_COLS;
        row[0] = lo;
        row[1] = hi;
        row[2] = sf__bk_edge(t, which, k + 0.5);
        row[3] = (double)cnt[k];
        if (which == SF_BREAKUP_TABLE_MEAN_MASS)
            row[4] = cnt[k] ? sf__u192_to_double(&bk->st.msum[k]) * t->m_lo / (double)cnt[k] : NAN;
        else
            row[4] = (double)cnt[k] / ((hi - lo) * nf);
    }
    return SF_OK;
}

int sf_breakup_copy_generation_counts(const sf_breakup_t *bk, uint64_t *buf, size_t cap,
                                      size_t *n_out)
{
    int rc = check_run(bk, "sf_breakup_copy_generation_counts");
    if (rc) return rc;
    if (!n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_breakup_copy_generation_counts: n_out is NULL");
    size_t n = (size_t)bk->tab.G + 1;
    *n_out = n;
    if (cap < n)
        return sf__fail(NULL, SF_ERANGE, "generation counts: %zu values, buffer holds %zu", n,
                        cap);
    if (!buf) return sf__fail(NULL, SF_EINVAL, "sf_breakup_copy_generation_counts: buf is NULL");
    memcpy(buf, bk->st.gen, n * sizeof *buf);
    return SF_OK;
}

int sf_breakup_copy_fragments(const sf_breakup_t *bk, int32_t quantity, size_t first,
                              size_t count, double *buf)
{
    int rc = check_run(bk, "sf_breakup_copy_fragments");
    if (rc) return rc;
    if (bk->opt.mode != SF_BREAKUP_MODE_FULL)
        return sf__fail(NULL, SF_ESTATE, "sf_breakup_copy_fragments: needs mode=full, have stream");
    if (quantity < SF_BREAKUP_Q_A || quantity > SF_BREAKUP_Q_INITIAL)
        return sf__fail(NULL, SF_EINVAL, "quantity=%d, need 0..7 (enum sf_breakup_quantity)",
                        (int)quantity);
    if (first > bk->n_records || count > bk->n_records - first)
        return sf__fail(NULL, SF_ERANGE, "fragments %zu..%zu requested, have %zu", first,
                        first + count, bk->n_records);
    if (count && !buf) return sf__fail(NULL, SF_EINVAL, "sf_breakup_copy_fragments: buf is NULL");
    const double r = bk->opt.aspect_ratio, m0 = bk->opt.m0;
    for (size_t k = 0; k < count; k++) {
        uint64_t rec = bk->records[first + k], f = rec >> 12;
        int g = (int)(rec >> 6) & 63, i = (int)rec & 63;
        double m_init = m0 * ldexp((double)bk->u_init[f], -53);
        double a = ldexp(sqrt(m_init * r), -i), b = ldexp(sqrt(m_init / r), -(g - i));
        double m = ldexp(m_init, -g), v = 0;
        switch (quantity) {
        case SF_BREAKUP_Q_A: v = a; break;
        case SF_BREAKUP_Q_B: v = b; break;
        case SF_BREAKUP_Q_MASS: v = m; break;
        case SF_BREAKUP_Q_PERIMETER: v = 2.0 * (a + b); break;
        case SF_BREAKUP_Q_RG: v = hypot(a, b) / (2.0 * sqrt(3.0)); break;
        case SF_BREAKUP_Q_S: v = hypot(a, b) / (2.0 * sqrt(3.0)) * 2.0 * (a + b) / m; break;
        case SF_BREAKUP_Q_GENERATION: v = g; break;
        default: v = (double)f; break;
        }
        buf[k] = v;
    }
    return SF_OK;
}

size_t sf_breakup_memory_bytes(const sf_breakup_t *bk)
{
    if (!bk) return 0;
    size_t b = sizeof *bk;
    if (bk->has_run) {
        const sf__bk_tables *t = &bk->tab;
        b += (size_t)(t->nb_m + t->nb_rg + t->nb_s) * sizeof(uint64_t) +
             (size_t)t->nb_rg * sizeof(sf__u192);
        b += bk->n_records * sizeof *bk->records;
        if (bk->u_init) b += (size_t)bk->opt.n_initial * sizeof *bk->u_init;
    }
    return b;
}

int sf_breakup_rectangle(double a, double b, double *mass, double *perimeter, double *rg,
                         double *s)
{
    if (!(a > 0) || !(b > 0) || !sf__finite(a) || !sf__finite(b))
        return sf__fail(NULL, SF_EINVAL, "rectangle a=%g b=%g, need finite sides > 0", a, b);
    double m = a * b, A = 2.0 * (a + b), R = hypot(a, b) / (2.0 * sqrt(3.0));
    if (mass) *mass = m;
    if (perimeter) *perimeter = A;
    if (rg) *rg = R;
    if (s) *s = R * A / m;
    return SF_OK;
}
