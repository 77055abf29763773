/* Order parameters from plain masses, group means, shared helpers (sort, RNG). */
#include <stdlib.h>

#include "sf_stats_internal.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void sf__sort_doubles(double *x, size_t n) { qsort(x, n, sizeof *x, cmp_double); }

double sf__rand_normal(uint64_t seed, uint64_t stream, uint64_t i)
{
    /* Box-Muller from two counter-based uniforms; u1 in (0, 1] */
    double u1 = 1.0 - sf__rand_u01(seed, stream, 2 * i);
    double u2 = sf__rand_u01(seed, stream, 2 * i + 1);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

int sf_stats_mass_summary(const double *masses, size_t n, uint32_t include_largest,
                          double dust_mass, sf_frags_summary *s)
{
    if (!masses || !s)
        return sf__fail(NULL, SF_EINVAL, "sf_stats_mass_summary: %s is NULL",
                        masses ? "summary" : "masses");
    int rc = sf__result_size_check(s->struct_size, sizeof *s, sizeof *s, "sf_frags_summary");
    if (rc) return rc;
    if (n == 0) return sf__fail(NULL, SF_EINVAL, "n=0 masses, need >= 1");
    if (n > UINT32_MAX) return sf__fail(NULL, SF_EINVAL, "n=%zu masses, need < 2^32", n);
    if (include_largest > 1)
        return sf__fail(NULL, SF_EINVAL, "include_largest=%u, need 0 or 1", include_largest);
    if (!sf__finite(dust_mass))
        return sf__fail(NULL, SF_EINVAL, "dust_mass=%g, need finite", dust_mass);
    double tot = 0, m2 = 0, dust = 0, big = -1, second = 0;
    uint32_t n_dust = 0;
    for (size_t i = 0; i < n; i++) {
        double m = masses[i];
        if (!(m >= 0) || !sf__finite(m))
            return sf__fail(NULL, SF_EINVAL, "masses[%zu]=%g, need finite and >= 0", i, m);
        tot += m;
        m2 += m * m;
        if (m <= dust_mass) {
            n_dust++;
            dust += m;
        }
        if (m > big) {
            second = big < 0 ? 0 : big;
            big = m;
        } else if (m > second) second = m;
    }
    if (!(tot > 0)) return sf__fail(NULL, SF_EINVAL, "total mass=%g, need > 0", tot);
    sf_frags_summary r;
    memset(&r, 0, sizeof r);
    r.struct_size = s->struct_size;
    r.n_fragments = (uint32_t)n;
    r.n_dust = n_dust;
    r.n_nodes = (uint32_t)n;
    r.mass_total = tot;
    r.mmax_frac = big / tot;
    r.m2nd_frac = n > 1 ? second / tot : 0;
    r.mavg_with_largest = m2 / tot;
    /* Moments without the largest fragment, summed directly: m2 - big^2 would cancel
     * catastrophically when the largest fragment dominates (damage regime). */
    double m1x = 0, m2x = 0;
    int skipped = 0;
    for (size_t i = 0; i < n; i++) {
        if (!skipped && masses[i] == big) {
            skipped = 1;
            continue;
        }
        m1x += masses[i];
        m2x += masses[i] * masses[i];
    }
    r.mavg = include_largest ? r.mavg_with_largest : (m1x > 0 ? m2x / m1x : 0);
    r.dust_mass_frac = dust / tot;
    *s = r;
    return SF_OK;
}

typedef struct ctl_idx {
    double c;
    size_t i;
} ctl_idx;

static int cmp_ctl(const void *a, const void *b)
{
    const ctl_idx *x = a, *y = b;
    if (x->c != y->c) return (x->c > y->c) - (x->c < y->c);
    return (x->i > y->i) - (x->i < y->i);
}

int sf_stats_group_means(const double *control, const double *values, size_t n, size_t n_q,
                         double *out, size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!control || !values || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_stats_group_means: NULL %s",
                        !control ? "control" : !values ? "values" : "n_out");
    if (n == 0 || n_q == 0)
        return sf__fail(NULL, SF_EINVAL, "n=%zu realizations of n_q=%zu quantities, need >= 1",
                        n, n_q);
    ctl_idx *ix = malloc(n * sizeof *ix);
    if (!ix) return sf__fail(NULL, SF_ENOMEM, "group means of %zu rows", n);
    for (size_t i = 0; i < n; i++) {
        if (!sf__finite(control[i])) {
            free(ix);
            return sf__fail(NULL, SF_EINVAL, "control[%zu]=%g, need finite", i, control[i]);
        }
        ix[i] = (ctl_idx){control[i], i};
    }
    qsort(ix, n, sizeof *ix, cmp_ctl);
    size_t groups = 0;
    for (size_t i = 0; i < n; i++)
        if (i == 0 || ix[i].c != ix[i - 1].c) groups++;
    *n_out = groups;
    if (!out || cap < groups) {
        free(ix);
        return sf__fail(NULL, SF_ERANGE, "group means need %zu rows, buffer holds %zu", groups,
                        out ? cap : 0);
    }
    size_t w = 2 + 3 * n_q, g = 0;
    for (size_t a = 0; a < n;) {
        size_t b = a;
        while (b < n && ix[b].c == ix[a].c) b++;
        double *row = out + g * w;
        row[0] = ix[a].c;
        row[1] = (double)(b - a);
        for (size_t q = 0; q < n_q; q++) {
            /* two passes: mean, then the sum of squared deviations */
            double s = 0, cnt = 0, ss = 0;
            for (size_t k = a; k < b; k++) {
                double v = values[ix[k].i * n_q + q];
                if (sf__finite(v)) { s += v; cnt++; }
            }
            double mean = cnt > 0 ? s / cnt : NAN;
            for (size_t k = a; k < b; k++) {
                double v = values[ix[k].i * n_q + q];
                if (sf__finite(v)) ss += (v - mean) * (v - mean);
            }
            row[2 + 3 * q] = mean;
            row[3 + 3 * q] = cnt > 1 ? sqrt(ss / (cnt - 1) / cnt) : 0.0;
            row[4 + 3 * q] = cnt;
        }
        g++;
        a = b;
    }
    free(ix);
    return SF_OK;
}
