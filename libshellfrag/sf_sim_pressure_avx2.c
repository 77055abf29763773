/*
 * The geometry of the pressure on four triangles at a time with AVX2 (x86-64, chosen at
 * run time like the spring kernels): each lane does the operations of the scalar
 * tri_pressure in sf_sim_step.c, in its order, so the bits are the scalar ones (no FMA:
 * -ffp-contract=off; divisions are correctly rounded either way).
 *
 * Why: a pressure step at N = 23,000 spent about 60% of its time in the scalar loop over
 * the ~46,000 triangles (three area vectors, the midpoints and the swept volume of each:
 * ~100 operations, two divisions), against ~15% in the spring kernel. Four triangles per
 * vector share each operation; the vertices' [x y z 0] rows are transposed to x, y, z
 * vectors (lanes = triangles).
 */
#include "sf_sim_internal.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(SF_SCALAR_ONLY)
#include <immintrin.h>

#define AVX2 __attribute__((target("avx2"), always_inline)) static inline

typedef struct {
    __m256d x, y, z;
} v3;

/* four [x y z .] rows -> their x, y and z vectors (lane e = row e) */
AVX2 v3 columns4(__m256d r0, __m256d r1, __m256d r2, __m256d r3)
{
    /* a = x0 x1 z0 z1, b = y0 y1 . ., c, d the same of r2, r3 */
    const __m256d a = _mm256_unpacklo_pd(r0, r1), b = _mm256_unpackhi_pd(r0, r1);
    const __m256d c = _mm256_unpacklo_pd(r2, r3), d = _mm256_unpackhi_pd(r2, r3);
    return (v3){_mm256_permute2f128_pd(a, c, 0x20), _mm256_permute2f128_pd(b, d, 0x20),
                _mm256_permute2f128_pd(a, c, 0x31)};
}

/* Vertex k of the triangles t[0..3] in y ([n][4], 64-byte aligned: s->x): x, y, z
 * vectors, lane e = t[e]. */
AVX2 v3 vertex4(const double *y, const uint32_t *tri, const uint32_t t[4], int k)
{
#define SF_ROW(e) _mm256_load_pd(SF_X4(y, tri[3 * (size_t)t[e] + k]))
    return columns4(SF_ROW(0), SF_ROW(1), SF_ROW(2), SF_ROW(3));
#undef SF_ROW
}

/* Vertex k's velocity (the [n][3] array v: rows of three, loaded as [x y z 0]) of the
 * triangles t[0..3], as vertex4. */
AVX2 v3 velocity4(const double *v, const uint32_t *tri, const uint32_t t[4], int k)
{
    const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
#define SF_ROW(e) _mm256_maskload_pd(v + 3 * (size_t)tri[3 * (size_t)t[e] + k], xyz)
    return columns4(SF_ROW(0), SF_ROW(1), SF_ROW(2), SF_ROW(3));
#undef SF_ROW
}

AVX2 v3 sub3(v3 a, v3 b)
{
    return (v3){_mm256_sub_pd(a.x, b.x), _mm256_sub_pd(a.y, b.y), _mm256_sub_pd(a.z, b.z)};
}

/* area_vector of sf_sim_step.c: n = 0.5 (u x w), u = b - a, w = c - a */
AVX2 v3 area4(v3 a, v3 b, v3 c)
{
    const __m256d h = _mm256_set1_pd(0.5);
    const v3 u = sub3(b, a), w = sub3(c, a);
    return (v3){_mm256_mul_pd(h, _mm256_sub_pd(_mm256_mul_pd(u.y, w.z), _mm256_mul_pd(u.z, w.y))),
                _mm256_mul_pd(h, _mm256_sub_pd(_mm256_mul_pd(u.z, w.x), _mm256_mul_pd(u.x, w.z))),
                _mm256_mul_pd(h, _mm256_sub_pd(_mm256_mul_pd(u.x, w.y), _mm256_mul_pd(u.y, w.x)))};
}

/* 0.5 (p + x), componentwise */
AVX2 v3 mid4(v3 p, v3 x)
{
    const __m256d h = _mm256_set1_pd(0.5);
    return (v3){_mm256_mul_pd(h, _mm256_add_pd(p.x, x.x)),
                _mm256_mul_pd(h, _mm256_add_pd(p.y, x.y)),
                _mm256_mul_pd(h, _mm256_add_pd(p.z, x.z))};
}

/* one component's term of the swept volume: ((x0 - p0) + (x1 - p1)) + (x2 - p2) times
 * (n0 + 4 nh) + n1 */
AVX2 __m256d swept4(__m256d x0, __m256d x1, __m256d x2, __m256d p0, __m256d p1, __m256d p2,
                    __m256d n0, __m256d nh, __m256d n1)
{
    const __m256d moved = _mm256_add_pd(_mm256_add_pd(_mm256_sub_pd(x0, p0), _mm256_sub_pd(x1, p1)),
                                        _mm256_sub_pd(x2, p2));
    const __m256d four_nh = _mm256_mul_pd(_mm256_set1_pd(4.0), nh);
    const __m256d area = _mm256_add_pd(_mm256_add_pd(n0, four_nh), n1);
    return _mm256_mul_pd(moved, area);
}

/* Each loaded lane's force, as a row [fx fy fz 0], onto its three vertices in f: lane
 * by lane (the triangles' order: a node's sum is the scalar loop's), one vector add a
 * vertex instead of three scalar ones. */
AVX2 void scatter4(double *f, const uint32_t *tri, const uint32_t t[4], unsigned on, __m256d X,
                   __m256d Y, __m256d Z)
{
    /* a = x0 y0 x2 y2, b = x1 y1 x3 y3, c = z0 0 z2 0, d = z1 0 z3 0 */
    const __m256d zero = _mm256_setzero_pd();
    const __m256d a = _mm256_unpacklo_pd(X, Y), b = _mm256_unpackhi_pd(X, Y);
    const __m256d c = _mm256_unpacklo_pd(Z, zero), d = _mm256_unpackhi_pd(Z, zero);
    const __m256d row[4] = {_mm256_permute2f128_pd(a, c, 0x20), _mm256_permute2f128_pd(b, d, 0x20),
                            _mm256_permute2f128_pd(a, c, 0x31), _mm256_permute2f128_pd(b, d, 0x31)};
    for (int e = 0; e < 4; e++) {
        if (!(on >> e & 1)) continue;
        const uint32_t *v = tri + 3 * (size_t)t[e];
        for (int k = 0; k < 3; k++) {
            double *fk = SF_X4(f, v[k]);
            _mm256_store_pd(fk, _mm256_add_pd(_mm256_load_pd(fk), row[e]));
        }
    }
}

/* The four lanes' rows [fx fy fz] to fv[0 .. 11]: full-width stores that overlap, each
 * writing over the 0 of the one before, and the last one's z alone (fv[12] is not the
 * caller's). */
AVX2 void store_rows(double *fv, __m256d X, __m256d Y, __m256d Z)
{
    const __m256d zero = _mm256_setzero_pd();
    const __m256d a = _mm256_unpacklo_pd(X, Y), b = _mm256_unpackhi_pd(X, Y);
    const __m256d c = _mm256_unpacklo_pd(Z, zero), d = _mm256_unpackhi_pd(Z, zero);
    _mm256_storeu_pd(fv, _mm256_permute2f128_pd(a, c, 0x20));
    _mm256_storeu_pd(fv + 3, _mm256_permute2f128_pd(b, d, 0x20));
    _mm256_storeu_pd(fv + 6, _mm256_permute2f128_pd(a, c, 0x31));
    const __m256d r3 = _mm256_permute2f128_pd(b, d, 0x31);
    _mm_storeu_pd(fv + 9, _mm256_castpd256_pd128(r3));
    _mm_store_sd(fv + 11, _mm256_extractf128_pd(r3, 1));
}

/* x - dt v, componentwise: the place before the drift (sf_sim_step.c swept_sum) */
AVX2 v3 before4(v3 x, v3 v, __m256d dt)
{
    return (v3){_mm256_sub_pd(x.x, _mm256_mul_pd(dt, v.x)),
                _mm256_sub_pd(x.y, _mm256_mul_pd(dt, v.y)),
                _mm256_sub_pd(x.z, _mm256_mul_pd(dt, v.z))};
}

/* swept_sum of sf_sim_step.c in each lane: 18 times the volume each triangle swept
 * moving linearly from its place before the step's drift (x - dt v) to x */
AVX2 __m256d swept_sum4(const sf_sim_t *s, const uint32_t t[4], v3 x0, v3 x1, v3 x2, v3 n1)
{
    const __m256d dt = _mm256_set1_pd(s->dt);
    const v3 p0 = before4(x0, velocity4(s->v, s->tri, t, 0), dt);
    const v3 p1 = before4(x1, velocity4(s->v, s->tri, t, 1), dt);
    const v3 p2 = before4(x2, velocity4(s->v, s->tri, t, 2), dt);
    const v3 n0 = area4(p0, p1, p2), nh = area4(mid4(p0, x0), mid4(p1, x1), mid4(p2, x2));
    __m256d sw = _mm256_setzero_pd();
    sw = _mm256_add_pd(sw, swept4(x0.x, x1.x, x2.x, p0.x, p1.x, p2.x, n0.x, nh.x, n1.x));
    sw = _mm256_add_pd(sw, swept4(x0.y, x1.y, x2.y, p0.y, p1.y, p2.y, n0.y, nh.y, n1.y));
    return _mm256_add_pd(sw, swept4(x0.z, x1.z, x2.z, p0.z, p1.z, p2.z, n0.z, nh.z, n1.z));
}

__attribute__((target("avx2"))) void sf__sim_pressure4_avx2(const sf_sim_t *s, const uint32_t t[4],
                                                             unsigned on, const double ends[4],
                                                             double *f, double *fv, double w[4],
                                                             double x[4])
{
    const v3 x0 = vertex4(s->x, s->tri, t, 0), x1 = vertex4(s->x, s->tri, t, 1);
    const v3 x2 = vertex4(s->x, s->tri, t, 2);
    const __m256d P = _mm256_set1_pd(s->opt.p0), P3 = _mm256_set1_pd(s->p0_third);
    const v3 n1 = area4(x0, x1, x2);
    const __m256d fx = _mm256_mul_pd(P3, n1.x);
    const __m256d fy = _mm256_mul_pd(P3, n1.y);
    const __m256d fz = _mm256_mul_pd(P3, n1.z);
    if (f) scatter4(f, s->tri, t, on, fx, fy, fz);
    else store_rows(fv, fx, fy, fz);
    const __m256d e = _mm256_loadu_pd(ends);
    _mm256_storeu_pd(x, _mm256_setzero_pd());
    if (s->press_vol) { /* x_0 . n of every lane */
        _mm256_storeu_pd(w, _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(x0.x, n1.x),
                                                        _mm256_mul_pd(x0.y, n1.y)),
                                          _mm256_mul_pd(x0.z, n1.z)));
        if (!s->press_mixed || on == 0xf) return;
        /* the lanes not on: -(2 - ends) sw / 12 */
        const __m256i bit = _mm256_set_epi64x(8, 4, 2, 1);
        const __m256d now = _mm256_castsi256_pd(_mm256_cmpeq_epi64(
            _mm256_and_si256(_mm256_set1_epi64x((long long)on), bit), bit));
        const __m256d sw = swept_sum4(s, t, x0, x1, x2, n1);
        const __m256d back = _mm256_mul_pd(_mm256_sub_pd(_mm256_set1_pd(2.0), e),
                                           _mm256_div_pd(sw, _mm256_set1_pd(12.0)));
        _mm256_storeu_pd(x, _mm256_andnot_pd(now, _mm256_xor_pd(back, _mm256_set1_pd(-0.0))));
        return;
    }
    const __m256d loaded = _mm256_cmp_pd(e, _mm256_setzero_pd(), _CMP_NEQ_OQ);
    const __m256d sw = swept_sum4(s, t, x0, x1, x2, n1);
    const __m256d a = _mm256_mul_pd(_mm256_mul_pd(P, _mm256_div_pd(sw, _mm256_set1_pd(18.0))),
                                    _mm256_set1_pd(0.5));
    _mm256_storeu_pd(w, _mm256_and_pd(loaded, _mm256_mul_pd(a, e)));
}

#else /* the scalar loop only (s->simd is 0) */

void sf__sim_pressure4_avx2(const sf_sim_t *s, const uint32_t t[4], unsigned on,
                            const double ends[4], double *f, double *fv, double w[4],
                            double x[4])
{
    (void)s; (void)t; (void)on; (void)ends; (void)f; (void)fv; (void)w; (void)x;
}

#endif
