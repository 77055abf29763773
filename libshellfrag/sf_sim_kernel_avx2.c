/*
 * The undamped spring loop with AVX2 (x86-64, chosen at run time), four springs of one
 * row at a time, on the positions and the padded [n][4] forces.
 *
 * Bitwise the same as the scalar loop in sf_sim_step.c (block_springs), which is what
 * keeps results independent of the CPU: every lane does the scalar operations in the
 * scalar order, and vsqrtpd/vdivpd are correctly rounded like sqrtsd/divsd.
 * - d = x_j - x_i is one vector subtraction per spring on 4-lane loads of the [n][3]
 *   positions (lane 3, the next node's x, is zeroed);
 * - r^2 = (dx dx + dy dy) + dz dz: hadd gives dx dx + dy dy and dz dz + 0 (exact: a
 *   square is never -0), a 128-bit permute lines them up, one add;
 * - g = (k (r - l0)) / r for four springs at once (their records are transposed);
 * - each spring's g d is added to f_i and subtracted from f_j in spring order, as in
 *   the scalar loop (lane 3 of f is padding and never read as a force).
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
    double *restrict x = s->x; /* [n][3] plus one padding double: 4-lane loads */
    const double *restrict im = s->inv_m;
    const double dt = s->dt, xl = s->x_limit;
    const __m256d zero = _mm256_setzero_pd();
    int bad = 0;
    double *restrict f = s->f;
    double *restrict v = s->v;
    const sf__spring *restrict sp = s->sp;
    const uint32_t *restrict row = s->row;
    const uint32_t hi = B->hi;
    uint32_t nc = 0;
    for (uint32_t i = B->lo; i < hi; i++) {
        const __m256d xi = _mm256_loadu_pd(x + 3 * (size_t)i);
        __m256d fi = _mm256_load_pd(f + 4 * (size_t)i);
        const uint32_t qe = row[i + 1];
        for (uint32_t q = row[i]; q < qe; q += 4) {
            /* a short group repeats its first spring in the unused lanes */
            const uint32_t m = qe - q < 4 ? qe - q : 4;
            const uint32_t q1 = m > 1 ? q + 1 : q, q2 = m > 2 ? q + 2 : q, q3 = m > 3 ? q + 3 : q;
            const uint32_t j0 = sp[q].j, j1 = sp[q1].j, j2 = sp[q2].j, j3 = sp[q3].j;
            /* lane 3 holds the next node's x: zero it */
            const __m256d d0 = _mm256_blend_pd(_mm256_sub_pd(_mm256_loadu_pd(x + 3 * (size_t)j0), xi), zero, 8);
            const __m256d d1 = _mm256_blend_pd(_mm256_sub_pd(_mm256_loadu_pd(x + 3 * (size_t)j1), xi), zero, 8);
            const __m256d d2 = _mm256_blend_pd(_mm256_sub_pd(_mm256_loadu_pd(x + 3 * (size_t)j2), xi), zero, 8);
            const __m256d d3 = _mm256_blend_pd(_mm256_sub_pd(_mm256_loadu_pd(x + 3 * (size_t)j3), xi), zero, 8);
            const __m256d t01 = _mm256_hadd_pd(_mm256_mul_pd(d0, d0), _mm256_mul_pd(d1, d1));
            const __m256d t23 = _mm256_hadd_pd(_mm256_mul_pd(d2, d2), _mm256_mul_pd(d3, d3));
            const __m256d r2 = _mm256_add_pd(_mm256_permute2f128_pd(t01, t23, 0x20),
                                             _mm256_permute2f128_pd(t01, t23, 0x31));
            const __m256d r = _mm256_sqrt_pd(r2);
            /* records {k, l0, lcrit, j|ext} -> vectors of k, l0, lcrit */
            const __m256d s0 = _mm256_loadu_pd(&sp[q].k), s1 = _mm256_loadu_pd(&sp[q1].k);
            const __m256d s2 = _mm256_loadu_pd(&sp[q2].k), s3 = _mm256_loadu_pd(&sp[q3].k);
            const __m256d lo01 = _mm256_unpacklo_pd(s0, s1), lo23 = _mm256_unpacklo_pd(s2, s3);
            const __m256d hi01 = _mm256_unpackhi_pd(s0, s1), hi23 = _mm256_unpackhi_pd(s2, s3);
            const __m256d k = _mm256_permute2f128_pd(lo01, lo23, 0x20);
            const __m256d lcrit = _mm256_permute2f128_pd(lo01, lo23, 0x31);
            const __m256d l0 = _mm256_permute2f128_pd(hi01, hi23, 0x20);
            const __m256d g = _mm256_div_pd(_mm256_mul_pd(k, _mm256_sub_pd(r, l0)), r);
            const int over = _mm256_movemask_pd(_mm256_cmp_pd(r, lcrit, _CMP_GT_OQ));
            if (__builtin_expect(over != 0, 0))
                for (uint32_t l = 0; l < m; l++)
                    if (over >> l & 1) {
                        cand[nc++] = q + l;
                        if (predrift) sf__sim_defer_pair(defer, i, sp[q + l].j, hi);
                    }
            __m256d p = _mm256_mul_pd(_mm256_permute4x64_pd(g, 0x00), d0);
            fi = _mm256_add_pd(fi, p);
            if (j0 < hi) _mm256_store_pd(f + 4 * (size_t)j0, _mm256_sub_pd(_mm256_load_pd(f + 4 * (size_t)j0), p));
            if (m > 1) {
                p = _mm256_mul_pd(_mm256_permute4x64_pd(g, 0x55), d1);
                fi = _mm256_add_pd(fi, p);
                if (j1 < hi) _mm256_store_pd(f + 4 * (size_t)j1, _mm256_sub_pd(_mm256_load_pd(f + 4 * (size_t)j1), p));
            }
            if (m > 2) {
                p = _mm256_mul_pd(_mm256_permute4x64_pd(g, 0xaa), d2);
                fi = _mm256_add_pd(fi, p);
                if (j2 < hi) _mm256_store_pd(f + 4 * (size_t)j2, _mm256_sub_pd(_mm256_load_pd(f + 4 * (size_t)j2), p));
            }
            if (m > 3) {
                p = _mm256_mul_pd(_mm256_permute4x64_pd(g, 0xff), d3);
                fi = _mm256_add_pd(fi, p);
                if (j3 < hi) _mm256_store_pd(f + 4 * (size_t)j3, _mm256_sub_pd(_mm256_load_pd(f + 4 * (size_t)j3), p));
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
