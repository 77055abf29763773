/*
 * Data collapse F(m) <M>^delta against m/<M>. In log coordinates X = ln(m/<M>) and
 * Y = ln F + delta ln <M>, the vertical gap between a point of curve i and curve j
 * interpolated at the same X is d + delta c, with c = ln<M>_i - ln<M>_j; the quality
 * (mean squared gap over all overlapping points of all ordered pairs) is therefore
 * quadratic in delta and minimised exactly.
 */
#include "sf_stats_internal.h"

/* ln F_j interpolated at X (curve j in its own X coordinates); 0 if outside. */
static int interp(const double *m, const double *F, size_t a, size_t b, double lM, double X,
                  double *out)
{
    double px = 0, py = 0;
    int have = 0;
    for (size_t k = a; k < b; k++) {
        if (!(F[k] > 0) || !(m[k] > 0)) continue;
        double cx = log(m[k]) - lM, cy = log(F[k]);
        if (cx == X) { *out = cy; return 1; }
        if (have && px < X && X < cx) {
            *out = py + (cy - py) * (X - px) / (cx - px);
            return 1;
        }
        px = cx;
        py = cy;
        have = 1;
    }
    return 0;
}

int sf_stats_fit_collapse(const double *m, const double *F, const size_t *offsets,
                          size_t n_curves, const double *mavg, sf_collapse_fit *fit,
                          double *scaled)
{
    if (!m || !F || !offsets || !mavg || !fit)
        return sf__fail(NULL, SF_EINVAL, "sf_stats_fit_collapse: an argument is NULL");
    int rc = sf__result_size_check(fit->struct_size, sizeof *fit, sizeof *fit, "sf_collapse_fit");
    if (rc) return rc;
    if (n_curves < 2) return sf__fail(NULL, SF_EINVAL, "n_curves=%zu, need >= 2", n_curves);
    if (offsets[0] != 0) return sf__fail(NULL, SF_EINVAL, "offsets[0]=%zu, need 0", offsets[0]);
    for (size_t c = 0; c < n_curves; c++) {
        if (offsets[c + 1] < offsets[c])
            return sf__fail(NULL, SF_EINVAL, "offsets[%zu]=%zu < offsets[%zu]=%zu, need "
                            "non-decreasing", c + 1, offsets[c + 1], c, offsets[c]);
        if (!(mavg[c] > 0) || !sf__finite(mavg[c]))
            return sf__fail(NULL, SF_EINVAL, "mavg[%zu]=%g, need finite and > 0", c, mavg[c]);
        for (size_t k = offsets[c]; k < offsets[c + 1]; k++) {
            if (!sf__finite(m[k]) || !sf__finite(F[k]) || !(m[k] > 0))
                return sf__fail(NULL, SF_EINVAL, "point %zu (m=%g, F=%g), need finite, m > 0", k,
                                m[k], F[k]);
            if (k > offsets[c] && !(m[k] > m[k - 1]))
                return sf__fail(NULL, SF_EINVAL, "curve %zu: m[%zu]=%g not above m[%zu]=%g, need "
                                "increasing m", c, k, m[k], k - 1, m[k - 1]);
        }
    }
    double sdc = 0, scc = 0, sdd = 0;
    size_t pairs = 0;
    for (size_t i = 0; i < n_curves; i++) {
        double lMi = log(mavg[i]);
        for (size_t j = 0; j < n_curves; j++) {
            if (i == j) continue;
            double lMj = log(mavg[j]), c = lMi - lMj;
            for (size_t k = offsets[i]; k < offsets[i + 1]; k++) {
                if (!(F[k] > 0)) continue;
                double X = log(m[k]) - lMi, yj;
                if (!interp(m, F, offsets[j], offsets[j + 1], lMj, X, &yj)) continue;
                double d = log(F[k]) - yj;
                sdc += d * c;
                scc += c * c;
                sdd += d * d;
                pairs++;
            }
        }
    }
    if (pairs < 3 || !(scc > 0))
        return sf__fail(NULL, SF_EINVAL, "collapse: %zu overlapping point pairs%s, need >= 3 with "
                        "different <M>", pairs, scc > 0 ? "" : " (all <M> equal)");
    double delta = -sdc / scc;
    double q = (sdd + 2 * delta * sdc + delta * delta * scc) / (double)pairs;
    if (q < 0) q = 0;
    sf_collapse_fit r = {.struct_size = fit->struct_size};
    r.n_pairs = (uint32_t)pairs;
    r.delta = delta;
    r.delta_err = sqrt(q * (double)pairs / (double)(pairs - 1) / scc);
    r.quality = q;
    *fit = r;
    if (scaled)
        for (size_t c = 0; c < n_curves; c++)
            for (size_t k = offsets[c]; k < offsets[c + 1]; k++) {
                int ok = F[k] > 0;
                scaled[2 * k] = ok ? m[k] / mavg[c] : 0;
                scaled[2 * k + 1] = ok ? F[k] * pow(mavg[c], delta) : 0;
            }
    return SF_OK;
}
