/*
 * Ensemble handle: options, records kept sorted by (control, id), adding one
 * realization (from a fragment set or plain arrays), merging, and the simple accessors.
 * Sorted, unique keys are what make every result independent of the order of additions
 * and merges: the statistics always walk the records in key order.
 */
#include <stdio.h>
#include <stdlib.h>

#include "sf_ensemble_internal.h"

_Static_assert(sizeof(sf_ensemble_options) == 24, "ABI: sf_ensemble_options layout of 0.1.0");
#define ENS_OPTIONS_V1_SIZE (offsetof(sf_ensemble_options, dust_mass) + sizeof(double))

static const sf_ensemble_options ens_defaults = {
    .struct_size = sizeof(sf_ensemble_options),
    .include_largest = 0,
    .dust_max_nodes = 1,
    .keep_fragments = 1,
    .dust_mass = 0.0,
};

int sf_ensemble_options_default(sf_ensemble_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, ENS_OPTIONS_V1_SIZE, sizeof *opts,
                               &ens_defaults, "sf_ensemble_options");
}

int sf_ensemble_create(sf_ensemble_t **out, const sf_ensemble_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_create: out is NULL");
    *out = NULL;
    sf_ensemble_options o;
    int rc = sf__options_load(&o, opts, ENS_OPTIONS_V1_SIZE, sizeof o, &ens_defaults,
                              "sf_ensemble_options");
    if (rc) return rc;
    if (o.include_largest > 1)
        return sf__fail(NULL, SF_EINVAL, "include_largest=%u, need 0 or 1", o.include_largest);
    if (o.dust_max_nodes < 1)
        return sf__fail(NULL, SF_EINVAL, "dust_max_nodes=%u, need >= 1", o.dust_max_nodes);
    if (o.keep_fragments > 1)
        return sf__fail(NULL, SF_EINVAL, "keep_fragments=%u, need 0 or 1", o.keep_fragments);
    if (!(o.dust_mass >= 0) || !sf__finite(o.dust_mass))
        return sf__fail(NULL, SF_EINVAL, "dust_mass=%g, need finite and >= 0", o.dust_mass);
    sf_ensemble_t *e = calloc(1, sizeof *e);
    if (!e) return sf__fail(NULL, SF_ENOMEM, "ensemble handle");
    e->opts = o;
    *out = e;
    return SF_OK;
}

static void real_free(sf__ens_real *r)
{
    if (!r) return;
    free(r->mass);
    free(r);
}

void sf_ensemble_free(sf_ensemble_t *ens)
{
    if (!ens) return;
    for (size_t i = 0; i < ens->n; i++) real_free(ens->rec[i]);
    free(ens->rec);
    free(ens);
}

const char *sf_ensemble_errmsg(const sf_ensemble_t *ens) { return ens ? ens->errmsg : ""; }

size_t sf_ensemble_count(const sf_ensemble_t *ens) { return ens ? ens->n : 0; }

int sf__ens_cmp(double ca, uint64_t ia, double cb, uint64_t ib)
{
    if (ca != cb) return ca < cb ? -1 : 1;
    return (ia > ib) - (ia < ib);
}

/* First record whose key is >= (c, id). */
static size_t lower_bound(const sf_ensemble_t *ens, double c, uint64_t id)
{
    size_t lo = 0, hi = ens->n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        const sf__ens_real *r = ens->rec[mid];
        if (sf__ens_cmp(r->control, r->id, c, id) < 0) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

static int has_key(const sf_ensemble_t *ens, double c, uint64_t id)
{
    size_t i = lower_bound(ens, c, id);
    return i < ens->n && ens->rec[i]->control == c && ens->rec[i]->id == id;
}

int sf_ensemble_contains(const sf_ensemble_t *ens, double control, uint64_t realization)
{
    if (!ens || !sf__finite(control)) return 0;
    return has_key(ens, control + 0.0, realization);
}

int sf__ens_select(const sf_ensemble_t *ens, double control, size_t *a, size_t *b)
{
    if (isnan(control)) {
        *a = 0;
        *b = ens->n;
        if (ens->n == 0) return sf__fail(NULL, SF_ENOTFOUND, "the ensemble is empty");
        return SF_OK;
    }
    *a = lower_bound(ens, control, 0);
    size_t j = *a;
    while (j < ens->n && ens->rec[j]->control == control) j++;
    *b = j;
    if (j == *a)
        return sf__fail(NULL, SF_ENOTFOUND, "no realization at control value %.17g", control);
    return SF_OK;
}

/* Build a record from validated arrays (summary via sf_stats_mass_summary). */
static int real_build(const sf_ensemble_options *o, double control, uint64_t id, size_t n,
                      const double *masses, const uint32_t *counts, const double *rg,
                      const double *shape, sf__ens_real **out)
{
    *out = NULL;
    sf_frags_summary s = {.struct_size = sizeof s};
    /* dust by mass here; replaced below when node counts are known */
    int rc = sf_stats_mass_summary(masses, n, o->include_largest, counts ? -1.0 : o->dust_mass,
                                   &s);
    if (rc) return rc;
    sf__ens_real *r = calloc(1, sizeof *r);
    if (!r) return SF_ENOMEM;
    r->control = control;
    r->id = id;
    double n_dust = 0, dust_mass = 0;
    for (size_t k = 0; k < n; k++) {
        int d = counts ? counts[k] <= o->dust_max_nodes : masses[k] <= o->dust_mass;
        n_dust += d;
        dust_mass += d ? masses[k] : 0.0;
    }
    double *row = r->row;
    row[SF_ENS_REAL_CONTROL] = control;
    row[SF_ENS_REAL_NFRAG] = (double)n;
    row[SF_ENS_REAL_NDUST] = n_dust;
    row[SF_ENS_REAL_MMAX] = s.mmax_frac;
    row[SF_ENS_REAL_M2ND] = s.m2nd_frac;
    row[SF_ENS_REAL_MAVG] = s.mavg;
    row[SF_ENS_REAL_MAVG_ALL] = s.mavg_with_largest;
    row[SF_ENS_REAL_DUST_FRAC] = dust_mass / s.mass_total;
    row[SF_ENS_REAL_MTOT] = s.mass_total;
    if (o->keep_fragments) {
        size_t nd = 1 + (rg != NULL) + (shape != NULL);
        r->mass = malloc(n * (nd * sizeof(double) + 1));
        if (!r->mass) {
            free(r);
            return SF_ENOMEM;
        }
        r->n = n;
        memcpy(r->mass, masses, n * sizeof *masses);
        double *p = r->mass + n;
        if (rg) {
            r->rg = p;
            memcpy(p, rg, n * sizeof *rg);
            p += n;
        }
        if (shape) {
            r->shape = p;
            memcpy(p, shape, n * sizeof *shape);
            p += n;
        }
        r->dust = (uint8_t *)p;
        for (size_t k = 0; k < n; k++)
            r->dust[k] = counts ? counts[k] <= o->dust_max_nodes : masses[k] <= o->dust_mass;
    }
    *out = r;
    return SF_OK;
}

static sf__ens_real *real_copy(const sf__ens_real *src)
{
    sf__ens_real *r = malloc(sizeof *r);
    if (!r) return NULL;
    *r = *src;
    r->mass = r->rg = r->shape = NULL;
    r->dust = NULL;
    if (src->mass) {
        size_t nd = 1 + (src->rg != NULL) + (src->shape != NULL), n = src->n;
        size_t bytes = n * (nd * sizeof(double) + 1);
        r->mass = malloc(bytes ? bytes : 1);
        if (!r->mass) {
            free(r);
            return NULL;
        }
        memcpy(r->mass, src->mass, bytes);
        double *p = r->mass + n;
        if (src->rg) { r->rg = p; p += n; }
        if (src->shape) { r->shape = p; p += n; }
        r->dust = (uint8_t *)p;
    }
    return r;
}

static int reserve(sf_ensemble_t *ens, size_t extra)
{
    if (ens->n + extra <= ens->cap) return SF_OK;
    size_t cap = ens->cap ? 2 * ens->cap : 16;
    while (cap < ens->n + extra) cap *= 2;
    sf__ens_real **p = realloc(ens->rec, cap * sizeof *p);
    if (!p) return SF_ENOMEM;
    ens->rec = p;
    ens->cap = cap;
    return SF_OK;
}

static int check_array(char *msg, const double *v, size_t n, const char *what)
{
    if (!v) return SF_OK;
    for (size_t k = 0; k < n; k++)
        if (!(v[k] >= 0) || !sf__finite(v[k]))
            return sf__fail(msg, SF_EINVAL, "%s[%zu]=%g, need finite and >= 0", what, k, v[k]);
    return SF_OK;
}

int sf_ensemble_add_arrays(sf_ensemble_t *ens, double control, uint64_t realization, size_t n,
                           const double *masses, const uint32_t *node_counts, const double *rg,
                           const double *shape)
{
    if (!ens) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_add_arrays: ensemble is NULL");
    ens->errmsg[0] = '\0';
    if (!masses) return sf__fail(ens->errmsg, SF_EINVAL, "sf_ensemble_add_arrays: masses is NULL");
    if (n == 0) return sf__fail(ens->errmsg, SF_EINVAL, "n=0 fragments, need >= 1");
    if (!sf__finite(control))
        return sf__fail(ens->errmsg, SF_EINVAL, "control=%g, need finite", control);
    control += 0.0; /* -0 and +0 are one key */
    if (has_key(ens, control, realization))
        return sf__fail(ens->errmsg, SF_EINVAL,
                        "realization %llu at control %.17g is already in the ensemble",
                        (unsigned long long)realization, control);
    int rc;
    if ((rc = check_array(ens->errmsg, masses, n, "masses"))) return rc;
    if ((rc = check_array(ens->errmsg, rg, n, "rg"))) return rc;
    if ((rc = check_array(ens->errmsg, shape, n, "shape"))) return rc;
    if (node_counts)
        for (size_t k = 0; k < n; k++)
            if (node_counts[k] < 1)
                return sf__fail(ens->errmsg, SF_EINVAL, "node_counts[%zu]=0, need >= 1", k);
    if (reserve(ens, 1))
        return sf__fail(ens->errmsg, SF_ENOMEM, "ensemble of %zu realizations", ens->n + 1);
    sf__ens_real *r;
    rc = real_build(&ens->opts, control, realization, n, masses, node_counts, rg, shape, &r);
    if (rc == SF_ENOMEM)
        return sf__fail(ens->errmsg, rc, "realization with %zu fragments", n);
    if (rc) { /* keep the summary's message, also in the handle */
        char why[SF__ERRMSG_LEN];
        snprintf(why, sizeof why, "%s", sf_last_error());
        return sf__fail(ens->errmsg, rc, "%s", why);
    }
    size_t at = lower_bound(ens, control, realization);
    memmove(ens->rec + at + 1, ens->rec + at, (ens->n - at) * sizeof *ens->rec);
    ens->rec[at] = r;
    ens->n++;
    return SF_OK;
}

int sf_ensemble_add_frags(sf_ensemble_t *ens, double control, uint64_t realization,
                          const sf_frags_t *fr)
{
    if (!ens) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_add_frags: ensemble is NULL");
    if (!fr) {
        ens->errmsg[0] = '\0';
        return sf__fail(ens->errmsg, SF_EINVAL, "sf_ensemble_add_frags: fragment set is NULL");
    }
    size_t k = 0;
    const double *m = sf_frags_masses(fr, &k);
    return sf_ensemble_add_arrays(ens, control, realization, k, m, sf_frags_node_counts(fr, NULL),
                                  sf_frags_rg_initial(fr, NULL), sf_frags_shape(fr, NULL));
}

static int cmp_rec(const void *pa, const void *pb)
{
    const sf__ens_real *a = *(const sf__ens_real *const *)pa, *b = *(const sf__ens_real *const *)pb;
    return sf__ens_cmp(a->control, a->id, b->control, b->id);
}

int sf_ensemble_merge(sf_ensemble_t *dst, const sf_ensemble_t *src)
{
    if (!dst) return sf__fail(NULL, SF_EINVAL, "sf_ensemble_merge: dst is NULL");
    dst->errmsg[0] = '\0';
    if (!src) return sf__fail(dst->errmsg, SF_EINVAL, "sf_ensemble_merge: src is NULL");
    if (src == dst)
        return sf__fail(dst->errmsg, SF_EINVAL, "sf_ensemble_merge: src and dst are the same");
    const sf_ensemble_options *a = &dst->opts, *b = &src->opts;
    if (a->include_largest != b->include_largest || a->dust_max_nodes != b->dust_max_nodes ||
        a->keep_fragments != b->keep_fragments || a->dust_mass != b->dust_mass)
        return sf__fail(dst->errmsg, SF_EINVAL,
                        "sf_ensemble_merge: options differ (include_largest %u/%u, "
                        "dust_max_nodes %u/%u, keep_fragments %u/%u, dust_mass %g/%g)",
                        a->include_largest, b->include_largest, a->dust_max_nodes,
                        b->dust_max_nodes, a->keep_fragments, b->keep_fragments, a->dust_mass,
                        b->dust_mass);
    for (size_t i = 0; i < src->n; i++)
        if (has_key(dst, src->rec[i]->control, src->rec[i]->id))
            return sf__fail(dst->errmsg, SF_EINVAL,
                            "sf_ensemble_merge: realization %llu at control %.17g is in both",
                            (unsigned long long)src->rec[i]->id, src->rec[i]->control);
    if (src->n == 0) return SF_OK;
    sf__ens_real **copies = malloc(src->n * sizeof *copies);
    if (!copies || reserve(dst, src->n)) {
        free(copies);
        return sf__fail(dst->errmsg, SF_ENOMEM, "merging %zu realizations", src->n);
    }
    for (size_t i = 0; i < src->n; i++) {
        copies[i] = real_copy(src->rec[i]);
        if (!copies[i]) {
            while (i-- > 0) real_free(copies[i]);
            free(copies);
            return sf__fail(dst->errmsg, SF_ENOMEM, "copying realization %zu of %zu", i,
                            src->n);
        }
    }
    memcpy(dst->rec + dst->n, copies, src->n * sizeof *copies);
    dst->n += src->n;
    free(copies);
    qsort(dst->rec, dst->n, sizeof *dst->rec, cmp_rec); /* keys are unique: deterministic */
    return SF_OK;
}

int sf_ensemble_copy_controls(const sf_ensemble_t *ens, double *buf, size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!ens || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_ensemble_copy_controls: %s is NULL",
                        ens ? "n_out" : "ensemble");
    size_t g = 0;
    for (size_t i = 0; i < ens->n; i++)
        g += i == 0 || ens->rec[i]->control != ens->rec[i - 1]->control;
    *n_out = g;
    if (g == 0) return SF_OK;
    if (!buf || cap < g)
        return sf__fail(NULL, SF_ERANGE, "%zu control values, buffer holds %zu", g,
                        buf ? cap : 0);
    g = 0;
    for (size_t i = 0; i < ens->n; i++)
        if (i == 0 || ens->rec[i]->control != ens->rec[i - 1]->control)
            buf[g++] = ens->rec[i]->control;
    return SF_OK;
}

int sf_ensemble_copy_realizations(const sf_ensemble_t *ens, uint64_t *ids, double *rows,
                                  size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!ens || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_ensemble_copy_realizations: %s is NULL",
                        ens ? "n_out" : "ensemble");
    *n_out = ens->n;
    if (ens->n == 0) return SF_OK;
    if ((!ids && !rows) || cap < ens->n)
        return sf__fail(NULL, SF_ERANGE, "%zu realizations, buffer holds %zu", ens->n,
                        (ids || rows) ? cap : 0);
    for (size_t i = 0; i < ens->n; i++) {
        if (ids) ids[i] = ens->rec[i]->id;
        if (rows) memcpy(rows + i * SF_ENS_REAL_NCOL, ens->rec[i]->row, sizeof ens->rec[i]->row);
    }
    return SF_OK;
}
