/*
 * ln zeta(s, q), the Hurwitz zeta function, by Euler-Maclaurin summation. Our own
 * instead of gsl_sf_hzeta because GSL reports underflow through its error handler
 * (abort() by default) and we must never abort; working with the logarithm also keeps
 * far tails (large q and s) representable.
 */
#include "sf_stats_internal.h"

/* B_{2j} / (2j)! for j = 1..9 */
static const double bern_over_fact[9] = {
    1.0 / 12.0,          -1.0 / 720.0,         1.0 / 30240.0,
    -1.0 / 1209600.0,    1.0 / 47900160.0,     -691.0 / 1307674368000.0,
    1.0 / 74724249600.0, -3617.0 / 10670622842880000.0, 43867.0 / 5109094217170944000.0,
};

double sf__log_hzeta(double s, double q)
{
    /* sum the first N terms directly so that a = q + N is large enough for the
     * asymptotic series to converge to double precision */
    double need = 10.0 + s;
    size_t N = q < need ? (size_t)ceil(need - q) : 0;
    double a = q + (double)N, la = log(a);
    double S = a / (s - 1.0) + 0.5;
    double p = s / a; /* s (s+1) ... (s+2j-2) / a^(2j-1) */
    for (int j = 0; j < 9; j++) {
        double t = bern_over_fact[j] * p;
        S += t;
        if (fabs(t) < 1e-17 * S) break;
        p *= (s + 2.0 * j + 1.0) * (s + 2.0 * j + 2.0) / (a * a);
    }
    for (size_t k = 0; k < N; k++) S += exp(s * (la - log(q + (double)k)));
    return -s * la + log(S);
}
