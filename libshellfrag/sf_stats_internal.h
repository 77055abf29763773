/* Private helpers shared by the sf_stats*.c and sf_fit*.c files. */
#ifndef SHELLFRAG_SF_STATS_INTERNAL_H
#define SHELLFRAG_SF_STATS_INTERNAL_H
#include "shellfrag/sf_stats.h"
#include "sf_internal.h"

int sf__hist_options_load(sf_hist_options *out, const sf_hist_options *user);
int sf__powerlaw_options_load(sf_powerlaw_options *out, const sf_powerlaw_options *user);
int sf__critical_options_load(sf_critical_options *out, const sf_critical_options *user);

/* Check a caller-set struct_size of a result struct against [v1, cur]. */
int sf__result_size_check(uint32_t size, size_t v1, size_t cur, const char *what);

/* Build a log-binned histogram of the positive, non-dust values of x (lo/hi automatic
 * when <= 0). The caller frees it with sf__loghist_free(). */
int sf__hist_build(sf__loghist *h, const double *x, size_t n, const sf_hist_options *o);

/* ln of the Hurwitz zeta function zeta(s, q) = sum_k (q + k)^-s, s > 1, q > 0
 * (Euler-Maclaurin; relative accuracy ~1e-15, no underflow). */
double sf__log_hzeta(double s, double q);

/* Counter-based uniform in [0, 1) and standard normal for stream `stream`, draw `i`. */
static inline double sf__rand_u01(uint64_t seed, uint64_t stream, uint64_t i)
{
    return sf__u01(sf__mix64(sf__mix64(seed ^ sf__mix64(stream)) + i));
}
double sf__rand_normal(uint64_t seed, uint64_t stream, uint64_t i);

/* Sort doubles ascending (non-recursive introsort-free: qsort wrapper). */
void sf__sort_doubles(double *x, size_t n);

#endif
