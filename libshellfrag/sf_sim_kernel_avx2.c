/*
 * The spring loops with AVX2 (x86-64, chosen at run time), four springs at a time in
 * spring order, on the padded [n][4] positions and forces and the [n][3] velocities:
 * the undamped loop (with the fused half kick and drift) and the damped one (dashpots).
 *
 * Why this shape (measured on the AMD EPYC this was tuned on, bench/sim_speed):
 * - The divider does one vector sqrt or divide as fast as one scalar one (about 8 and
 *   4 cycles): with scalar sqrt and divide they alone cost ~3.5 ns per spring. So
 *   sqrt, divide and the break test run on four springs per vector. Beyond that the
 *   divider does not limit the loop (N = 23,000, one thread, in-process A/B with fresh
 *   runs): two groups' sqrt and divide on eight lanes (AVX-512; ~0.45 instead of ~0.9 ns
 *   of divider time per spring) ran 3-5% slower (the lanes' inserts and extracts, the
 *   eight springs' indices spilled), the divide's result kept off the force's
 *   dependency chain gained nothing, and applying a group's forces one group after its
 *   sqrt and divide gained nothing either (eight groups after, x reloaded: 10% slower).
 * - A branch at each row end (rows hold ~3 springs, of varying length) is mispredicted
 *   every few springs; the loop is flat over springs instead and adds each spring's
 *   force to f_i and f_j in memory, in spring order. Every f_n then receives its
 *   contributions in the order of the spring index (reactions from lower rows first,
 *   then its own row), exactly as in the scalar loop.
 * - The half kick (and the next step's drift) of the nodes is a pass of its own after
 *   the springs (one branch per node, almost always taken the same way).
 * - Each spring's vector d = x_j - x_i stays one vector (lanes x, y, z, 0) for the
 *   force update; the four d are transposed to x, y, z vectors for r^2; k, l0, lcrit of
 *   the four are one vector load each, and the ends come as 4 i, 4 j (sf__sgroup e4),
 *   so that the loads need no address arithmetic.
 * - The far ends j of rows ahead are prefetched from SF__PREFETCH_NODES nodes on, all
 *   four from SF__PREFETCH_ALL_NODES (at N = 10^6 they miss the caches; at 23,000 the
 *   prefetches only cost instructions).
 * - Ends and parameters of four springs are one 128-byte record (sf__sgroup): one
 *   stream through one pointer (sf__kern). A block's rows start at any spring: the
 *   springs before its first whole group and after its last go one at a time
 *   (single, single_damped: the operations of one lane).
 *
 * Bitwise the same as the scalar loop in sf_sim_step.c (block_springs), which keeps
 * results independent of the CPU: every lane does the scalar operations in the scalar
 * order: r^2 = (dx dx + dy dy) + dz dz, r = sqrt(r^2) (correctly rounded either way),
 * g = (k (r - l0)) / r, candidate when r > lcrit, f_i += g d, f_j -= g d, then
 * v += a f and the drift (sf__sim_drift_node). No FMA (-ffp-contract=off).
 */
#include <string.h>

#include "sf_sim_internal.h"

/* SF_SCALAR_ONLY (a CI build) compiles the scalar loop only, as on a CPU without AVX2, so
 * that its results are tested on this machine too. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(SF_SCALAR_ONLY)
#include <immintrin.h>

int sf__sim_have_avx2(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}

#define AVX2 __attribute__((target("avx2"), always_inline)) static inline

/* f_a += gd; f_j -= gd unless j is another block's node (its owner adds it). In the
 * last block (hi = n, the only block with one thread) every j is its own, and with
 * ghosts (sf_sim_ghost.c: the kernels with threads) every j is its own or its
 * ghost slot, whose f is scratch: the kernels are compiled a second time with last = 1,
 * without the test.
 * In assembly, so that each update addresses f_n as (f, 4 n, 8), the form the x loads
 * use: from intrinsics GCC 12 computed every address into a register of its own (a lea
 * and an add, 4 of ~35 instructions per spring) and then ran short of registers. The
 * "memory" clobber keeps every other access to f in program order around it. */
AVX2 void add_pair(double *f, uint32_t a4, uint32_t j4, uint32_t hi4, __m256d gd,
                   const int last)
{
    /* the arguments are 4 a, 4 j, 4 hi (sf__sgroup e4): f_a at byte 8 (4 a); unaligned forms:
     * fd comes from calloc (as fast as the aligned ones on f). last = 2: f_j only (an
     * incoming spring, sf__sim_incoming_avx2) */
    __m256d t;
    if (last != 2)
        __asm__ volatile("vaddpd (%[f],%q[a],8), %[g], %[t]\n\t"
                         "vmovupd %[t], (%[f],%q[a],8)"
                         : [t] "=&x"(t)
                         : [f] "r"(f), [a] "r"((uint64_t)a4), [g] "x"(gd)
                         : "memory");
    if (last || j4 < hi4)
        __asm__ volatile("vmovupd (%[f],%q[j],8), %[t]\n\t"
                         "vsubpd %[g], %[t], %[t]\n\t"
                         "vmovupd %[t], (%[f],%q[j],8)"
                         : [t] "=&x"(t)
                         : [f] "r"(f), [j] "r"((uint64_t)j4), [g] "x"(gd)
                         : "memory");
}

/* x_n of the [n][4] array y from 4 n: byte 8 (4 n), the address mode of f_n */
#define SF_AT4(y, n4) ((const double *)((const char *)(y) + 8 * (size_t)(n4)))
/* v_n (lanes 0-2) of the [n][3] array y from 4 n: byte 6 (4 n) */
#define SF_AT3(y, n4) ((const double *)((const char *)(y) + 6 * (size_t)(n4)))

/* Prefetch x_j and f_j of the four springs SF__AHEAD springs ahead (or of the current
 * ones near the end: e4 must stay inside the array), of two of them (lanes 0 and 2)
 * unless all, and the records of the springs SF__SG_AHEAD beyond. At N = 10^6 the far
 * ends j of the rows miss the caches (7.5 -> 4.6 ns per spring-step with two lanes; all
 * four another 8-9% faster, in-process A/B, 1 and 2 threads; at 300,000 4-8%; at
 * 100,000 2% slower). s->prefetch chooses (sf_sim_build.c:
 * none below SF__PREFETCH_NODES, all four from SF__PREFETCH_ALL_NODES on). */
#define SF__AHEAD 160
/* and the spring records SF__SG_AHEAD springs beyond: the loads of e4 SF__AHEAD springs
 * ahead (for the far ends' addresses) missed the caches, and every miss held up the
 * loop (at N = 10^6 a quarter of the loop's samples were on one of those loads; the
 * hardware's stream prefetch does not run that far ahead). In one process, taking
 * turns, one thread: 128 springs beyond 25% faster, 256 another 4%, 512 as 128; two
 * threads (128) 7-10% faster. */
#define SF__SG_AHEAD 256
AVX2 void prefetch_ends(const double *x, const double *f, const sf__sgroup *sg, uint32_t q,
                        uint32_t qend, int all)
{
    const uint32_t *e4 = sg[(q + SF__AHEAD + 4 <= qend ? q + SF__AHEAD : q) >> 2].e4;
    if (q + SF__AHEAD + SF__SG_AHEAD + 4 <= qend) {
        const char *g = (const char *)(sg + ((q + SF__AHEAD + SF__SG_AHEAD) >> 2));
        _mm_prefetch(g, _MM_HINT_T0);
        _mm_prefetch(g + 64, _MM_HINT_T0);
    }
#define SF_PF(k) (_mm_prefetch((const char *)SF_AT4(x, e4[k]), _MM_HINT_T0), \
                  _mm_prefetch((const char *)f + 8 * (size_t)e4[k], _MM_HINT_T0))
    SF_PF(1);
    SF_PF(5);
    if (all) {
        SF_PF(3);
        SF_PF(7);
    }
#undef SF_PF
}

/* four [x y z 0] vectors -> the x, y and z of the four */
AVX2 void transpose3(__m256d d0, __m256d d1, __m256d d2, __m256d d3, __m256d *x, __m256d *y,
                     __m256d *z)
{
    const __m256d t0 = _mm256_unpacklo_pd(d0, d1), t1 = _mm256_unpackhi_pd(d0, d1);
    const __m256d t2 = _mm256_unpacklo_pd(d2, d3), t3 = _mm256_unpackhi_pd(d2, d3);
    *x = _mm256_permute2f128_pd(t0, t2, 0x20);
    *y = _mm256_permute2f128_pd(t1, t3, 0x20);
    *z = _mm256_permute2f128_pd(t0, t2, 0x31);
}

/* The force factor g = (k (r - l0)) / r of four springs from their d = x_j - x_i, with
 * r^2 = (dx dx + dy dy) + dz dz, and their break test r > lcrit (a lane mask). */
AVX2 __m256d force_factor(__m256d d0, __m256d d1, __m256d d2, __m256d d3, __m256d kk,
                          __m256d l0, __m256d lc, int *brk)
{
    __m256d dx, dy, dz;
    transpose3(d0, d1, d2, d3, &dx, &dy, &dz);
    const __m256d r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                     _mm256_mul_pd(dz, dz));
    const __m256d r = _mm256_sqrt_pd(r2);
    const __m256d g = _mm256_div_pd(_mm256_mul_pd(kk, _mm256_sub_pd(r, l0)), r);
    *brk = _mm256_movemask_pd(_mm256_cmp_pd(r, lc, _CMP_GT_OQ));
    return g;
}

/* The arrays the spring loops read, loaded from *s once per block: the force updates'
 * "memory" clobber would otherwise make every group of four reload each pointer (one
 * to four percent of the step at 23,000, eight at 10^6: in-process A/B). */
typedef struct sf__kern {
    const double *x;
    double *f;
    const sf__sgroup *sg;
    int prefetch;
    uint32_t chunk; /* s->kick_chunk */
} sf__kern;

AVX2 sf__kern kern_of(const sf_sim_t *s)
{
    const sf__kern K = {s->x, s->f, s->sg, s->prefetch, s->kick_chunk};
    return K;
}

/* k, l0, lcrit of a group of four springs */
AVX2 void spring_params(const sf__sgroup *g, __m256d *k, __m256d *l0, __m256d *lc)
{
    *k = _mm256_load_pd(g->k);
    *l0 = _mm256_load_pd(g->l0);
    *lc = _mm256_load_pd(g->lc);
}

/* The scalar half kick (and drift) of node i, as in the reference loop. */
AVX2 int kick_node(sf_sim_t *s, uint32_t i, double hkick, int predrift)
{
    double *fi = s->f + 4 * (size_t)i, *vi = s->v + 3 * (size_t)i;
    const double fx = fi[0], fy = fi[1], fz = fi[2], a = hkick * s->inv_m[i];
    vi[0] += a * fx;
    vi[1] += a * fy;
    vi[2] += a * fz;
    if (!predrift || s->defer[i]) return 0;
    _mm256_store_pd(fi, _mm256_setzero_pd()); /* used up */
    return sf__sim_drift_node(SF_X4(s->xn, i), SF_X(s, i), vi, fx, fy, fz, a, s->dt, s->x_limit);
}

/* Half kick v += a f (a = hkick / m) of nodes [lo, hi) and, with predrift, the next
 * step's v += a f, xn = x + dt v of the nodes without a defer flag; returns nonzero if
 * a drifted node diverged. Four nodes at a time: their 12 velocity coordinates are
 * three vectors of the [n][3] array, their forces are rearranged from [n][4] to match,
 * the new velocities back to [n][4] for the drift; each lane does the scalar
 * operations of kick_node. */
AVX2 int kick_nodes(sf_sim_t *s, uint32_t lo, uint32_t hi, double hkick, int predrift)
{
    const double *x = s->x;
    double *xn = s->xn, *restrict v = s->v, *restrict f = s->f;
    const double *restrict im = s->inv_m;
    const uint8_t *restrict defer = s->defer;
    const __m256d hk = _mm256_set1_pd(hkick), dt = _mm256_set1_pd(s->dt);
    const __m256d xl = _mm256_set1_pd(s->x_limit), sign = _mm256_set1_pd(-0.0);
    const __m256d zero = _mm256_setzero_pd();
    int bad = 0;
    /* all lanes of every drifted vector within x_limit so far (one test at the end) */
    __m256d okv = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    uint32_t i = lo;
    for (; i < hi && (i & 3); i++) bad |= kick_node(s, i, hkick, predrift);
    for (; i + 4 <= hi; i += 4) {
        uint32_t fl;
        memcpy(&fl, defer + i, 4);
        if (predrift && fl) {
            for (uint32_t e = 0; e < 4; e++) bad |= kick_node(s, i + e, hkick, predrift);
            continue;
        }
        double *fp = f + 4 * (size_t)i, *vp = v + 3 * (size_t)i;
        const __m256d f0 = _mm256_load_pd(fp), f1 = _mm256_load_pd(fp + 4);
        const __m256d f2 = _mm256_load_pd(fp + 8), f3 = _mm256_load_pd(fp + 12);
        /* [x0 y0 z0 x1] [y1 z1 x2 y2] [z2 x3 y3 z3] */
        const __m256d fa = _mm256_blend_pd(f0, _mm256_permute4x64_pd(f1, 0x00), 0x8);
        const __m256d fb = _mm256_blend_pd(_mm256_permute4x64_pd(f1, 0x09),
                                           _mm256_permute4x64_pd(f2, 0x40), 0xc);
        const __m256d fc = _mm256_blend_pd(_mm256_permute4x64_pd(f3, 0x90),
                                           _mm256_permute4x64_pd(f2, 0x02), 0x1);
        const __m256d am = _mm256_mul_pd(hk, _mm256_loadu_pd(im + i));
        const __m256d aa = _mm256_permute4x64_pd(am, 0x40), ab = _mm256_permute4x64_pd(am, 0xa5);
        const __m256d ac = _mm256_permute4x64_pd(am, 0xfe);
        __m256d va = _mm256_add_pd(_mm256_loadu_pd(vp), _mm256_mul_pd(aa, fa));
        __m256d vb = _mm256_add_pd(_mm256_loadu_pd(vp + 4), _mm256_mul_pd(ab, fb));
        __m256d vc = _mm256_add_pd(_mm256_loadu_pd(vp + 8), _mm256_mul_pd(ac, fc));
        if (predrift) {
            va = _mm256_add_pd(va, _mm256_mul_pd(aa, fa));
            vb = _mm256_add_pd(vb, _mm256_mul_pd(ab, fb));
            vc = _mm256_add_pd(vc, _mm256_mul_pd(ac, fc));
            /* [vx vy vz 0] of each node: [x0 y0 z0 x1] [y1 z1 x2 y2] [z2 x3 y3 z3] */
            const __m256d v0 = _mm256_blend_pd(va, zero, 0x8);
            const __m256d v1 = _mm256_blend_pd(
                _mm256_permute4x64_pd(_mm256_permute2f128_pd(va, vb, 0x21), 0xf9), zero, 0x8);
            const __m256d v2 = _mm256_blend_pd(_mm256_permute2f128_pd(vb, vc, 0x21), zero, 0x8);
            const __m256d v3 = _mm256_blend_pd(_mm256_permute4x64_pd(vc, 0xf9), zero, 0x8);
            const double *xp = x + 4 * (size_t)i;
            double *xq = xn + 4 * (size_t)i;
            const __m256d x0 = _mm256_add_pd(_mm256_load_pd(xp), _mm256_mul_pd(dt, v0));
            const __m256d x1 = _mm256_add_pd(_mm256_load_pd(xp + 4), _mm256_mul_pd(dt, v1));
            const __m256d x2 = _mm256_add_pd(_mm256_load_pd(xp + 8), _mm256_mul_pd(dt, v2));
            const __m256d x3 = _mm256_add_pd(_mm256_load_pd(xp + 12), _mm256_mul_pd(dt, v3));
            _mm256_store_pd(xq, x0);
            _mm256_store_pd(xq + 4, x1);
            _mm256_store_pd(xq + 8, x2);
            _mm256_store_pd(xq + 12, x3);
            /* |x| <= x_limit, false for NaN as in sf__sim_drift_node (lane 3 is 0) */
#define SF_OK4(y) _mm256_cmp_pd(_mm256_andnot_pd(sign, y), xl, _CMP_LE_OQ)
            okv = _mm256_and_pd(okv, _mm256_and_pd(_mm256_and_pd(SF_OK4(x0), SF_OK4(x1)),
                                                   _mm256_and_pd(SF_OK4(x2), SF_OK4(x3))));
#undef SF_OK4
            _mm256_store_pd(fp, zero);
            _mm256_store_pd(fp + 4, zero);
            _mm256_store_pd(fp + 8, zero);
            _mm256_store_pd(fp + 12, zero);
        }
        _mm256_storeu_pd(vp, va);
        _mm256_storeu_pd(vp + 4, vb);
        _mm256_storeu_pd(vp + 8, vc);
    }
    for (; i < hi; i++) bad |= kick_node(s, i, hkick, predrift);
    return bad | (_mm256_movemask_pd(okv) != 0xf);
}

/* Springs q .. q+3 (group G: q a multiple of 4) of the block [.., hi) (qend: its end):
 * forces into f, break candidates appended to cand[*nc] (and their ends flagged, with
 * predrift). pf: K->prefetch, a constant (the loops are compiled for each level). */
AVX2 void group4(sf_sim_t *s, const sf__kern *K, const sf__sgroup *G, uint32_t q, uint32_t qend,
                 uint32_t hi, uint32_t *cand, uint32_t *nc, int predrift, const int last,
                 const int pf)
{
    const double *restrict x = K->x;
    double *f = K->f;
    const uint32_t hi4 = 4 * hi;
    const uint32_t *e4 = G->e4; /* 4 a, 4 j */
    if (pf) prefetch_ends(x, f, K->sg, q, qend, pf == 2);
    const uint32_t a0 = e4[0], a1 = e4[2], a2 = e4[4], a3 = e4[6];
    const uint32_t j0 = e4[1], j1 = e4[3], j2 = e4[5], j3 = e4[7];
#define SF_D(a, j) _mm256_sub_pd(_mm256_load_pd(SF_AT4(x, j)), _mm256_load_pd(SF_AT4(x, a)))
    const __m256d d0 = SF_D(a0, j0), d1 = SF_D(a1, j1), d2 = SF_D(a2, j2), d3 = SF_D(a3, j3);
#undef SF_D
    __m256d kk, l0, lc;
    spring_params(G, &kk, &l0, &lc);
    int brk;
    const __m256d g = force_factor(d0, d1, d2, d3, kk, l0, lc, &brk);
    if (__builtin_expect(brk != 0, 0))
        for (uint32_t e = 0; e < 4; e++)
            if (brk >> e & 1) {
                cand[(*nc)++] = q + e;
                if (predrift) sf__sim_defer_pair(s->defer, SF_SI(s, q + e), s->sp[q + e].j, hi);
            }
    add_pair(f, a0, j0, hi4, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0x00), d0), last);
    add_pair(f, a1, j1, hi4, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0x55), d1), last);
    add_pair(f, a2, j2, hi4, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0xaa), d2), last);
    add_pair(f, a3, j3, hi4, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0xff), d3), last);
}

/* Spring q alone (before the block's first group or after its last), with the
 * operations of a lane of group4. */
AVX2 void single(sf_sim_t *s, uint32_t q, uint32_t hi, uint32_t *cand, uint32_t *nc,
                 int predrift, const int last)
{
    const uint32_t a4 = s->sg[q >> 2].e4[2 * (q & 3)], j4 = s->sg[q >> 2].e4[2 * (q & 3) + 1];
    const __m256d d = _mm256_sub_pd(_mm256_load_pd(SF_AT4(s->x, j4)), _mm256_load_pd(SF_AT4(s->x, a4)));
    const __m128d lo2 = _mm256_castpd256_pd128(d), hi2 = _mm256_extractf128_pd(d, 1);
    const double ddx = _mm_cvtsd_f64(lo2), ddy = _mm_cvtsd_f64(_mm_unpackhi_pd(lo2, lo2));
    const double ddz = _mm_cvtsd_f64(hi2);
    const double r = _mm_cvtsd_f64(_mm_sqrt_pd(_mm_set_sd(ddx * ddx + ddy * ddy + ddz * ddz)));
    const double g = SF_SK(s, q) * (r - SF_SL0(s, q)) / r;
    if (__builtin_expect(r > SF_SLC(s, q), 0)) {
        cand[(*nc)++] = q;
        if (predrift) sf__sim_defer_pair(s->defer, SF_SI(s, q), s->sp[q].j, hi);
    }
    add_pair(s->f, a4, j4, 4 * hi, _mm256_mul_pd(_mm256_set1_pd(g), d), last);
}

/* The springs q .. qend of the block [lo, hi) (rows, rows_damped) and, with hkick != 0,
 * the fused kick (and drift) of its nodes: one at a time (one) up to the first group
 * boundary (a block's rows start anywhere), then the groups (grp), walked with a
 * pointer, in a loop for each prefetch level, then the last ones one at a time.
 * The groups go in chunks of s->kick_chunk springs (SF__KICK_CHUNK); after each chunk
 * the nodes whose forces are complete get kicked (kick) while their x, v and f are
 * still in the caches: every spring is (i, j > i) in row i, so once the springs before
 * q are done, the nodes below i_q have all theirs (and no spring still to come reads
 * their x or v). The operations are those of one kick after all springs, so are the
 * bits. */
#define SF_BLOCK_SPRINGS(one, grp, kick)                                               \
    do {                                                                               \
        uint32_t kq = lo; /* the nodes below are kicked */                             \
        for (; q < qend && (q & 3); q++) one(s, q, hi, cand, &nc, predrift, last);    \
        const sf__sgroup *G = K.sg + (q >> 2);                                         \
        while (q + 4 <= qend) {                                                        \
            const uint32_t qc = qend - q - 4 >= K.chunk ? q + K.chunk : qend & ~3u;     \
            if (K.prefetch == 2)                                                       \
                for (; q < qc; q += 4, G++)                                            \
                    grp(s, &K, G, q, qend, hi, cand, &nc, predrift, last, 2);          \
            else if (K.prefetch)                                                       \
                for (; q < qc; q += 4, G++)                                            \
                    grp(s, &K, G, q, qend, hi, cand, &nc, predrift, last, 1);          \
            else                                                                       \
                for (; q < qc; q += 4, G++)                                            \
                    grp(s, &K, G, q, qend, hi, cand, &nc, predrift, last, 0);          \
            /* down to a multiple of 4: the kick's vector path */                      \
            const uint32_t done = q < qend ? SF_SI(s, q) & ~3u : kq;                      \
            if (hkick != 0.0 && done > kq) {                                           \
                bad |= kick(s, kq, done, hkick, predrift);                             \
                kq = done;                                                             \
            }                                                                          \
        }                                                                              \
        for (; q < qend; q++) one(s, q, hi, cand, &nc, predrift, last);                \
        if (hkick != 0.0) bad |= kick(s, kq, hi, hkick, predrift);                     \
    } while (0)

AVX2 uint32_t rows(sf_sim_t *s, sf__block *B, uint32_t *cand, double hkick, int predrift,
                   const int last)
{
    const uint32_t lo = B->lo, hi = B->hi, qend = s->row[hi];
    uint32_t nc = 0, q = s->row[lo];
    int bad = 0;
    const sf__kern K = kern_of(s);
    SF_BLOCK_SPRINGS(single, group4, kick_nodes);
    B->pre_bad = (uint32_t)bad;
    return nc;
}

__attribute__((target("avx2"))) uint32_t sf__sim_rows_avx2(sf_sim_t *s, sf__block *B,
                                                          uint32_t *cand, double hkick,
                                                          int predrift)
{
    /* with ghosts every far end j is the block's own node or its ghost slot */
    return B->hi == s->n || s->ghosts ? rows(s, B, cand, hkick, predrift, 1)
                                      : rows(s, B, cand, hkick, predrift, 0);
}

/* Incoming springs (from lower blocks) four at a time: their ends and parameters come
 * through the list in_sp (scalar loads; the near ends i from their ghost slots in_g,
 * sf_sim_ghost.c), the lanes do the operations of group4, and
 * each adds only the reaction -g d to its node j, in list (= spring) order. About 700
 * of the 69,000 springs at N = 23,000 with two threads, but scalar they cost ~6% of a
 * thread's step (a scalar sqrt and divide each). */
__attribute__((target("avx2"))) uint32_t sf__sim_incoming_avx2(sf_sim_t *s, sf__block *B,
                                                              int predrift)
{
    const double *restrict x = s->x;
    double *f = s->f;
    const uint32_t *restrict in = s->in_sp, *restrict ig = s->in_g;
    const sf__sgroup *restrict sg = s->sg;
    const sf__spring *restrict sp = s->sp;
    uint32_t p = B->in_lo;
    for (; p + 4 <= B->in_hi; p += 4) {
        const uint32_t q0 = in[p], q1 = in[p + 1], q2 = in[p + 2], q3 = in[p + 3];
        const uint32_t j0 = 4 * sp[q0].j, j1 = 4 * sp[q1].j, j2 = 4 * sp[q2].j, j3 = 4 * sp[q3].j;
#define SF_D(k, j) _mm256_sub_pd(_mm256_load_pd(SF_AT4(x, j)), _mm256_load_pd(SF_AT4(x, ig[p + k])))
        const __m256d d0 = SF_D(0, j0), d1 = SF_D(1, j1), d2 = SF_D(2, j2), d3 = SF_D(3, j3);
#undef SF_D
#define SF_P(a) _mm256_set_pd(sg[q3 >> 2].a[q3 & 3], sg[q2 >> 2].a[q2 & 3], \
                              sg[q1 >> 2].a[q1 & 3], sg[q0 >> 2].a[q0 & 3])
        int brk;
        const __m256d g = force_factor(d0, d1, d2, d3, SF_P(k), SF_P(l0), SF_P(lc), &brk);
#undef SF_P
        if (predrift && __builtin_expect(brk != 0, 0)) {
            const uint32_t j4[4] = {j0, j1, j2, j3};
            for (int k = 0; k < 4; k++)
                if (brk >> k & 1) {
                    s->defer[j4[k] / 4] = 1;
                    sf__sim_icand(s, B, p + (uint32_t)k);
                }
        }
        /* f_j -= g d: add_pair's second half (j is always ours here) */
        add_pair(f, j0, j0, 0, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0x00), d0), 2);
        add_pair(f, j1, j1, 0, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0x55), d1), 2);
        add_pair(f, j2, j2, 0, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0xaa), d2), 2);
        add_pair(f, j3, j3, 0, _mm256_mul_pd(_mm256_permute4x64_pd(g, 0xff), d3), 2);
    }
    return p;
}

/* The damped loop (dashpots along the springs, sf_sim_step.c block_springs with
 * damped): the same flat loop, four springs at a time, with the relative velocity
 * w = v_j - v_i of each spring; each lane does the scalar operations in the scalar
 * order: dvd = (wx dx + wy dy) + wz dz, gd = (c dvd) / (r r), g = (k (r - l0)) / r + gd,
 * fd_i += gd d, fd_j -= gd d, f_i += g d, f_j -= g d. No fused kick (the damped kick
 * books the dashpots' work and runs in a pass of its own). */
AVX2 void damped_pair(double *f, double *fd, uint32_t a4, uint32_t j4, uint32_t hi4, __m256d g,
                      __m256d gd, __m256d d, const int last)
{
    add_pair(fd, a4, j4, hi4, _mm256_mul_pd(gd, d), last);
    add_pair(f, a4, j4, hi4, _mm256_mul_pd(g, d), last);
}

/* The damped half kick of one node in registers: v1 = v0 + a f lane by lane, then
 * w = ((0 + p0) + p1) + p2 with p = fd (v0 + v1) and dloss -= (0.5 h) w, as
 * sf__sim_damped_kick_node does with scalars. */
AVX2 __m256d damped_kick_vec(__m256d v0, __m256d f, __m256d fd, __m256d a, double h,
                             double *dloss)
{
    const __m256d v1 = _mm256_add_pd(v0, _mm256_mul_pd(a, f));
    const __m256d p = _mm256_mul_pd(fd, _mm256_add_pd(v0, v1));
    const __m128d lo = _mm256_castpd256_pd128(p);
    double w = 0.0;
    w += _mm_cvtsd_f64(lo);
    w += _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo));
    w += _mm_cvtsd_f64(_mm256_extractf128_pd(p, 1));
    *dloss -= 0.5 * h * w;
    return v1;
}

/* lanes 0-2 of a vector to a [3] array: two stores (a masked store is slow on AMD) */
AVX2 void store3(double *p, __m256d a)
{
    _mm_storeu_pd(p, _mm256_castpd256_pd128(a));
    _mm_store_sd(p + 2, _mm256_extractf128_pd(a, 1));
}

/* The damped half kick of nodes [lo, hi) and, with predrift, the next step's kick and
 * drift of the nodes without a defer flag, node by node, everything in registers (a
 * vector reload of values just stored one by one would wait for the stores). */
AVX2 int kick_nodes_damped(sf_sim_t *s, uint32_t lo, uint32_t hi, double hkick, int predrift)
{
    const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
    const __m256d dt = _mm256_set1_pd(s->dt), xl = _mm256_set1_pd(s->x_limit);
    const __m256d sign = _mm256_set1_pd(-0.0);
    int bad = 0;
    for (uint32_t i = lo; i < hi; i++) {
        double *fi = s->f + 4 * (size_t)i, *vi = s->v + 3 * (size_t)i;
        const __m256d f = _mm256_load_pd(fi), fd = _mm256_loadu_pd(s->fd + 4 * (size_t)i);
        const __m256d a = _mm256_set1_pd(hkick * s->inv_m[i]);
        __m256d v = damped_kick_vec(_mm256_maskload_pd(vi, xyz), f, fd, a, hkick, s->dloss + i);
        if (predrift && !s->defer[i]) {
            v = damped_kick_vec(v, f, fd, a, hkick, s->dloss + i);
            const __m256d x = _mm256_add_pd(_mm256_load_pd(SF_X(s, i)), _mm256_mul_pd(dt, v));
            _mm256_store_pd(SF_X4(s->xn, i), x);
            /* |x| <= x_limit in lanes 0-2 (lane 3 is 0), false for NaN */
            bad |= (_mm256_movemask_pd(_mm256_cmp_pd(_mm256_andnot_pd(sign, x), xl, _CMP_LE_OQ)) & 7) != 7;
            _mm256_store_pd(fi, _mm256_setzero_pd()); /* used up */
            _mm256_storeu_pd(s->fd + 4 * (size_t)i, _mm256_setzero_pd());
        }
        store3(vi, v);
    }
    return bad;
}

/* w = v_j - v_i from four-double loads of the [n][3] velocities: lane 3 is the next
 * node's x (past the last node, the node arena's next array: sf_sim_build.c, node_arena),
 * which transpose3 drops and no lane uses (masked loads: the damped loop 1.5-2.5% slower,
 * N = 23,000, one thread). a, j: 4 times the node (as in sf__sgroup). A far end j that is
 * a ghost slot (4 j >= 4 n, with ghosts) has its velocity copy at the same index:
 * s->vgh = v + 3 n (sf_sim_build.c, node_arena) */
#define SF_DIFF(y, a, j) \
    _mm256_sub_pd(_mm256_loadu_pd(SF_AT3(y, j)), _mm256_loadu_pd(SF_AT3(y, a)))
#define SF_DX(a, j) _mm256_sub_pd(_mm256_load_pd(SF_AT4(x, j)), _mm256_load_pd(SF_AT4(x, a)))

/* Damped spring q alone (before the block's first group or after its last), with the
 * operations of a lane of the group loop in rows_damped. */
AVX2 void single_damped(sf_sim_t *s, uint32_t q, uint32_t hi, uint32_t *cand, uint32_t *nc,
                        int predrift, const int last)
{
    const double *restrict x = s->x, *restrict v = s->v;
    const uint32_t a4 = s->sg[q >> 2].e4[2 * (q & 3)], j4 = s->sg[q >> 2].e4[2 * (q & 3) + 1];
    const __m256d d = SF_DX(a4, j4), w = SF_DIFF(v, a4, j4);
    double dd[4], ww[4];
    _mm256_storeu_pd(dd, d);
    _mm256_storeu_pd(ww, w);
    const double r = _mm_cvtsd_f64(_mm_sqrt_pd(_mm_set_sd(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2])));
    const double dvd = ww[0] * dd[0] + ww[1] * dd[1] + ww[2] * dd[2];
    const double gd = s->c[q] * dvd / (r * r);
    const double g = SF_SK(s, q) * (r - SF_SL0(s, q)) / r + gd;
    if (__builtin_expect(r > SF_SLC(s, q), 0)) {
        cand[(*nc)++] = q;
        if (predrift) sf__sim_defer_pair(s->defer, SF_SI(s, q), s->sp[q].j, hi);
    }
    damped_pair(s->f, s->fd, a4, j4, 4 * hi, _mm256_set1_pd(g), _mm256_set1_pd(gd), d, last);
}

/* Damped springs q .. q+3 (group G: q a multiple of 4) of the block [.., hi), as group4
 * with the dashpots: w = v_j - v_i of each, gd and g, fd and f updated. */
AVX2 void group4_damped(sf_sim_t *s, const sf__kern *K, const sf__sgroup *G, uint32_t q,
                        uint32_t qend, uint32_t hi, uint32_t *cand, uint32_t *nc, int predrift,
                        const int last, const int pf)
{
    const double *restrict x = K->x, *restrict v = s->v, *restrict c = s->c;
    double *f = K->f, *fd = s->fd;
    const uint32_t hi4 = 4 * hi;
    const uint32_t *e4 = G->e4;
    if (pf) prefetch_ends(x, f, K->sg, q, qend, pf == 2);
    const uint32_t a0 = e4[0], a1 = e4[2], a2 = e4[4], a3 = e4[6];
    const uint32_t j0 = e4[1], j1 = e4[3], j2 = e4[5], j3 = e4[7];
    const __m256d d0 = SF_DX(a0, j0), d1 = SF_DX(a1, j1);
    const __m256d d2 = SF_DX(a2, j2), d3 = SF_DX(a3, j3);
    __m256d dx, dy, dz, wx, wy, wz, kk, l0, lc;
    transpose3(d0, d1, d2, d3, &dx, &dy, &dz);
    transpose3(SF_DIFF(v, a0, j0), SF_DIFF(v, a1, j1), SF_DIFF(v, a2, j2), SF_DIFF(v, a3, j3),
               &wx, &wy, &wz);
    const __m256d r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                     _mm256_mul_pd(dz, dz));
    const __m256d dvd = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(wx, dx), _mm256_mul_pd(wy, dy)),
                                      _mm256_mul_pd(wz, dz));
    spring_params(G, &kk, &l0, &lc);
    const __m256d r = _mm256_sqrt_pd(r2);
    const __m256d gd = _mm256_div_pd(_mm256_mul_pd(_mm256_loadu_pd(c + q), dvd),
                                     _mm256_mul_pd(r, r));
    const __m256d g = _mm256_add_pd(_mm256_div_pd(_mm256_mul_pd(kk, _mm256_sub_pd(r, l0)), r), gd);
    const int brk = _mm256_movemask_pd(_mm256_cmp_pd(r, lc, _CMP_GT_OQ));
    if (__builtin_expect(brk != 0, 0))
        for (uint32_t e = 0; e < 4; e++)
            if (brk >> e & 1) {
                cand[(*nc)++] = q + e;
                if (predrift) sf__sim_defer_pair(s->defer, SF_SI(s, q + e), s->sp[q + e].j, hi);
            }
#define SF_LANE(e) _mm256_permute4x64_pd(g, 0x55 * (e)), _mm256_permute4x64_pd(gd, 0x55 * (e))
    damped_pair(f, fd, a0, j0, hi4, SF_LANE(0), d0, last);
    damped_pair(f, fd, a1, j1, hi4, SF_LANE(1), d1, last);
    damped_pair(f, fd, a2, j2, hi4, SF_LANE(2), d2, last);
    damped_pair(f, fd, a3, j3, hi4, SF_LANE(3), d3, last);
#undef SF_LANE
}

AVX2 uint32_t rows_damped(sf_sim_t *s, sf__block *B, uint32_t *cand, double hkick, int predrift,
                          const int last)
{
    const uint32_t lo = B->lo, hi = B->hi, qend = s->row[hi];
    uint32_t nc = 0, q = s->row[lo];
    int bad = 0;
    const sf__kern K = kern_of(s);
    SF_BLOCK_SPRINGS(single_damped, group4_damped, kick_nodes_damped);
    B->pre_bad = (uint32_t)bad;
    return nc;
}
/* Incoming damped springs four at a time, as sf__sim_incoming_avx2 with the dashpots of
 * group4_damped: the near ends' positions and velocities from their ghosts (this is
 * only called with ghosts), each lane adding -gd d to fd_j and -g d to f_j, in list
 * (= spring) order, bitwise as the scalar loop of block_springs. Scalar, these ~700
 * springs (N = 23,000, two threads) took 34 us of a 250 us block. */
__attribute__((target("avx2"))) uint32_t sf__sim_incoming_damped_avx2(sf_sim_t *s,
                                                                     sf__block *B,
                                                                     int predrift)
{
    const double *restrict x = s->x, *restrict c = s->c;
    const uint32_t *restrict in = s->in_sp, *restrict ig = s->in_g;
    const sf__sgroup *restrict sg = s->sg;
    const sf__spring *restrict sp = s->sp;
    double *f = s->f, *fd = s->fd;
    uint32_t p = B->in_lo;
    for (; p + 4 <= B->in_hi; p += 4) {
        const uint32_t q0 = in[p], q1 = in[p + 1], q2 = in[p + 2], q3 = in[p + 3];
        const uint32_t j0 = 4 * sp[q0].j, j1 = 4 * sp[q1].j, j2 = 4 * sp[q2].j, j3 = 4 * sp[q3].j;
        const uint32_t i0 = ig[p], i1 = ig[p + 1], i2 = ig[p + 2], i3 = ig[p + 3];
        const __m256d d0 = SF_DX(i0, j0), d1 = SF_DX(i1, j1), d2 = SF_DX(i2, j2), d3 = SF_DX(i3, j3);
        /* w = v_j - v_i: j is ours, i a ghost (its velocity at its slot's index in v) */
        __m256d dx, dy, dz, wx, wy, wz;
        transpose3(d0, d1, d2, d3, &dx, &dy, &dz);
        transpose3(SF_DIFF(s->v, i0, j0), SF_DIFF(s->v, i1, j1), SF_DIFF(s->v, i2, j2),
                   SF_DIFF(s->v, i3, j3), &wx, &wy, &wz);
#define SF_P(a) _mm256_set_pd(sg[q3 >> 2].a[q3 & 3], sg[q2 >> 2].a[q2 & 3], \
                              sg[q1 >> 2].a[q1 & 3], sg[q0 >> 2].a[q0 & 3])
        const __m256d kk = SF_P(k), l0 = SF_P(l0), lc = SF_P(lc);
#undef SF_P
        const __m256d cc = _mm256_set_pd(c[q3], c[q2], c[q1], c[q0]);
        const __m256d r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                         _mm256_mul_pd(dz, dz));
        const __m256d dvd = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(wx, dx), _mm256_mul_pd(wy, dy)),
                                          _mm256_mul_pd(wz, dz));
        const __m256d r = _mm256_sqrt_pd(r2);
        const __m256d gd = _mm256_div_pd(_mm256_mul_pd(cc, dvd), _mm256_mul_pd(r, r));
        const __m256d g = _mm256_add_pd(_mm256_div_pd(_mm256_mul_pd(kk, _mm256_sub_pd(r, l0)), r), gd);
        const int brk = _mm256_movemask_pd(_mm256_cmp_pd(r, lc, _CMP_GT_OQ));
        if (predrift && __builtin_expect(brk != 0, 0)) {
            const uint32_t j4[4] = {j0, j1, j2, j3};
            for (int k = 0; k < 4; k++)
                if (brk >> k & 1) {
                    s->defer[j4[k] / 4] = 1;
                    sf__sim_icand(s, B, p + (uint32_t)k);
                }
        }
#define SF_LANE(e) _mm256_permute4x64_pd(g, 0x55 * (e)), _mm256_permute4x64_pd(gd, 0x55 * (e))
        damped_pair(f, fd, j0, j0, 0, SF_LANE(0), d0, 2); /* f_j, fd_j only */
        damped_pair(f, fd, j1, j1, 0, SF_LANE(1), d1, 2);
        damped_pair(f, fd, j2, j2, 0, SF_LANE(2), d2, 2);
        damped_pair(f, fd, j3, j3, 0, SF_LANE(3), d3, 2);
#undef SF_LANE
    }
    return p;
}

#undef SF_DIFF
#undef SF_DX

#undef SF_BLOCK_SPRINGS

__attribute__((target("avx2"))) uint32_t sf__sim_rows_damped_avx2(sf_sim_t *s, sf__block *B,
                                                                 uint32_t *cand, double hkick,
                                                                 int predrift)
{
    /* with ghosts (last = 3) every far end is the block's own node or its ghost slot, and
     * a ghost's velocity is at its slot in v (s->vgh = v + 3 n) */
    if (s->ghosts) return rows_damped(s, B, cand, hkick, predrift, 3);
    return B->hi == s->n ? rows_damped(s, B, cand, hkick, predrift, 1)
                         : rows_damped(s, B, cand, hkick, predrift, 0);
}

#else /* not x86-64 with GCC/Clang, or SF_SCALAR_ONLY: the scalar loop only */

int sf__sim_have_avx2(void) { return 0; }

uint32_t sf__sim_rows_avx2(sf_sim_t *s, sf__block *B, uint32_t *cand, double hkick,
                           int predrift)
{
    (void)s; (void)B; (void)cand; (void)hkick; (void)predrift;
    return 0;
}

uint32_t sf__sim_rows_damped_avx2(sf_sim_t *s, sf__block *B, uint32_t *cand, double hkick,
                                  int predrift)
{
    (void)s; (void)B; (void)cand; (void)hkick; (void)predrift;
    return 0;
}

uint32_t sf__sim_incoming_avx2(sf_sim_t *s, sf__block *B, int predrift)
{
    (void)s; (void)predrift;
    return B->in_lo;
}

uint32_t sf__sim_incoming_damped_avx2(sf_sim_t *s, sf__block *B, int predrift)
{
    (void)s; (void)predrift;
    return B->in_lo;
}

#endif
