/*
 * The undamped spring loop with AVX2 (x86-64, chosen at run time): one spring per
 * vector, its three components in lanes 0-2, on the positions and the padded [n][4]
 * forces. One spring per vector (rather than four springs in the lanes) needs no
 * transposes and few registers: about 38 instructions per spring against 56 for four
 * springs in the lanes and 70 for the scalar loop (callgrind). Measured against the
 * plain scalar loop (bench/sim_speed), it was the fastest variant at 2,000 and 23,000
 * nodes; batching four springs' sqrt and divide into one vector op was 20% slower.
 *
 * Bitwise the same as the scalar loop in sf_sim_step.c (block_springs), which is what
 * keeps results independent of the CPU: each lane does the scalar operations in the
 * scalar order.
 * - d = x_j - x_i is one vector subtraction on masked loads of the [n][3] positions
 *   (lane 3 is 0 - 0);
 * - r^2 = (dx dx + dy dy) + dz dz: hadd gives dx dx + dy dy and dz dz + 0 (exact: a
 *   square is never -0), one scalar add; sqrt and g = (k (r - l0)) / r are scalar;
 * - g d is added to f_i and subtracted from f_j in spring order, as in the scalar loop
 *   (lane 3 of f is padding and never read as a force).
 * No FMA: contraction would change the rounding (the library builds with
 * -ffp-contract=off).
 */
#include "sf_sim_internal.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

int sf__sim_have_avx2(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}

__attribute__((target("avx2"))) uint32_t sf__sim_rows_avx2(sf_sim_t *s, sf__block *B,
                                                          uint32_t *cand, double hkick,
                                                          int predrift)
{
    uint8_t *restrict defer = s->defer;
    double *restrict x = s->x;
    /* masked loads of lanes 0-2: lane 3 (the next node's x, possibly being drifted by
     * another thread) is neither read nor used */
    const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
    double *restrict f = s->f;
    double *restrict v = s->v;
    const double *restrict im = s->inv_m;
    const sf__spring *restrict sp = s->sp;
    const uint32_t *restrict row = s->row;
    const double dt = s->dt, xl = s->x_limit;
    const uint32_t hi = B->hi;
    const __m256d zero = _mm256_setzero_pd();
    uint32_t nc = 0;
    int bad = 0;
    for (uint32_t i = B->lo; i < hi; i++) {
        const __m256d xi = _mm256_maskload_pd(x + 3 * (size_t)i, xyz);
        __m256d fi = _mm256_load_pd(f + 4 * (size_t)i);
        const uint32_t qe = row[i + 1];
        for (uint32_t q = row[i]; q < qe; q++) {
            const sf__spring *p = sp + q;
            const uint32_t j = p->j;
            const __m256d d = _mm256_sub_pd(_mm256_maskload_pd(x + 3 * (size_t)j, xyz), xi);
            const __m256d hh = _mm256_hadd_pd(_mm256_mul_pd(d, d), _mm256_mul_pd(d, d));
            const double r2 = _mm_cvtsd_f64(_mm256_castpd256_pd128(hh)) +
                              _mm_cvtsd_f64(_mm256_extractf128_pd(hh, 1));
            /* sqrtsd itself: the library's sqrt() would also test for errno's sake */
            const double r = _mm_cvtsd_f64(_mm_sqrt_pd(_mm_set_sd(r2)));
            const double g = p->k * (r - p->l0) / r;
            const __m256d gd = _mm256_mul_pd(_mm256_set1_pd(g), d);
            fi = _mm256_add_pd(fi, gd);
            if (j < hi)
                _mm256_store_pd(f + 4 * (size_t)j, _mm256_sub_pd(_mm256_load_pd(f + 4 * (size_t)j), gd));
            if (__builtin_expect(r > p->lcrit, 0)) {
                cand[nc++] = q;
                if (predrift) sf__sim_defer_pair(defer, i, j, hi);
            }
        }
        if (hkick != 0.0) { /* the fused half kick, scalar like the reference loop */
            const __m128d flo = _mm256_castpd256_pd128(fi);
            const double fx = _mm_cvtsd_f64(flo), fy = _mm_cvtsd_f64(_mm_unpackhi_pd(flo, flo));
            const double fz = _mm_cvtsd_f64(_mm256_extractf128_pd(fi, 1));
            const double a = hkick * im[i];
            double *vi = v + 3 * (size_t)i;
            vi[0] += a * fx;
            vi[1] += a * fy;
            vi[2] += a * fz;
            if (predrift && !defer[i]) {
                bad |= sf__sim_drift_node(x + 3 * (size_t)i, vi, fx, fy, fz, a, dt, xl);
                fi = zero; /* used up: the next step's forces start from it */
            }
        }
        _mm256_store_pd(f + 4 * (size_t)i, fi);
    }
    B->pre_bad = (uint32_t)bad;
    return nc;
}

#else /* not x86-64 with GCC/Clang: the scalar loop only */

int sf__sim_have_avx2(void) { return 0; }

uint32_t sf__sim_rows_avx2(sf_sim_t *s, sf__block *B, uint32_t *cand, double hkick,
                           int predrift)
{
    (void)s; (void)B; (void)cand; (void)hkick; (void)predrift;
    return 0;
}

#endif
