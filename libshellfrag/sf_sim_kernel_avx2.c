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

/* springs per chunk: its vectors (32 B each) stay in L1 between the passes */
#define CHUNK 64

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
    const uint32_t *restrict si = s->si;
    const double dt = s->dt, xl = s->x_limit;
    const uint32_t lo = B->lo, hi = B->hi, qend = row[hi];
    const __m256d zero = _mm256_setzero_pd();
    __m256d dbuf[CHUNK];
    double gbuf[CHUNK] __attribute__((aligned(32)));
    uint32_t nc = 0;
    int bad = 0;
    uint32_t q = row[lo];
    if (q < qend) do {
        const uint32_t q1 = qend - q > CHUNK ? q + CHUNK : qend, n = q1 - q;
        /* A: spring vectors and squared lengths */
        uint32_t k;
        for (k = 0; k < n; k++) {
            const uint32_t a = si[q + k], j = sp[q + k].j;
            const __m256d d = _mm256_sub_pd(_mm256_maskload_pd(x + 3 * (size_t)j, xyz),
                                            _mm256_maskload_pd(x + 3 * (size_t)a, xyz));
            const __m256d hh = _mm256_hadd_pd(_mm256_mul_pd(d, d), _mm256_mul_pd(d, d));
            gbuf[k] = _mm_cvtsd_f64(_mm256_castpd256_pd128(hh)) +
                      _mm_cvtsd_f64(_mm256_extractf128_pd(hh, 1));
            dbuf[k] = d;
        }
        /* B: r = sqrt(r2), g = k (r - l0) / r and the break test, four springs per
         * vector (the divider does one vector as fast as one scalar) */
        for (k = 0; k + 4 <= n; k += 4) {
            const sf__spring *p = sp + q + k;
            const __m256d s0 = _mm256_loadu_pd(&p[0].k), s1 = _mm256_loadu_pd(&p[1].k);
            const __m256d s2 = _mm256_loadu_pd(&p[2].k), s3 = _mm256_loadu_pd(&p[3].k);
            /* records [k l0 lcrit (j,ext)]: transpose to k, l0, lcrit vectors */
            const __m256d u01 = _mm256_unpacklo_pd(s0, s1), u23 = _mm256_unpacklo_pd(s2, s3);
            const __m256d h01 = _mm256_unpackhi_pd(s0, s1), h23 = _mm256_unpackhi_pd(s2, s3);
            const __m256d kk = _mm256_permute2f128_pd(u01, u23, 0x20);
            const __m256d lc = _mm256_permute2f128_pd(u01, u23, 0x31);
            const __m256d l0 = _mm256_permute2f128_pd(h01, h23, 0x20);
            const __m256d r = _mm256_sqrt_pd(_mm256_load_pd(gbuf + k));
            _mm256_store_pd(gbuf + k, _mm256_div_pd(_mm256_mul_pd(kk, _mm256_sub_pd(r, l0)), r));
            const int brk = _mm256_movemask_pd(_mm256_cmp_pd(r, lc, _CMP_GT_OQ));
            if (__builtin_expect(brk != 0, 0))
                for (int e = 0; e < 4; e++)
                    if (brk >> e & 1) {
                        cand[nc++] = q + k + (uint32_t)e;
                        if (predrift) sf__sim_defer_pair(defer, si[q + k + e], p[e].j, hi);
                    }
        }
        for (; k < n; k++) { /* the chunk's last springs, scalar (the same operations) */
            const sf__spring *p = sp + q + k;
            const double r = _mm_cvtsd_f64(_mm_sqrt_pd(_mm_set_sd(gbuf[k])));
            gbuf[k] = p->k * (r - p->l0) / r;
            if (__builtin_expect(r > p->lcrit, 0)) {
                cand[nc++] = q + k;
                if (predrift) sf__sim_defer_pair(defer, si[q + k], p->j, hi);
            }
        }
        /* C: forces in spring order, added in memory: f_i gets its contributions in
         * spring order (reactions from earlier rows, then its own row) as in the
         * scalar loop, with no branch at row ends (mispredicted every few springs) */
        for (k = 0; k < n; k++) {
            const uint32_t a = si[q + k], j = sp[q + k].j;
            const __m256d gd = _mm256_mul_pd(_mm256_set1_pd(gbuf[k]), dbuf[k]);
            _mm256_store_pd(f + 4 * (size_t)a, _mm256_add_pd(_mm256_load_pd(f + 4 * (size_t)a), gd));
            if (j < hi)
                _mm256_store_pd(f + 4 * (size_t)j,
                                _mm256_sub_pd(_mm256_load_pd(f + 4 * (size_t)j), gd));
        }
        q = q1;
    } while (q < qend);
    /* the nodes' forces are complete: fused half kick (and next drift), scalar like
     * the reference loop */
    if (hkick != 0.0)
        for (uint32_t i = lo; i < hi; i++) {
            const double fx = f[4 * (size_t)i], fy = f[4 * (size_t)i + 1], fz = f[4 * (size_t)i + 2];
            const double a = hkick * im[i];
            double *vi = v + 3 * (size_t)i;
            vi[0] += a * fx;
            vi[1] += a * fy;
            vi[2] += a * fz;
            if (predrift && !defer[i]) {
                bad |= sf__sim_drift_node(x + 3 * (size_t)i, vi, fx, fy, fz, a, dt, xl);
                _mm256_store_pd(f + 4 * (size_t)i, zero); /* used up */
            }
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
