/*
 * Exponents of a break-up run: tau from F(m), alpha_shape from <m>(R_g) and the two
 * beta_shape regimes of f(S). The histograms are handed to the shared sf__loghist fit
 * so that tau is measured exactly as the statistics module measures it.
 */
#include <stdlib.h>

#include "sf_breakup_internal.h"

/* Copy integer counts into a shared log-histogram of the same bins. */
static int to_loghist(sf__loghist *h, const uint64_t *cnt, uint32_t nb, double lo, uint32_t q)
{
    int rc = sf__loghist_init(h, lo, lo * exp2((double)nb / q), exp2(1.0 / q));
    if (rc) return rc;
    if (h->nbins != nb) {
        sf__loghist_free(h);
        return sf__fail(NULL, SF_EINTERNAL, "break-up histogram: %u bins, expected %u",
                        h->nbins, nb);
    }
    for (uint32_t k = 0; k < nb; k++) {
        h->count[k] = (double)cnt[k];
        h->total += (double)cnt[k];
    }
    return SF_OK;
}

static void fit_power(const uint64_t *cnt, uint32_t nb, double lo, uint32_t q, double xmin,
                      double xmax, double *expo, double *err, uint32_t *bins, int *rc_out)
{
    sf__loghist h;
    *expo = NAN;
    *err = NAN;
    *bins = 0;
    int rc = to_loghist(&h, cnt, nb, lo, q);
    if (rc) {
        if (rc != SF_EINVAL) *rc_out = rc; /* EINVAL would be a bad window: fit is NaN */
        return;
    }
    size_t used = 0;
    double e = NAN, se = NAN;
    if (sf__loghist_fit_powerlaw(&h, xmin, xmax, &e, &se, &used) == SF_OK) {
        *expo = e;
        *err = se;
        *bins = (uint32_t)used;
    }
    sf__loghist_free(&h);
}

static double auto_or(double v, double dflt) { return v > 0 ? v : dflt; }

int sf__breakup_fit(const sf_breakup_options *o, const sf__bk_tables *t, const sf__bk_stats *st,
                    sf_breakup_results *res)
{
    int rc = SF_OK;
    const int G = (int)t->G;
    res->n_fragments = st->n_fragments;
    res->n_initial = o->n_initial;
    res->max_generation = st->max_generation;
    res->tau_theory = 2.0 + log(o->p) / log(2.0);
    res->fit_m_min = auto_or(o->fit_m_min, ldexp(o->m0, -(G - 4)));
    res->fit_m_max = auto_or(o->fit_m_max, ldexp(o->m0, -4));
    res->fit_rg_min = auto_or(o->fit_rg_min, sqrt(res->fit_m_min / 6.0));
    res->fit_rg_max = auto_or(o->fit_rg_max, sqrt(res->fit_m_max / 6.0));
    fit_power(st->hm, t->nb_m, t->m_lo, t->qm, res->fit_m_min, res->fit_m_max, &res->tau,
              &res->tau_err, &res->tau_bins, &rc);
    fit_power(st->hs, t->nb_s, 1.0, t->qs, auto_or(o->fit_s_small_min, 2.0),
              auto_or(o->fit_s_small_max, 30.0), &res->beta_small_s, &res->beta_small_s_err,
              &res->beta_small_bins, &rc);
    fit_power(st->hs, t->nb_s, 1.0, t->qs, auto_or(o->fit_s_large_min, 100.0),
              auto_or(o->fit_s_large_max, 1000.0), &res->beta_large_s, &res->beta_large_s_err,
              &res->beta_large_bins, &rc);

    /* alpha_shape: slope of ln <m> against ln R_g (bin centres), weighted by counts */
    double *buf = malloc(3 * (size_t)t->nb_rg * sizeof *buf);
    if (!buf) return sf__fail(NULL, SF_ENOMEM, "alpha fit over %u bins", t->nb_rg);
    double *x = buf, *y = buf + t->nb_rg, *w = buf + 2 * (size_t)t->nb_rg;
    size_t n = 0;
    sf__u192 mfin = {{0, 0, 0}};
    for (uint32_t k = 0; k < t->nb_rg; k++) {
        sf__u192_add(&mfin, &st->msum[k]);
        double c = sf__bk_edge(t, SF_BREAKUP_TABLE_RG, k + 0.5);
        if (!st->hrg[k] || c < res->fit_rg_min || c > res->fit_rg_max) continue;
        x[n] = log(c);
        y[n] = log(sf__u192_to_double(&st->msum[k]) * t->m_lo / (double)st->hrg[k]);
        w[n] = (double)st->hrg[k];
        n++;
    }
    double slope = NAN, se = NAN;
    res->alpha_shape = NAN;
    res->alpha_shape_err = NAN;
    res->alpha_bins = 0;
    if (sf__linfit(x, y, w, n, NULL, &slope, &se, NULL) == SF_OK) {
        res->alpha_shape = slope;
        res->alpha_shape_err = se;
        res->alpha_bins = (uint32_t)n;
    }
    free(buf);
    res->mass_initial = sf__u192_to_double(&st->mass_init) * t->m_lo;
    res->mass_final = sf__u192_to_double(&mfin) * t->m_lo;
    return rc;
}
