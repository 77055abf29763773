/*
 * Constant tables of the break-up model and the integer statistics containers.
 *
 * Every statistic of a final fragment depends only on its initial fragment (through u,
 * the 53-bit integer mass) and on (g, i): generation and number of halvings of side a
 * (j = g - i halvings of b). The shape depends only on d = i - j, since
 * a / b = r 2^-d. So the random walk needs no log or sqrt per fragment: bins come from
 * small tables indexed by d plus integer shifts by g (see sf_breakup_walk.c).
 */
#include <stdlib.h>

#include "sf_breakup_internal.h"

/* log2(2 sqrt 3): R_g = sqrt(a^2 + b^2) / (2 sqrt 3) */
#define LOG2_2SQRT3 1.7924812503605780

void sf__breakup_tables_init(sf__bk_tables *t, const sf_breakup_options *o)
{
    memset(t, 0, sizeof *t);
    const uint32_t G = o->generations;
    const double r = o->aspect_ratio;
    t->G = G;
    t->qm = o->m_bins_per_octave;
    t->qr = o->rg_bins_per_octave;
    t->qs = o->s_bins_per_octave;
    double thr = floor(ldexp(o->p, 32) + 0.5);
    t->break_thr = thr >= 4294967296.0 ? (uint64_t)1 << 32 : (uint64_t)thr;

    t->log2_m0 = log2(o->m0);
    /* R_g of any fragment lies between these powers of two (see the header comment):
     * smallest: u = 1, generation G, a square; largest: the initial shape at m0. */
    t->rg_e_lo = floor(0.5 * t->log2_m0 - 26.5 - 0.5 * G + 0.5 - LOG2_2SQRT3) - 1.0;
    double rg_e_hi = ceil(0.5 * t->log2_m0 + 0.5 * log2(r + 1.0 / r) - LOG2_2SQRT3) + 1.0;
    t->nb_rg = t->qr * (uint32_t)(rg_e_hi - t->rg_e_lo);
    t->m_lo = ldexp(o->m0, -(53 + (int)G));
    t->nb_m = t->qm * (53 + G) + 1;
    t->nb_s = t->qs * ((uint32_t)ceil(log2(r)) + G + 2);

    for (int dd = 0; dd < SF__BK_ND; dd++) {
        int d = dd - SF__BK_DOFF;
        double rho = ldexp(r, -d); /* a / b */
        if (o->side_rule == SF_BREAKUP_SIDE_EQUAL) {
            t->side_thr[dd] = (uint64_t)1 << 31;
        } else {
            double pa = rho / (rho + 1.0), x = floor(ldexp(pa, 32) + 0.5);
            t->side_thr[dd] = x >= 4294967296.0 ? (uint64_t)1 << 32 : (uint64_t)x;
        }
        /* log2 R_g = 0.5 log2 m_init - g/2 + 0.5 log2(rho + 1/rho) - log2(2 sqrt 3);
         * g/2 = (g >> 1) + (d odd) / 2 because g and d have the same parity. */
        double c = 0.5 * log2(rho + 1.0 / rho) - LOG2_2SQRT3 - ((d % 2) ? 0.5 : 0.0);
        t->rg_qc[dd] = (double)t->qr * c;
        double s = (rho + 1.0) * hypot(rho, 1.0) / (sqrt(3.0) * rho);
        double ks = floor((double)t->qs * log2(s));
        if (ks < 0) ks = 0;
        if (ks > (double)t->nb_s - 1) ks = (double)t->nb_s - 1;
        t->s_bin[dd] = (int32_t)ks;
    }
    for (uint32_t g = 0; g <= SF__BK_GMAX; g++)
        for (uint32_t i = 0; i <= g; i++) {
            t->cell_g[g * (g + 1) / 2 + i] = (uint8_t)g;
            t->cell_i[g * (g + 1) / 2 + i] = (uint8_t)i;
        }
    t->seed_key = sf__mix64(o->seed ^ 0x5f627265616b7570ULL); /* "_breakup" */
}

double sf__bk_edge(const sf__bk_tables *t, int which, double k)
{
    switch (which) {
    case SF_BREAKUP_TABLE_MASS: return t->m_lo * exp2(k / t->qm);
    case SF_BREAKUP_TABLE_S: return exp2(k / t->qs);
    default: return exp2(t->rg_e_lo + k / t->qr);
    }
}

int sf__bk_stats_alloc(sf__bk_stats *s, const sf__bk_tables *t)
{
    memset(s, 0, sizeof *s);
    s->hm = calloc(t->nb_m, sizeof *s->hm);
    s->hrg = calloc(t->nb_rg, sizeof *s->hrg);
    s->hs = calloc(t->nb_s, sizeof *s->hs);
    s->msum = calloc(t->nb_rg, sizeof *s->msum);
    if (!s->hm || !s->hrg || !s->hs || !s->msum) {
        sf__bk_stats_free(s);
        return sf__fail(NULL, SF_ENOMEM, "break-up histograms of %u + %u + %u bins", t->nb_m,
                        t->nb_rg, t->nb_s);
    }
    return SF_OK;
}

void sf__bk_stats_free(sf__bk_stats *s)
{
    if (!s) return;
    free(s->hm);
    free(s->hrg);
    free(s->hs);
    free(s->msum);
    memset(s, 0, sizeof *s);
}

/* Integer sums: the merge order cannot change the result. */
void sf__bk_stats_merge(sf__bk_stats *dst, const sf__bk_stats *src, const sf__bk_tables *t)
{
    for (uint32_t k = 0; k < t->nb_m; k++) dst->hm[k] += src->hm[k];
    for (uint32_t k = 0; k < t->nb_rg; k++) {
        dst->hrg[k] += src->hrg[k];
        sf__u192_add(&dst->msum[k], &src->msum[k]);
    }
    for (uint32_t k = 0; k < t->nb_s; k++) dst->hs[k] += src->hs[k];
    for (int g = 0; g <= SF__BK_GMAX; g++) dst->gen[g] += src->gen[g];
    sf__u192_add(&dst->mass_init, &src->mass_init);
    dst->n_fragments += src->n_fragments;
    if (src->max_generation > dst->max_generation) dst->max_generation = src->max_generation;
}
