/*
 * The time step: velocity Verlet over the spring network, breaking, extra forces
 * (hinges, pressure, wall, viscous damping) and the energy ledger.
 *
 * Determinism whatever the thread count: the nodes are split into contiguous blocks
 * (Hilbert order, so blocks are compact patches); a thread owns one block and writes
 * only the forces of its own nodes. A spring (i, j), i < j, is computed in row i and its
 * reaction scattered to f_j when j is in the same block; a spring crossing from a lower
 * block is computed a second time by the owner of j ("incoming" springs, done first).
 * Either way every f_n receives its contributions in the order of the spring index
 * (i, j), from 0.0, so the sums are bitwise the same for any partition. Hinges
 * scatter into shared nodes, so they run on one thread in a fixed order; pressure does
 * too on one thread, and with more each node gathers its triangles' forces in triangle
 * order (team_forces: the same sums). Global sums (energies, the pressure work) are
 * computed serially in a fixed order.
 */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3")
#endif
#include <float.h>
#include <omp.h>
#include <stdlib.h>

#include "sf_sim_internal.h"

#define ALWAYS_INLINE static inline __attribute__((always_inline))

/* Signed dihedral angle of hinge (a, b; c, d) and its gradient with respect to the four
 * vertices (Bridson et al. 2003): theta = 0 when flat, its sign gives the fold direction. */
double sf__hinge_angle(const double *xa, const double *xb, const double *xc, const double *xd,
                       double *ga, double *gb, double *gc, double *gd)
{
    double e[3], ac[3], ad[3], bc[3], bd[3], n1[3], n2[3];
    for (int k = 0; k < 3; k++) {
        e[k] = xb[k] - xa[k];
        ac[k] = xc[k] - xa[k];
        ad[k] = xd[k] - xa[k];
        bc[k] = xc[k] - xb[k];
        bd[k] = xd[k] - xb[k];
    }
    /* n1 = e x ac (triangle a b c), n2 = (a - b) x (d - b) = -e x bd (triangle b a d) */
    n1[0] = e[1] * ac[2] - e[2] * ac[1];
    n1[1] = e[2] * ac[0] - e[0] * ac[2];
    n1[2] = e[0] * ac[1] - e[1] * ac[0];
    n2[0] = -(e[1] * bd[2] - e[2] * bd[1]);
    n2[1] = -(e[2] * bd[0] - e[0] * bd[2]);
    n2[2] = -(e[0] * bd[1] - e[1] * bd[0]);
    double le = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    double q1 = n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2];
    double q2 = n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2];
    if (!(le > 0) || !(q1 > 0) || !(q2 > 0)) {
        for (int k = 0; k < 3; k++) ga[k] = gb[k] = gc[k] = gd[k] = 0;
        return 0;
    }
    double cx[3] = {n1[1] * n2[2] - n1[2] * n2[1], n1[2] * n2[0] - n1[0] * n2[2],
                    n1[0] * n2[1] - n1[1] * n2[0]};
    double sn = (cx[0] * e[0] + cx[1] * e[1] + cx[2] * e[2]) / le;
    double cs = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
    double theta = -atan2(sn, cs);
    double ue[3] = {e[0] / le, e[1] / le, e[2] / le};
    double c1b = (bc[0] * ue[0] + bc[1] * ue[1] + bc[2] * ue[2]) / q1;
    double c1a = (ac[0] * ue[0] + ac[1] * ue[1] + ac[2] * ue[2]) / q1;
    double c2b = (bd[0] * ue[0] + bd[1] * ue[1] + bd[2] * ue[2]) / q2;
    double c2a = (ad[0] * ue[0] + ad[1] * ue[1] + ad[2] * ue[2]) / q2;
    for (int k = 0; k < 3; k++) {
        gc[k] = le * n1[k] / q1;
        gd[k] = le * n2[k] / q2;
        ga[k] = c1b * n1[k] + c2b * n2[k];
        gb[k] = -c1a * n1[k] - c2a * n2[k];
    }
    return theta;
}

/* Spring forces of one block; returns the number of break candidates it recorded. */
ALWAYS_INLINE uint32_t block_springs(sf_sim_t *s, sf__block *B, const int damped,
                                     const double hkick, const int predrift)
{
    uint8_t *restrict defer = s->defer;
    const double dt = s->dt, xl = s->x_limit;
    int bad = 0;
    const double *x = s->x;
    double *xn = s->xn; /* x itself with one thread or with ghosts */
    double *restrict f = s->f;
    double *restrict v = s->v;
    double *restrict fd = s->fd;
    const sf__spring *restrict sp = s->sp;
    const sf__sgroup *restrict sg = s->sg; /* SF_SK etc. without reloading s->sg */
    const uint32_t *restrict row = s->row;
    const double *restrict c = s->c;
    const uint32_t lo = B->lo, hi = B->hi;
    uint32_t *restrict cand = s->cand + row[lo];
    uint32_t nc = 0;
    B->n_icand = 0;
    /* f and fd of the block are zero here: the drift used them up (sf__sim_compute_forces
     * clears them when there was no drift; a pass clearing fd here took 2% of a damped
     * step at N = 23,000) */
    /* springs from lower blocks, in spring order: only the reaction on our node j (with
     * ghosts the AVX2 kernels do four at a time, reading the near ends' ghosts; p is
     * where they stopped) */
    uint32_t p = B->in_lo;
    if (s->ghosts)
        p = damped ? sf__sim_incoming_damped_avx2(s, B, predrift) : sf__sim_incoming_avx2(s, B, predrift);
    for (; p < B->in_hi; p++) {
        const uint32_t q = s->in_sp[p], i = SF_SI(s, q), j = sp[q].j;
        /* x_i: another block's node, which its owner may be drifting (in place, with
         * ghosts): its ghost copy */
        const double *xi = s->ghosts ? x + s->in_g[p] : x + 4 * (size_t)i;
        const double dx = x[4 * j] - xi[0], dy = x[4 * j + 1] - xi[1], dz = x[4 * j + 2] - xi[2];
        const double r = sqrt(dx * dx + dy * dy + dz * dz);
        double g = sg[q >> 2].k[q & 3] * (r - sg[q >> 2].l0[q & 3]) / r;
        /* a break candidate of the lower block's rows (the same operations give the
         * same r): our endpoint j must not drift ahead either */
        if (predrift && __builtin_expect(r > sg[q >> 2].lc[q & 3], 0)) {
            defer[j] = 1;
            sf__sim_icand(s, B, p);
        }
        if (damped) {
            /* v_i: another block's node, which its owner may be kicking: its ghost copy,
             * at its slot's index in v (s->vgh = v + 3 n), as its position in x */
            const double *vi = v + 3 * (size_t)(s->ghosts ? s->in_g[p] / 4 : i);
            const double dvd = (v[3 * j] - vi[0]) * dx + (v[3 * j + 1] - vi[1]) * dy +
                               (v[3 * j + 2] - vi[2]) * dz;
            const double gd = c[q] * dvd / (r * r);
            g += gd;
            fd[4 * j] -= gd * dx;
            fd[4 * j + 1] -= gd * dy;
            fd[4 * j + 2] -= gd * dz;
        }
        f[4 * j] -= g * dx;
        f[4 * j + 1] -= g * dy;
        f[4 * j + 2] -= g * dz;
    }
    if (s->simd)
        return damped ? sf__sim_rows_damped_avx2(s, B, cand, hkick, predrift)
                      : sf__sim_rows_avx2(s, B, cand, hkick, predrift);
    for (uint32_t i = lo; i < hi; i++) {
        const double xi = x[4 * i], yi = x[4 * i + 1], zi = x[4 * i + 2];
        double fx = f[4 * i], fy = f[4 * i + 1], fz = f[4 * i + 2];
        double vxi = 0, vyi = 0, vzi = 0, dfx = 0, dfy = 0, dfz = 0;
        if (damped) {
            vxi = v[3 * i]; vyi = v[3 * i + 1]; vzi = v[3 * i + 2];
            dfx = fd[4 * i]; dfy = fd[4 * i + 1]; dfz = fd[4 * i + 2];
        }
        const uint32_t qe = row[i + 1];
        for (uint32_t q = row[i]; q < qe; q++) {
            /* pointers from a 64-bit index: 32-bit 3 * j + 1 forces one address
             * computation per component (it may wrap), about 20% of the loop */
            const uint32_t j = sp[q].j;
            const double *xj = SF_X4(x, j), *vj = v + 3 * (size_t)j;
            double *fj = f + 4 * (size_t)j, *fdj = damped ? fd + 4 * (size_t)j : NULL;
            const double dx = xj[0] - xi, dy = xj[1] - yi, dz = xj[2] - zi;
            const double r = sqrt(dx * dx + dy * dy + dz * dz);
            double g = sg[q >> 2].k[q & 3] * (r - sg[q >> 2].l0[q & 3]) / r;
            if (damped) {
                const double dvd = (vj[0] - vxi) * dx + (vj[1] - vyi) * dy + (vj[2] - vzi) * dz;
                const double gd = c[q] * dvd / (r * r);
                g += gd;
                dfx += gd * dx;
                dfy += gd * dy;
                dfz += gd * dz;
                if (j < hi) {
                    fdj[0] -= gd * dx;
                    fdj[1] -= gd * dy;
                    fdj[2] -= gd * dz;
                }
            }
            fx += g * dx;
            fy += g * dy;
            fz += g * dz;
            if (j < hi) {
                fj[0] -= g * dx;
                fj[1] -= g * dy;
                fj[2] -= g * dz;
            }
            if (__builtin_expect(r > sg[q >> 2].lc[q & 3], 0)) {
                cand[nc++] = q;
                if (predrift) sf__sim_defer_pair(defer, i, j, hi);
            }
        }
        if (damped) { fd[4 * i] = dfx; fd[4 * i + 1] = dfy; fd[4 * i + 2] = dfz; }
        f[4 * i] = fx;
        f[4 * i + 1] = fy;
        f[4 * i + 2] = fz;
        /* fused with dashpots: here on one thread only (with threads it needs the ghosts,
         * which only the AVX2 kernels read: one_step) */
        if (hkick != 0.0 && damped) {
            const double a = hkick * s->inv_m[i];
            sf__sim_damped_kick_node(v + 3 * i, f + 4 * i, fd + 4 * i, a, hkick, s->dloss + i);
            if (predrift && !defer[i]) {
                sf__sim_damped_kick_node(v + 3 * i, f + 4 * i, fd + 4 * i, a, hkick, s->dloss + i);
                bad |= sf__sim_drift_only(SF_X4(xn, i), SF_X4(x, i), v + 3 * i, dt, xl);
                f[4 * i] = f[4 * i + 1] = f[4 * i + 2] = 0.0; /* used up */
                fd[4 * i] = fd[4 * i + 1] = fd[4 * i + 2] = 0.0;
            }
        } else if (hkick != 0.0) {
            const double a = hkick * s->inv_m[i];
            v[3 * i] += a * fx;
            v[3 * i + 1] += a * fy;
            v[3 * i + 2] += a * fz;
            if (predrift && !defer[i]) {
                bad |= sf__sim_drift_node(SF_X4(xn, i), SF_X4(x, i), v + 3 * i, fx, fy, fz, a, dt, xl);
                f[4 * i] = f[4 * i + 1] = f[4 * i + 2] = 0.0; /* used up */
            }
        }
    }
    B->pre_bad = (uint32_t)bad;
    return nc;
}

/* Per-node forces that only touch the node itself: viscous damping and the wall. */
static void block_node_forces(sf_sim_t *s, const sf__block *B)
{
    const double gam = s->opt.gamma, kw = s->kwall, zw = s->z_wall;
    for (uint32_t i = B->lo; i < B->hi; i++) {
        double *fi = s->f + 4 * i, *vi = s->v + 3 * i;
        if (gam > 0) {
            double gm = gam * s->m[i], *di = s->fd + 4 * i;
            for (int d = 0; d < 3; d++) {
                fi[d] -= gm * vi[d];
                di[d] -= gm * vi[d];
            }
        }
        if (kw > 0 && SF_X(s, i)[2] < zw) fi[2] += kw * s->m[i] * (zw - SF_X(s, i)[2]);
    }
}

static int pressure_on(const sf_sim_t *s, uint32_t t)
{
    if (s->opt.pressure_mode == SF_PRESSURE_PULSE) return s->t < s->opt.pulse_duration;
    if (s->opt.pressure_mode == SF_PRESSURE_INTACT) {
        const uint32_t *q = s->tri_sp + 3 * t;
        return s->sp_on[q[0]] & s->sp_on[q[1]] & s->sp_on[q[2]];
    }
    return 1;
}

static void area_vector(const double *a, const double *b, const double *c, double *n)
{
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = 0.5 * (u[1] * w[2] - u[2] * w[1]);
    n[1] = 0.5 * (u[2] * w[0] - u[0] * w[2]);
    n[2] = 0.5 * (u[0] * w[1] - u[1] * w[0]);
}

/* Triangle t's flags: whether it is loaded now (sets its on flag, returns it), and in
 * *ends, if it moved loaded at either end of the step (advanced), at how many of the
 * two it was loaded (its work's weight), else 0. */
ALWAYS_INLINE int tri_flags(sf_sim_t *s, uint32_t t, int advanced, int *ends)
{
    if (s->press_all_on) { /* and were: the flag stays 1 */
        *ends = advanced ? 2 : 0;
        return 1;
    }
    const int on = pressure_on(s, t), was_on = s->tri_on[t];
    s->tri_on[t] = (uint8_t)on;
    *ends = advanced && (on || was_on) ? on + was_on : 0;
    return on;
}

/* Triangle t's swept-volume sum sw (18 times the volume it swept moving linearly from
 * its place before the step's drift to x; x0, x1, x2 its vertices at x, n1 its area
 * vector there). The place before is x - dt v: the drift was x + dt v with the same v
 * (block_drift; the second half kick comes after the forces), so it is the place before
 * to rounding (no copy of the positions: 32 bytes a node and a pass less a step). */
ALWAYS_INLINE double swept_sum(const sf_sim_t *s, uint32_t t, const double *x0,
                               const double *x1, const double *x2, const double n1[3])
{
    const uint32_t *v = s->tri + 3 * t;
    const double *v0 = s->v + 3 * (size_t)v[0], *v1 = s->v + 3 * (size_t)v[1];
    const double *v2 = s->v + 3 * (size_t)v[2], dt = s->dt;
    double p0[3], p1[3], p2[3], n0[3], nh[3], mid[3][3], sw = 0;
    for (int d = 0; d < 3; d++) {
        p0[d] = x0[d] - dt * v0[d];
        p1[d] = x1[d] - dt * v1[d];
        p2[d] = x2[d] - dt * v2[d];
    }
    for (int d = 0; d < 3; d++) {
        mid[0][d] = 0.5 * (p0[d] + x0[d]);
        mid[1][d] = 0.5 * (p1[d] + x1[d]);
        mid[2][d] = 0.5 * (p2[d] + x2[d]);
    }
    area_vector(p0, p1, p2, n0);
    area_vector(mid[0], mid[1], mid[2], nh);
    for (int d = 0; d < 3; d++) {
        const double moved = (x0[d] - p0[d]) + (x1[d] - p1[d]) + (x2[d] - p2[d]);
        sw += moved * (n0[d] + 4.0 * nh[d] + n1[d]);
    }
    return sw; /* centroid move (/3) times the Simpson mean area (/6) */
}

/* The pressure of triangle t: sets its on flag, returns it; fv = P0 n / 3 (the force on
 * each vertex) where on, *w its term of the pressure work (0 where it was and is
 * unloaded: adds nothing, as the work's sum is never -0), *x a second term (below; else
 * 0). When the nodes moved (swept_sum), the work is exactly P0 * (volume swept by each
 * loaded triangle moving linearly): the area vector is quadratic along the path
 * (Simpson is exact) and the centroid moves straight (by the sum of the vertex moves /
 * 3), so on a closed surface the sum is exactly P0 * (V(t+dt) - V(t)). Divisions are few
 * on purpose: at about 5 cycles each they were most of a pressure step (21 per
 * triangle; now one where a swept volume is needed, none for the force: P0 / 3 times n,
 * not P0 n / 3, 3-4% of a pressure step). The AVX2 version (sf_sim_pressure_avx2.c,
 * tri_pressure4) does these operations in each lane.
 * So when the triangles are a closed surface (press_vol: pressure_work_mode), *w is
 * instead x_0 . n, three times the volume of the tetrahedron (origin, x_0, x_1, x_2),
 * whose sum over the surface is 3 V: the work is P0 (V(t+dt) - V(t)) from the chunks'
 * sums now and at the last evaluation (work_of), a dot product a triangle instead of two
 * more area vectors and the midpoints (the larger half of the pressure kernel). That is
 * the work when all triangles are loaded alike at both ends of the step; in mode intact
 * after the first breaks (press_mixed) the triangles unloaded now take theirs back: the
 * work is P0 (dV - sum of (1 - ends / 2) S) over them (S: the volume it swept, ends: at
 * how many of the step's ends it was loaded), so *x = -(2 - ends) sw / 12 of each (in
 * the units of x_0 . n: work_of's P0 / 3). While few are unloaded (pressure_work_mode)
 * that costs less than a swept volume for every loaded one. */
ALWAYS_INLINE int tri_pressure(sf_sim_t *s, uint32_t t, int advanced, double fv[3], double *w,
                               double *x)
{
    const double P = s->opt.p0;
    const uint32_t *v = s->tri + 3 * t;
    int ends;
    const int on = tri_flags(s, t, advanced, &ends);
    *w = *x = 0.0;
    if (!on && !ends && !s->press_vol) return 0; /* press_vol: the volume of all */
    const double *x0 = SF_X4(s->x, v[0]), *x1 = SF_X4(s->x, v[1]), *x2 = SF_X4(s->x, v[2]);
    double n1[3];
    area_vector(x0, x1, x2, n1);
    if (s->press_vol) {
        *w = (x0[0] * n1[0] + x0[1] * n1[1]) + x0[2] * n1[2]; /* 3 V_t: press_work */
        if (s->press_mixed && !on)
            *x = -((double)(2 - ends) * (swept_sum(s, t, x0, x1, x2, n1) / 12.0));
    } else if (ends) {
        *w = P * (swept_sum(s, t, x0, x1, x2, n1) / 18.0) * 0.5 * (double)ends;
    }
    if (on)
        for (int d = 0; d < 3; d++) fv[d] = s->p0_third * n1[d]; /* a third to each vertex */
    return on;
}

/* tri_pressure of the triangles t[0..3], the geometry four at a time (AVX2: only when
 * s->simd): w[e], x[e] of t[e], and the forces of the loaded ones added to f
 * (pressure_scatter) or, with f NULL, all four as rows of fv[0 .. 11] (pressure_tris, for
 * split_tri_force). */
static void tri_pressure4(sf_sim_t *s, const uint32_t t[4], int advanced, double *f,
                          double *fv, double w[4], double x[4])
{
    unsigned on = 0;
    int any = 0; /* loaded now or at an end */
    double ends[4];
    if (s->press_all_on) { /* tri_flags of four */
        const double k = advanced ? 2.0 : 0.0;
        for (int e = 0; e < 4; e++) ends[e] = k;
        sf__sim_pressure4_avx2(s, t, 0xf, ends, f, fv, w, x);
        return;
    }
    for (int e = 0; e < 4; e++) {
        int k;
        on |= (unsigned)tri_flags(s, t[e], advanced, &k) << e;
        ends[e] = (double)k;
        any |= k;
    }
    if (!on && !any && !s->press_vol) { /* no force, no work: tri_pressure's early out */
        for (int e = 0; e < 4; e++) w[e] = x[e] = 0.0;
        if (fv) memset(fv, 0, sizeof(double) * 12);
        return;
    }
    sf__sim_pressure4_avx2(s, t, on, ends, f, fv, w, x);
}

/* The force fv of triangle t on each of its vertices. */
static void add_tri_force(sf_sim_t *s, uint32_t t, const double fv[3])
{
    const uint32_t *v = s->tri + 3 * t;
    for (int d = 0; d < 3; d++) {
        s->f[4 * v[0] + d] += fv[d];
        s->f[4 * v[1] + d] += fv[d];
        s->f[4 * v[2] + d] += fv[d];
    }
}

/* Chunk c's sums of the work terms w and x into the step's sum: w as it is (swept
 * volumes), or its change since the last evaluation (press_vol: x_0 . n), which it
 * replaces; then x (press_mixed; else 0, which changes no sum: the work is never -0). */
static inline void add_chunk(sf_sim_t *s, double *work, uint32_t c, const double chunk[2])
{
    if (s->press_vol) {
        *work += chunk[0] - s->vol_c[c];
        s->vol_c[c] = chunk[0];
    } else {
        *work += chunk[0];
    }
    *work += chunk[1];
}

/* The step's pressure work from the chunks' sum (press_vol: 3 dV, weighted by the
 * step's ends as tri_pressure weighs each triangle's swept volume). */
static double work_of(const sf_sim_t *s, double work)
{
    return s->press_vol ? s->opt.p0 * (work / 3.0) * (0.5 * s->press_ends) : work;
}

/* Triangle t's work terms w, x into the step's sum as SF__WORK_CHUNK defines it: chunk
 * sums a chunk's terms (each kind apart), which go into *work at the chunk's end
 * (add_chunk). */
static inline void add_work(sf_sim_t *s, double *work, double chunk[2], uint32_t t, double w,
                            double x)
{
    chunk[0] += w;
    chunk[1] += x;
    if ((t + 1) % SF__WORK_CHUNK == 0 || t + 1 == s->nt) {
        add_chunk(s, work, t / SF__WORK_CHUNK, chunk);
        chunk[0] = chunk[1] = 0;
    }
}

/* Pressure forces and work on one thread: triangle by triangle, each adding its force to
 * its vertices (f_n gets its triangles' forces in triangle order). */
static void pressure_scatter(sf_sim_t *s, int advanced)
{
    double work = 0, chunk[2] = {0, 0}, w, x, fv[3] = {0};
    uint32_t t = 0;
    if (s->press_none) return;
    if (s->simd)
        for (; t + 4 <= s->nt; t += 4) {
            const uint32_t ids[4] = {t, t + 1, t + 2, t + 3};
            double w4[4], x4[4];
            tri_pressure4(s, ids, advanced, s->f, NULL, w4, x4);
            for (uint32_t e = 0; e < 4; e++) add_work(s, &work, chunk, t + e, w4[e], x4[e]);
        }
    for (; t < s->nt; t++) {
        const int on = tri_pressure(s, t, advanced, fv, &w, &x);
        add_work(s, &work, chunk, t, w, x);
        if (on) add_tri_force(s, t, fv);
    }
    s->w_press += work_of(s, work);
}

/* The same shared by threads (sf_sim_pbound.c): pressure_tris computes each block's
 * triangles with its springs (step_part; with hinges after them, team_forces), adding
 * their forces to f of its interior nodes and storing those of the boundary triangles;
 * then each block adds these to its boundary nodes in triangle order before its kick
 * (pressure_boundary) and thread 0 sums the work (pressure_work_sum). Every f_n gets the
 * sums of pressure_scatter. */

/* Where block B's work terms go before its first chunk start: whead (the sum of that
 * chunk goes on from the block before it). */
static uint32_t work_head_end(const sf__block *B)
{
    const uint32_t first = (B->t_lo + SF__WORK_CHUNK - 1) / SF__WORK_CHUNK * SF__WORK_CHUNK;
    return first < B->t_hi ? first : B->t_hi;
}

/* Block B's work terms w, x of triangle t into the chunk sums as add_work groups them:
 * the terms before its first chunk start into head, the others summed by chunk into
 * tri_wc (a chunk that goes on into the next block left with the sums so far). */
static inline void add_block_work(sf_sim_t *s, const sf__block *B, uint32_t head_end,
                                  double *head, double chunk[2], uint32_t t, double w, double x)
{
    if (t < head_end) {
        head[2 * (t - B->t_lo)] = w;
        head[2 * (t - B->t_lo) + 1] = x;
        return;
    }
    chunk[0] += w;
    chunk[1] += x;
    if ((t + 1) % SF__WORK_CHUNK == 0 || t + 1 == B->t_hi) {
        s->tri_wc[2 * (t / SF__WORK_CHUNK)] = chunk[0];
        s->tri_wc[2 * (t / SF__WORK_CHUNK) + 1] = chunk[1];
        chunk[0] = chunk[1] = 0;
    }
}

/* Triangle t's force fv, if it is loaded, on its vertices but the boundary nodes; and
 * into its slot if it is a boundary triangle (the block's next one, *p, below p_hi). */
static void split_tri_force(sf_sim_t *s, uint32_t t, const double fv[3], uint32_t *p,
                            uint32_t p_hi)
{
    sf__pbound *pb = &s->pb;
    unsigned mask = 0;
    if (*p < p_hi && pb->tri[*p] == t) {
        mask = pb->mask[*p];
        memcpy(pb->fv + 3 * (size_t)*p, fv, sizeof(double) * 3);
        (*p)++;
    }
    if (!s->tri_on[t]) return;
    const uint32_t *v = s->tri + 3 * (size_t)t;
    for (int e = 0; e < 3; e++)
        if (!(mask >> e & 1))
            for (int d = 0; d < 3; d++) s->f[4 * (size_t)v[e] + d] += fv[d];
}

static void pressure_tris(sf_sim_t *s, const sf__block *B)
{
    if (s->press_none) return;
    const uint32_t head_end = work_head_end(B);
    double *head = s->whead + (size_t)(B - s->blk) * 2 * SF__WORK_CHUNK;
    double chunk[2] = {0, 0}, w, x, fv[12], w4[4], x4[4];
    uint32_t t = B->t_lo, p = B->bt_lo;
    if (s->simd)
        for (; t + 4 <= B->t_hi; t += 4) {
            const uint32_t ids[4] = {t, t + 1, t + 2, t + 3};
            if (p < B->bt_hi && s->pb.tri[p] < t + 4) { /* a boundary triangle among them */
                tri_pressure4(s, ids, 1, NULL, fv, w4, x4);
                for (uint32_t e = 0; e < 4; e++)
                    split_tri_force(s, t + e, fv + 3 * e, &p, B->bt_hi);
            } else {
                tri_pressure4(s, ids, 1, s->f, NULL, w4, x4);
            }
            for (uint32_t e = 0; e < 4; e++)
                add_block_work(s, B, head_end, head, chunk, t + e, w4[e], x4[e]);
        }
    for (; t < B->t_hi; t++) {
        tri_pressure(s, t, 1, fv, &w, &x);
        split_tri_force(s, t, fv, &p, B->bt_hi);
        add_block_work(s, B, head_end, head, chunk, t, w, x);
    }
}

/* After every block's pressure_tris (the barrier after them), by block B's thread before
 * its kick: B's boundary nodes' triangle forces in triangle order (their sums in
 * registers: through f_i in memory each add waited for the store of the one before).
 * Only B's nodes are written, and the slots were all written before the barrier. */
static void pressure_boundary(sf_sim_t *s, const sf__block *B)
{
    const sf__pbound *pb = &s->pb;
    const uint32_t k_hi = sf__lower_bound_u32(pb->node, pb->nbn, B->hi);
    for (uint32_t k = sf__lower_bound_u32(pb->node, pb->nbn, B->lo); k < k_hi; k++) {
        double *fi = s->f + 4 * (size_t)pb->node[k], fx = fi[0], fy = fi[1], fz = fi[2];
        for (uint32_t r = pb->row[k]; r < pb->row[k + 1]; r++) {
            const uint32_t p = pb->slot[r];
            if (!s->tri_on[pb->tri[p]]) continue;
            fx += pb->fv[3 * (size_t)p];
            fy += pb->fv[3 * (size_t)p + 1];
            fz += pb->fv[3 * (size_t)p + 2];
        }
        fi[0] = fx;
        fi[1] = fy;
        fi[2] = fz;
    }
}

/* After every block's pressure_tris (thread 0): the chunks' terms left in the blocks'
 * heads, the work. */
static void pressure_work_sum(sf_sim_t *s)
{
    for (int b = 1; b < s->nblocks; b++) { /* in block order: the terms in triangle order */
        const sf__block *B = s->blk + b;
        const double *head = s->whead + (size_t)b * 2 * SF__WORK_CHUNK;
        for (uint32_t t = B->t_lo; t < work_head_end(B); t++) {
            s->tri_wc[2 * (t / SF__WORK_CHUNK)] += head[2 * (t - B->t_lo)];
            s->tri_wc[2 * (t / SF__WORK_CHUNK) + 1] += head[2 * (t - B->t_lo) + 1];
        }
    }
    double work = 0; /* add_work's sum */
    for (uint32_t c = 0; c < SF__WORK_CHUNKS(s->nt); c++)
        add_chunk(s, &work, c, s->tri_wc + 2 * (size_t)c);
    s->w_press += work_of(s, work);
}

static double spring_strain(const sf_sim_t *s, uint32_t q, double *r_out)
{
    const double *xi = SF_X(s, SF_SI(s, q)), *xj = SF_X(s, s->sp[q].j);
    double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
    double r = sqrt(dx * dx + dy * dy + dz * dz);
    if (r_out) *r_out = r;
    return (r - SF_SL0(s, q)) / SF_SL0(s, q);
}

static double hinge_theta(const sf_sim_t *s, uint32_t h)
{
    const uint32_t *hv = s->hv + 4 * h;
    double g[4][3];
    return sf__hinge_angle(SF_X(s, hv[0]), SF_X(s, hv[1]), SF_X(s, hv[2]), SF_X(s, hv[3]),
                           g[0], g[1], g[2], g[3]);
}

/* Hinge forces (serial, hinge order) and combined-criterion candidates. */
static void hinge_forces(sf_sim_t *s)
{
    s->n_hcand = 0;
    for (uint32_t h = 0; h < s->nh; h++) {
        if (!s->h_on[h]) continue;
        const uint32_t *hv = s->hv + 4 * h;
        double g[4][3];
        double th = sf__hinge_angle(SF_X(s, hv[0]), SF_X(s, hv[1]), SF_X(s, hv[2]),
                                    SF_X(s, hv[3]), g[0], g[1], g[2], g[3]);
        double dth = th - s->hth0[h], a = -s->hk[h] * dth;
        for (int k = 0; k < 4; k++)
            for (int d = 0; d < 3; d++) s->f[4 * hv[k] + d] += a * g[k][d];
        if (s->opt.theta_c > 0) {
            uint32_t q = s->hs[h];
            double eps = spring_strain(s, q, NULL), ep = eps > 0 ? eps : 0;
            const double eq = sf__sim_eps(s, q);
            double crit = (ep / eq) * (ep / eq) + fabs(dth) / s->opt.theta_c;
            if (crit >= 1.0) s->hcand[s->n_hcand++] = q;
        }
    }
}

static double criterion(const sf_sim_t *s, uint32_t q)
{
    double eps = spring_strain(s, q, NULL), ep = eps > 0 ? eps : 0;
    double c = ep / sf__sim_eps(s, q);
    if (s->opt.theta_c > 0 && s->hinge_of && s->hinge_of[q] != UINT32_MAX &&
        s->h_on[s->hinge_of[q]]) {
        uint32_t h = s->hinge_of[q];
        double cc = c * c + fabs(hinge_theta(s, h) - s->hth0[h]) / s->opt.theta_c;
        if (cc > c) c = cc;
    }
    return c;
}

static int push_u32(uint32_t **a, size_t *n, size_t *cap, uint32_t v)
{
    if (*n == *cap) {
        size_t c = *cap ? 2 * *cap : 256;
        uint32_t *p = realloc(*a, sizeof *p * c);
        if (!p) return -1;
        *a = p;
        *cap = c;
    }
    (*a)[(*n)++] = v;
    return 0;
}

static void break_spring(sf_sim_t *s, uint32_t q)
{
    sf__spring *p = s->sp + q;
    if (SF_SK(s, q) == 0 && s->broken[p->ext]) return;
    double r, eps = spring_strain(s, q, &r);
    sf__sim_book_break(s, q, eps, 0.5 * SF_SK(s, q) * (r - SF_SL0(s, q)) * (r - SF_SL0(s, q)));
    if (push_u32(&s->fresh_sp, &s->n_fresh_sp, &s->cap_fresh_sp, q)) s->oom = 1;
    /* A hinge goes with any of its five springs: once a wing is cut its triangle can
     * collapse, and the hinge force (~1/height) would make the integration unstable. */
    if (!s->sp_tri) return;
    for (int w = 0; w < 2; w++) {
        uint32_t t = s->sp_tri[2 * q + w];
        if (t == UINT32_MAX) continue;
        for (int e = 0; e < 3; e++) {
            uint32_t h = s->hinge_of[s->tri_sp[3 * t + e]];
            if (h == UINT32_MAX || !s->h_on[h]) continue;
            double d = hinge_theta(s, h) - s->hth0[h];
            s->e_broken += 0.5 * s->hk[h] * d * d;
            s->h_on[h] = 0;
            if (push_u32(&s->fresh_h, &s->n_fresh_h, &s->cap_fresh_h, h)) s->oom = 1;
        }
    }
}

/* Take the forces of the springs and hinges removed at the last evaluation out of f.
 * They acted in the half kick that completed that step (consistent with their elastic
 * energy being booked as "broken" at that moment) but must not act in the next. */
void sf__sim_unload_fresh(sf_sim_t *s)
{
    for (size_t k = 0; k < s->n_fresh_sp; k++) {
        uint32_t q = s->fresh_sp[k], i = SF_SI(s, q), j = s->sp[q].j;
        double d[3], r;
        /* the elastic part only: the dashpot part stays in fd and f for one more half
         * kick, and its work is booked there like any damping */
        const double g = sf__sim_unload_factor(s, q, SF_X(s, i), SF_X(s, j), d, &r);
        for (int e = 0; e < 3; e++) {
            s->f[4 * i + e] -= g * d[e];
            s->f[4 * j + e] += g * d[e];
        }
    }
    for (size_t k = 0; k < s->n_fresh_h; k++) {
        uint32_t h = s->fresh_h[k];
        const uint32_t *hv = s->hv + 4 * h;
        double g[4][3];
        double th = sf__hinge_angle(SF_X(s, hv[0]), SF_X(s, hv[1]), SF_X(s, hv[2]),
                                    SF_X(s, hv[3]), g[0], g[1], g[2], g[3]);
        double a = -s->hk[h] * (th - s->hth0[h]);
        for (int v = 0; v < 4; v++)
            for (int e = 0; e < 3; e++) s->f[4 * hv[v] + e] -= a * g[v][e];
    }
    s->n_fresh_sp = s->n_fresh_h = 0;
}

/* What the breaks, the unloading and the deferred drifts of the candidates read and
 * write (sf__sim_unload_fresh, finish_predrift), all misses at once: with threads most
 * of it is in the other cores' caches, and one thread does these in turn while the
 * others wait (N = 23,000, two threads, at the fragmentation's peak: 7.3-8.5 -> 6.2-7.0 us
 * a step). */
static void prefetch_candidates(const sf_sim_t *s)
{
    for (int b = 0; b < s->nblocks; b++) {
        const uint32_t *cd = s->cand + s->row[s->blk[b].lo];
        for (uint32_t k = 0; k < s->blk[b].n_cand; k++) {
            const uint32_t q = cd[k], i = SF_SI(s, q), j = s->sp[q].j;
            __builtin_prefetch(SF_X(s, i), 1, 3);
            __builtin_prefetch(SF_X(s, j), 1, 3);
            __builtin_prefetch(s->f + 4 * (size_t)i, 1, 3);
            __builtin_prefetch(s->f + 4 * (size_t)j, 1, 3);
            __builtin_prefetch(s->v + 3 * (size_t)i, 1, 3);
            __builtin_prefetch(s->v + 3 * (size_t)j, 1, 3);
            __builtin_prefetch(s->broken + s->sp[q].ext, 1, 3);
            __builtin_prefetch(s->k0 + q, 0, 3);
        }
    }
}

/* Break the candidates of this force evaluation: kernel candidates in block (= spring)
 * order, then hinge candidates in hinge order; or only the most strained one. */
static void apply_breaks(sf_sim_t *s)
{
    if (s->nblocks > 1) prefetch_candidates(s);
    if (s->opt.break_rule == SF_BREAK_MOST_STRAINED) {
        uint32_t best = UINT32_MAX;
        double bc = -1;
        for (int b = 0; b < s->nblocks; b++) {
            const uint32_t *cd = s->cand + s->row[s->blk[b].lo];
            for (uint32_t k = 0; k < s->blk[b].n_cand; k++) {
                double c = criterion(s, cd[k]);
                if (c > bc) { bc = c; best = cd[k]; }
            }
        }
        for (uint32_t k = 0; k < s->n_hcand; k++) {
            double c = criterion(s, s->hcand[k]);
            if (c > bc) { bc = c; best = s->hcand[k]; }
        }
        if (best != UINT32_MAX) break_spring(s, best);
        return;
    }
    for (int b = 0; b < s->nblocks; b++) {
        const uint32_t *cd = s->cand + s->row[s->blk[b].lo];
        for (uint32_t k = 0; k < s->blk[b].n_cand; k++) break_spring(s, cd[k]);
    }
    for (uint32_t k = 0; k < s->n_hcand; k++) break_spring(s, s->hcand[k]);
}

void sf__sim_volume_sums(sf_sim_t *s)
{
    if (!s->vol_c) return;
    double chunk = 0, n[3];
    for (uint32_t t = 0; t < s->nt; t++) {
        const uint32_t *v = s->tri + 3 * (size_t)t;
        const double *x0 = SF_X(s, v[0]);
        area_vector(x0, SF_X(s, v[1]), SF_X(s, v[2]), n);
        chunk += (x0[0] * n[0] + x0[1] * n[1]) + x0[2] * n[2]; /* tri_pressure's term */
        if ((t + 1) % SF__WORK_CHUNK == 0 || t + 1 == s->nt) {
            s->vol_c[t / SF__WORK_CHUNK] = chunk;
            chunk = 0;
        }
    }
}

/* Whether this force evaluation's pressure work comes from the enclosed volume
 * (tri_pressure), set before it: the triangles a closed surface (vol_c), all loaded
 * alike at both ends of the step (all: always; pulse: all on or off together) or, in
 * mode intact, as long as at most half of them can be unloaded (two per broken spring;
 * press_mixed: each unloaded one costs a swept volume, each loaded one saves one), and
 * loaded at one of them at least or, with no step to book, now (the last evaluation's
 * sums are then those before the step: an evaluation not of this kind happens only once
 * the loads differ or stop for good, as springs do not heal).
 * Measured (23,000 nodes, P0 = 0.05 and 0.1, intact, one thread, in one process taking
 * turns): from the first break on 8-24% faster than the swept volumes up to this bound
 * (the AVX2 triangles compute four at a time, so a group costs a swept volume if any
 * of its four needs one, either way), and 2-6% still at 20,000 broken springs of
 * 69,000; the bound keeps the scalar loop (no AVX2) from paying more. */
static void pressure_work_mode(sf_sim_t *s, int advanced)
{
    const int mode = s->opt.pressure_mode, pulse = mode == SF_PRESSURE_PULSE;
    const int on = !pulse || s->t < s->opt.pulse_duration, was_on = !pulse || s->tri_on[0];
    const int intact = mode == SF_PRESSURE_INTACT;
    s->press_vol = s->vol_c && (!intact || 4 * (uint64_t)s->n_broken <= s->nt) &&
                   (on || (was_on && advanced));
    s->press_mixed = s->press_vol && intact && advanced;
    /* every triangle loaded now and at the last evaluation, so every tri_on is 1: mode
     * all, intact with no spring broken, a pulse that was and is on (tri_flags then
     * needs no test: the model-default pressure run at N = 23,000 11% faster on one
     * thread, 10% on two, in one process taking turns) */
    s->press_all_on = mode == SF_PRESSURE_ALL || (intact && s->n_broken == 0) ||
                      (pulse && on && was_on);
    /* a pulse that has ended (every tri_on is 0): no force, no work, nothing to compute,
     * and the step may fuse its kick (one_step) */
    s->press_none = pulse && !on && !was_on;
    s->press_ends = advanced ? on + was_on : 0;
}

static void serial_forces(sf_sim_t *s, int advanced)
{
    s->n_hcand = 0;
    if (s->nh) hinge_forces(s);
    if (s->opt.p0 > 0) pressure_scatter(s, advanced);
    apply_breaks(s);
}

static void team_sync(sf_sim_t *s);

/* Whether the threads of this parallel region share the pressure passes (team_forces;
 * the triangles of each block come with its springs, step_part). */
static int pressure_threaded(const sf_sim_t *s)
{
    return s->opt.p0 > 0 && omp_get_num_threads() > 1 && s->tri_wc;
}

/* serial_forces inside a parallel region (every thread t of the team calls it): with
 * more than one thread and pressure, hinges on one thread (their forces come first in
 * every f_n, as in serial_forces) and then the blocks' triangles (without hinges they
 * came with each block's springs), the work and the breaks on one thread. Returns 1 if
 * the boundary nodes' pressure is still to come, each block's before its kick
 * (pressure_boundary): then no barrier ends this, as the breaks change no force of this
 * step (sf__sim_unload_fresh takes them out after it) and the kicks read none of what
 * they write (in one process taking turns, both orders, N = 23,000, two threads: the
 * model-default pressure run 2-3% faster, fragmenting too). */
static int team_forces(sf_sim_t *s, int t)
{
    const int T = omp_get_num_threads(); /* the team's size, also in the step team */
    if (!pressure_threaded(s)) {
        if (t == 0) serial_forces(s, 1);
        team_sync(s);
        return 0;
    }
    if (t == 0) s->n_hcand = 0;
    if (s->nh) {
        if (t == 0) hinge_forces(s);
        team_sync(s);
        for (int b = t; b < s->nblocks; b += T) pressure_tris(s, s->blk + b);
        team_sync(s);
    }
    if (t == 0) {
        if (!s->press_none) pressure_work_sum(s);
        apply_breaks(s);
    }
    return !s->press_none;
}

/* predrift (with hkick only): also drift the nodes for the next step, see one_step. */
static void block_forces(sf_sim_t *s, int b, double hkick, int predrift)
{
    sf__block *B = s->blk + b;
    /* the other blocks' nodes it reads (in place, or their ghosts: two a cache line),
     * all their cache misses at once: the first are needed right away (incoming
     * springs), the others at the block's end */
    for (uint32_t p = B->rem_lo; p < B->rem_hi; p++) __builtin_prefetch(SF_X(s, s->rem[p]), 0, 3);
    /* what the last step's drifts ahead staged; else the ghost slots were written by
     * the other cores (block_drift, export_all): their misses at once */
    if (!(s->ghosts && sf__sim_ghost_fetch(s, B)))
        for (uint32_t g = B->g_lo; g < B->g_hi; g += 2) __builtin_prefetch(SF_X(s, s->n + g), 0, 3);
    if (s->c && hkick != 0.0 && predrift) B->n_cand = block_springs(s, B, 1, hkick, 1);
    else if (s->c && hkick != 0.0) B->n_cand = block_springs(s, B, 1, hkick, 0);
    else if (s->c) B->n_cand = block_springs(s, B, 1, 0.0, 0);
    else if (hkick != 0.0 && predrift) B->n_cand = block_springs(s, B, 0, hkick, 1);
    else if (hkick != 0.0) B->n_cand = block_springs(s, B, 0, hkick, 0);
    else B->n_cand = block_springs(s, B, 0, 0.0, 0);
    if (s->opt.gamma > 0 || s->kwall > 0) block_node_forces(s, B);
    /* the drift ahead is done (but for deferred nodes: finish_predrift): the copies of
     * this block's boundary nodes for the others' next step */
    if (s->ghosts && hkick != 0.0 && predrift) sf__sim_ghost_export(s, B, 1);
}

/* The phases of a step whose blocks the threads share out (take_block). */
enum { PHASE_DRIFT, PHASE_FORCES, PHASE_KICK };

static void reset_claims(sf_sim_t *s)
{
    for (int i = 0; i < 3 * s->nthreads; i++)
        atomic_store_explicit(&s->claim[i], 0, memory_order_relaxed);
}

/* The next block of a phase for thread t: its own share of the blocks first, then what
 * is left of the others' (*k: the share it is at, 0 to start). -1 when none is left.
 * Which thread does a block changes no result; the barrier after a phase orders it. */
static int take_block(sf_sim_t *s, int phase, int t, int *k)
{
    const int T = s->nthreads, NB = s->nblocks;
    /* a full team with one block per thread (the usual case): thread t does block t and
     * touches no shared counter (a write to a line another core holds costs about a
     * microsecond on the VM this was tuned on, where a barrier costs 1.6 us) */
    if (NB == T && omp_get_num_threads() == T) return (*k)++ == 0 ? t : -1;
    for (; *k < T; (*k)++) {
        const int q = (t + *k) % T, lo = q * NB / T, hi = (q + 1) * NB / T;
        const unsigned i = atomic_fetch_add_explicit(&s->claim[phase * T + q], 1,
                                                     memory_order_relaxed);
        if (i < (unsigned)(hi - lo)) return lo + (int)i;
    }
    return -1;
}

void sf__sim_compute_forces(sf_sim_t *s, int advanced)
{
    if (s->opt.p0 > 0) pressure_work_mode(s, advanced);
    memset(s->f, 0, sizeof *s->f * 4 * (size_t)s->n); /* no drift used them up */
    if (s->fd) memset(s->fd, 0, sizeof *s->fd * 4 * (size_t)s->n);
    if (s->ghosts) sf__sim_ghost_export_all(s); /* x, v may be new (set, load) */
    reset_claims(s);
#pragma omp parallel num_threads(s->nthreads) if (s->nthreads > 1)
    {
        int k = 0, b;
        while ((b = take_block(s, PHASE_FORCES, omp_get_thread_num(), &k)) >= 0)
            block_forces(s, b, 0.0, 0);
    }
    serial_forces(s, advanced);
}

/* Half kick that books the damping forces' work exactly: a kick changes the kinetic
 * energy by h F . (v_before + v_after) / 2, so that term of F_damping is the loss. */
static void damped_kick(sf_sim_t *s, const sf__block *B)
{
    const double h = 0.5 * s->dt;
    for (uint32_t i = B->lo; i < B->hi; i++)
        sf__sim_damped_kick_node(s->v + 3 * i, s->f + 4 * i, s->fd + 4 * i, h * s->inv_m[i], h,
                                 s->dloss + i);
}

/* Half kick and drift of one block, with the divergence check (sf__sim_drift_node). */
static void block_drift(sf_sim_t *s, int b)
{
    sf__block *B = s->blk + b;
    const double dt = s->dt, h = 0.5 * dt, xl = s->x_limit;
    double *restrict x = s->x, *restrict v = s->v, *restrict f = s->f;
    const double *restrict im = s->inv_m;
    int bad = 0;
    if (s->fd) {
        /* the kick (which also books the damping work) is done: drift only */
        damped_kick(s, B);
        double *restrict fd = s->fd;
        for (uint32_t i = B->lo; i < B->hi; i++) {
            bad |= sf__sim_drift_only(SF_X4(x, i), SF_X4(x, i), v + 3 * i, dt, xl);
            f[4 * i] = f[4 * i + 1] = f[4 * i + 2] = 0.0;
            fd[4 * i] = fd[4 * i + 1] = fd[4 * i + 2] = 0.0;
        }
    } else {
        for (uint32_t i = B->lo; i < B->hi; i++) {
            bad |= sf__sim_drift_node(SF_X4(x, i), SF_X4(x, i), v + 3 * i, f[4 * i], f[4 * i + 1], f[4 * i + 2],
                                      h * im[i], dt, xl);
            f[4 * i] = f[4 * i + 1] = f[4 * i + 2] = 0.0;
        }
    }
    B->diverged = (uint32_t)bad;
    if (s->ghosts) sf__sim_ghost_export(s, B, 0); /* for the force loops after the barrier */
}

/* The first half kick and drift of a node the force loop did not drift ahead (a break
 * candidate's endpoint), with the forces as the breaks left them, into xn; nonzero if it
 * diverged. Each flagged node once: the flag is cleared. */
int sf__sim_drift_deferred(sf_sim_t *s, uint32_t i)
{
    if (!s->defer[i]) return 0;
    s->defer[i] = 0;
    const double dt = s->dt, h = 0.5 * dt, a = h * s->inv_m[i];
    double *fi = s->f + 4 * (size_t)i, *vi = s->v + 3 * (size_t)i;
    int bad;
    if (s->fd) {
        sf__sim_damped_kick_node(vi, fi, s->fd + 4 * (size_t)i, a, h, s->dloss + i);
        bad = sf__sim_drift_only(SF_X4(s->xn, i), SF_X(s, i), vi, dt, s->x_limit);
    } else {
        bad = sf__sim_drift_node(SF_X4(s->xn, i), SF_X(s, i), vi, fi[0], fi[1], fi[2], a, dt,
                                 s->x_limit);
    }
    fi[0] = fi[1] = fi[2] = 0.0;
    if (s->fd) memset(s->fd + 4 * (size_t)i, 0, sizeof *s->fd * 3);
    if (s->ghosts) sf__sim_ghost_export_node(s, i, 1);
    return bad;
}

/* After a force loop that drifted ahead (one_step, predrift) and the breaks: the
 * deferred nodes (endpoints of the candidates, in any order: each node's drift is its
 * own) drift too, unless the blocks' threads did (own_breaks), then xn becomes x. A
 * divergence in these drifts belongs to the next step, which reports it. */
static void finish_predrift(sf_sim_t *s, int own_breaks)
{
    int bad = 0;
    for (int b = 0; b < s->nblocks; b++) {
        sf__block *B = s->blk + b;
        const uint32_t *cd = s->cand + s->row[B->lo];
        bad |= (int)B->pre_bad;
        B->pre_bad = 0;
        for (uint32_t k = 0; k < B->n_cand && !own_breaks; k++)
            bad |= sf__sim_drift_deferred(s, SF_SI(s, cd[k])) |
                   sf__sim_drift_deferred(s, s->sp[cd[k]].j);
    }
    s->predrift_bad = bad;
    if (s->ghosts) { /* in place, but for the ghosts: the next step fetches them */
        s->gstaged = s->spar;
        s->spar ^= 1;
        s->ghosts_staged = 1;
    } else if (s->xn != s->x) {
        double *t = s->x;
        s->x = s->xn;
        s->xn = t;
    }
}

static int any_diverged(const sf_sim_t *s)
{
    for (int b = 0; b < s->nblocks; b++)
        if (s->blk[b].diverged) return 1;
    return 0;
}

/* The message of a diverged step: the first coordinate (in node order) that ran away. */
static int diverged_error(sf_sim_t *s)
{
    s->diverged = 1;
    const char *hint = s->opt.p0 > 0 && s->opt.pressure_mode == SF_PRESSURE_ALL
                           ? "; with pressure_mode ALL the pressure on the triangles between "
                             "separated fragments grows with their area (try INTACT)"
                           : "";
    for (uint32_t i = 0; i < 3 * s->n; i++) {
        const double xi = SF_X(s, i / 3)[i % 3];
        const int bad_x = !(fabs(xi) <= s->x_limit), bad_v = !sf__finite(s->v[i]);
        if (!bad_x && !bad_v) continue;
        return sf__fail(s->errmsg, SF_EUNSTABLE,
                        "sf_sim: diverged at t=%g (step %llu): node %u %s[%u]=%g, need "
                        "finite and |x| <= %g%s",
                        s->t, (unsigned long long)s->steps, i / 3, bad_x ? "position" : "velocity",
                        i % 3, bad_x ? xi : s->v[i], s->x_limit, hint);
    }
    return sf__fail(s->errmsg, SF_EUNSTABLE, "sf_sim: diverged at t=%g (step %llu)", s->t,
                    (unsigned long long)s->steps);
}

static void block_kick(sf_sim_t *s, int b)
{
    const sf__block *B = s->blk + b;
    const double h = 0.5 * s->dt;
    if (s->fd) { damped_kick(s, B); return; }
    for (uint32_t i = B->lo; i < B->hi; i++) {
        const double a = h * s->inv_m[i];
        for (int d = 0; d < 3; d++) s->v[3 * i + d] += a * s->f[4 * i + d];
    }
}

/* The kick that completes the step and, as the next step is certain (one_step: ahead),
 * that step's first half kick and drift of each node of block b: one pass over the nodes
 * instead of two, and with threads no barrier after the drift. For a step whose kick
 * waits until all forces are done (pressure, the wall, viscous damping, dashpots with
 * threads but no ghosts; not with hinges, whose breaks change the forces of nodes that
 * are no candidate's). The candidates' endpoints (of every block: all are known after
 * the force loops) wait as in the force loop's drift ahead: a break changes their
 * force; they drift in finish_predrift. Nothing the other threads do meanwhile reads
 * this block's positions but theirs (apply_breaks: the strains of the candidates), and
 * the drift writes xn (x itself, but the other buffer with threads and no ghosts). The
 * same operations as block_kick and block_drift, so the same bits. Measured (N = 23,000,
 * P0 = 0.003, in one process taking turns): 1-2% faster, 1 and 2 threads, damped or
 * not; fragmenting (P0 = 0.05) 1-2%. */
static void block_kick_ahead(sf_sim_t *s, int b)
{
    sf__block *B = s->blk + b;
    const uint32_t lo = B->lo, hi = B->hi;
    for (int c = 0; c < s->nblocks; c++) {
        const uint32_t *cd = s->cand + s->row[s->blk[c].lo];
        for (uint32_t k = 0; k < s->blk[c].n_cand; k++) {
            const uint32_t i = SF_SI(s, cd[k]), j = s->sp[cd[k]].j;
            if (i >= lo && i < hi) s->defer[i] = 1;
            if (j >= lo && j < hi) s->defer[j] = 1;
        }
    }
    const double dt = s->dt, h = 0.5 * dt, xl = s->x_limit;
    double *x = s->x, *xn = s->xn, *restrict v = s->v, *restrict f = s->f;
    double *restrict fd = s->fd, *restrict dloss = s->dloss;
    const double *restrict im = s->inv_m;
    const uint8_t *restrict defer = s->defer;
    int bad = 0;
    /* v in registers between the kicks (vi): stored and reloaded at once, its three
     * stores fed a wider load that had to wait for them (2 threads, undamped: 30%
     * slower than the separate passes) */
    for (uint32_t i = lo; i < hi; i++) {
        const double a = h * im[i];
        double vi[3] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]}, *fi = f + 4 * i;
        if (fd) {
            double di = dloss[i];
            sf__sim_damped_kick_node(vi, fi, fd + 4 * i, a, h, &di);
            if (!defer[i]) {
                sf__sim_damped_kick_node(vi, fi, fd + 4 * i, a, h, &di);
                bad |= sf__sim_drift_only(SF_X4(xn, i), SF_X4(x, i), vi, dt, xl);
            }
            dloss[i] = di;
        } else {
            for (int d = 0; d < 3; d++) vi[d] += a * fi[d];
            if (!defer[i])
                bad |= sf__sim_drift_node(SF_X4(xn, i), SF_X4(x, i), vi, fi[0], fi[1], fi[2], a,
                                          dt, xl);
        }
        v[3 * i] = vi[0];
        v[3 * i + 1] = vi[1];
        v[3 * i + 2] = vi[2];
        if (!defer[i]) {
            fi[0] = fi[1] = fi[2] = 0.0;
            if (fd) fd[4 * i] = fd[4 * i + 1] = fd[4 * i + 2] = 0.0;
        }
    }
    B->pre_bad = (uint32_t)bad;
    if (s->ghosts) sf__sim_ghost_export(s, B, 1); /* staged, as the force loop's */
}

/* The compaction's phases (sf_sim_compact.c) by the threads of a step: each does its
 * own blocks, whose springs' records its core's caches hold (one thread for all took
 * twice as long with two threads as with one), with a barrier after each phase. */
static void compact_part(sf_sim_t *s)
{
    const int T = omp_get_num_threads(), t = omp_get_thread_num();
    for (int phase = 0; phase < SF__COMPACT_PHASES; phase++) {
        for (int b = t; b < s->nblocks; b += T) sf__sim_compact_phase(s, phase, b);
        team_sync(s);
    }
}

/* The parallel part of a step, run by every thread t of the team (one_step): the
 * compaction if due, the drift unless the last step drifted ahead, the forces of the
 * blocks (with the fused kick and the drift ahead, if planned), else the team's serial
 * forces and the kick. */
static void step_part(sf_sim_t *s, int t, const sf__step_plan *p)
{
    const int T = s->nthreads;
    int k = 0, b;
    if (p->compact) compact_part(s);
    if (!p->drifted) { /* the same for every thread */
        while ((b = take_block(s, PHASE_DRIFT, t, &k)) >= 0) block_drift(s, b);
        team_sync(s);
    }
    /* every thread reads the same flags after the barrier: all skip, or none */
    if (any_diverged(s)) return;
    k = 0;
    /* the triangles' pressure (pressure_tris; team_forces adds the boundary nodes')
     * with the block's springs unless hinges come first: one barrier a step less than
     * a phase of its own, and the balance weighs it in the block's busy time (in one
     * process taking turns, N = 23,000, two threads: alike) */
    const int tris = !p->fused && !s->nh && pressure_threaded(s);
    while ((b = take_block(s, PHASE_FORCES, t, &k)) >= 0) {
        const double t0 = T > 1 ? omp_get_wtime() : 0;
        block_forces(s, b, p->hkick, p->pre);
        if (p->own_breaks) sf__sim_block_breaks(s, s->blk + b);
        if (tris) pressure_tris(s, s->blk + b);
        if (T > 1) s->blk[b].busy += omp_get_wtime() - t0; /* for sf__sim_balance */
    }
    if (!p->fused) {
        team_sync(s);
        const int boundary = team_forces(s, t);
        k = 0;
        while ((b = take_block(s, PHASE_KICK, t, &k)) >= 0) {
            if (boundary) pressure_boundary(s, s->blk + b);
            if (p->ahead) block_kick_ahead(s, b);
            else block_kick(s, b);
        }
    }
}

/* A barrier of the threads running a step: the step team's, else OpenMP's. */
static void team_sync(sf_sim_t *s)
{
    if (s->team) sf__team_sync(s);
    else {
#pragma omp barrier
    }
}

/* The step team (team_steps; its flags and barrier: sf_sim_team.c): one parallel region
 * over a run of steps instead of one a step. Thread 0 runs the steps and starts the
 * parallel part of each by advancing flag[0]; the others wait for that, do their part
 * and advance their own flag, which thread 0 waits for. */
static void team_step(sf_sim_t *s, const sf__step_plan *p)
{
    s->plan = *p;
    const unsigned g = atomic_load_explicit(&s->flag[0].seq, memory_order_relaxed) + 1;
    sf__team_post(s, &s->flag[0], g);
    step_part(s, 0, p);
    for (int t = 1; t < s->team; t++) sf__team_wait(s, &s->flag[t], g);
}

/* Thread t of the team: each advance of flag[0] by one is a step to do its part of, or
 * the end of the run of steps (team_quit). */
static void team_worker(sf_sim_t *s, int t, unsigned seen)
{
    for (;;) {
        sf__team_wait(s, &s->flag[0], ++seen);
        if (s->team_quit) return;
        step_part(s, t, &s->plan);
        sf__team_post(s, &s->flag[t], seen);
    }
}

static int one_step(sf_sim_t *s, int predrift);
static int next_step_certain(const sf_sim_t *s, uint64_t k, uint64_t n, int run);

/* Step k of the call (which next_step_certain said is followed by another) and the steps
 * after it while each is followed by another, in one parallel region (the step team);
 * the last step run is the first not followed for certain, or one that failed: *k is
 * its index, and the caller's checks after a step follow. Between these steps the
 * caller would check nothing (next_step_certain). */
static int team_steps(sf_sim_t *s, uint64_t *k, uint64_t n, int run)
{
    int rc = SF_OK;
    const unsigned seen = atomic_load_explicit(&s->flag[0].seq, memory_order_relaxed);
    s->team_quit = 0;
#pragma omp parallel num_threads(s->nthreads)
    {
        const int t = omp_get_thread_num();
        if (t == 0) {
            s->team = omp_get_num_threads();
            for (int certain = 1;;) {
                rc = one_step(s, certain);
                if (rc != SF_OK || !certain) break;
                ++*k;
                certain = next_step_certain(s, *k, n, run);
            }
            s->team = 0;
            s->team_quit = 1;
            sf__team_post(s, &s->flag[0], atomic_load_explicit(&s->flag[0].seq, memory_order_relaxed) + 1);
        } else {
            team_worker(s, t, seen);
        }
    }
    return rc;
}

/* One velocity Verlet step. The second half kick is fused into the force loop when no
 * serial force (hinge, pressure) follows and no dashpot reads velocities.
 *
 * With the kick fused and another step certain to follow (predrift), the force loop
 * also does the next step's first half kick and drift of each node as soon as its force
 * is complete, which saves a pass over the node data and, with threads, a barrier: the
 * next step then starts with its force loop. In row order the force on node i is
 * complete once row i is done: its springs (i', i) with i' < i come from earlier rows
 * and its springs (i, j) from row i. The drift writes the new positions to xn: with one
 * thread that is x itself (x_i is no longer needed once row i is done), and with ghosts
 * too (other threads read x_i only from its ghost copies, which are double buffered:
 * sf_sim_ghost.c); without ghosts, the other buffer, because another thread may read
 * x_i at any time of its loop (a spring to its block). The endpoints of break
 * candidates wait (flags in s->defer): a break
 * changes their force after the loop; they drift in finish_predrift, after the breaks.
 * The results are bitwise those of the separate drift. The AVX2 kernel does the same in
 * a pass over the block's nodes right after its springs (a flat spring loop has no
 * branch at row ends). */
static int one_step(sf_sim_t *s, int predrift)
{
    const int drifted = s->predrifted;
    const int T = s->nthreads;
    /* the drift does not read the clock: advance it first, outside the threads */
    s->steps++;
    s->t = (double)s->steps * s->dt;
    s->predrifted = 0;
    if (drifted && s->predrift_bad) return diverged_error(s); /* this step's drift */
    if (s->opt.p0 > 0) pressure_work_mode(s, 1); /* before the threads' triangles */
    /* no serial force follows: no hinges, and no pressure or a pulse that has ended
     * (fuse_unloaded: 0 only in the tests, which compare with the unfused steps); with
     * dashpots and threads only with ghosts: the cross springs of a block read the
     * velocities of the other blocks' boundary nodes, which a fused kick would change
     * while they are read (their ghost copies change only between steps) */
    const int fused = (s->fused_ok || (!s->nh && s->press_none && s->fuse_unloaded)) &&
                      !(s->opt.gamma > 0) && !(s->kwall > 0) &&
                      (!s->c || s->nblocks == 1 || s->ghosts);
    const double hkick = fused ? 0.5 * s->dt : 0.0;
    const int pre = fused && predrift;
    /* not fused: the kick pass drifts ahead instead (block_kick_ahead), but with hinges */
    const int ahead = !fused && predrift && !s->nh && s->kick_ahead;
    s->fused_steps += (uint64_t)fused;
    s->ahead_steps += (uint64_t)ahead;
    /* No deferred drift or fresh break is pending here. A compaction is the first phases
     * of the step's parallel part (compact_part; out of memory the broken springs just
     * stay in the rows); after it the balance window starts anew, so no balance check. */
    const int compact = sf__sim_compact_due(s) && sf__sim_compact_begin(s) == SF_OK;
    if (!compact) sf__sim_balance(s);
    /* Few synchronisation points per step: a start and an end when the kick is fused
     * and the last step drifted ahead (the breaks are then applied after the end); a
     * barrier after the drift when it did not; otherwise a barrier after the forces
     * (with hinges, or pressure not shared by the threads, a single-threaded section for
     * them and the breaks, and another barrier), then the kick, which drifts ahead but
     * with hinges (block_kick_ahead: the next step has no drift and no barrier after
     * it). The start and end are the step team's flags inside a run of steps
     * (team_steps), else a parallel region of its own. Each thread does its own share of
     * the blocks, then the others' leftovers (take_block; which thread does a block
     * changes no result). */
    /* with ghosts (no block reads another's nodes in place) each block's thread unloads
     * and drifts the ends of its candidates as soon as its force loop is done, and
     * thread 0 only books the breaks after the step (sf_sim_breaks.c) */
    const int own_breaks = pre && s->ghosts && s->nblocks > 1 && s->own_breaks &&
                           s->opt.break_rule != SF_BREAK_MOST_STRAINED;
    s->own_steps += (uint64_t)own_breaks;
    reset_claims(s);
    const sf__step_plan plan = {hkick, pre, drifted, fused, ahead, compact, own_breaks};
    if (s->team) {
        team_step(s, &plan);
    } else {
#pragma omp parallel num_threads(T) if (T > 1)
        step_part(s, omp_get_thread_num(), &plan);
    }
    if (compact) sf__sim_compact_end(s);
    s->ghosts_staged = 0; /* the blocks fetched what the last step staged */
    /* a diverged state gets no forces, breaks or energy bookings: they would be inf/NaN */
    if (any_diverged(s)) return diverged_error(s);
    if (own_breaks) sf__sim_book_block_breaks(s);
    else if (fused) serial_forces(s, 1);
    sf__sim_unload_fresh(s);
    if (pre || ahead) finish_predrift(s, own_breaks);
    s->predrifted = pre || ahead;
    return SF_OK;
}

/* Whether the step after the one about to run (step k of this call) is certain to run
 * with nothing observing the state in between (no end of the call, no output, no
 * progress report, no stop request): only then may the force loop drift ahead
 * (one_step). A stop request (from any thread) or a full break log is acted on one
 * step later: the step about to run then does not drift ahead, so the next pre-step
 * check sees a state it can stop at. */
static int next_step_certain(const sf_sim_t *s, uint64_t k, uint64_t n, int run)
{
    if (atomic_load(&s->stop) || s->oom) return 0;
    const uint64_t next = s->steps + 1;
    const double t_next = (double)next * s->dt;
    if (run) {
        if (!(t_next < s->opt.t_max)) return 0;
        /* t_last_break only moves forward, to t_next, which keeps the run going */
        if (s->opt.stop_rule == SF_STOP_QUIET && t_next >= s->opt.t_min &&
            t_next - s->t_last_break >= s->opt.quiet_time)
            return 0;
    } else if (k + 1 >= n) {
        return 0;
    }
    if (s->out_dir && ((s->vtp_every && next % s->vtp_every == 0) ||
                       (s->csv_every && next % s->csv_every == 0)))
        return 0;
    if (s->progress && next % s->progress_every == 0) return 0;
    return 1;
}

static int report(sf_sim_t *s, uint64_t total, double t_end)
{
    sf_progress p;
    memset(&p, 0, sizeof p);
    p.struct_size = sizeof p;
    p.step = s->steps;
    p.step_total = total;
    p.broken = s->n_broken;
    p.time = s->t;
    p.time_end = t_end;
    p.fraction = total ? (double)s->steps / (double)total : (t_end > 0 ? s->t / t_end : -1);
    if (p.fraction > 1) p.fraction = 1;
    double k = 0;
    for (uint32_t i = 0; i < s->n; i++) {
        const double *v = s->v + 3 * i;
        k += 0.5 * s->m[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    p.energy_kinetic = k;
    return s->progress(&p, s->progress_user);
}

/* Advance up to n steps, or until relaxed when run != 0. */
static int advance(sf_sim_t *s, uint64_t n, int run)
{
    s->errmsg[0] = 0;
    if (s->diverged)
        return sf__fail(s->errmsg, SF_ESTATE,
                        "sf_sim: the state diverged at step %llu (t=%g); no further steps",
                        (unsigned long long)s->steps, s->t);
    const uint64_t total = run ? 0 : s->steps + n;
    int rc = SF_OK;
    if (!s->forces_valid) {
        sf__sim_compute_forces(s, 0);
        sf__sim_unload_fresh(s);
        s->forces_valid = 1;
    }
    for (uint64_t k = 0; run || k < n; k++) {
        if (run) {
            if (s->t >= s->opt.t_max) break;
            if (s->opt.stop_rule == SF_STOP_QUIET && s->t >= s->opt.t_min &&
                s->t - s->t_last_break >= s->opt.quiet_time)
                break;
        }
        if (!s->predrifted && atomic_load(&s->stop)) {
            rc = sf__fail(s->errmsg, SF_ECANCELED, "sf_sim: stop requested at step %llu",
                          (unsigned long long)s->steps);
            break;
        }
        const int certain = next_step_certain(s, k, n, run);
        rc = certain && s->nthreads > 1 ? team_steps(s, &k, n, run) : one_step(s, certain);
        if (rc != SF_OK) break;
        if (s->oom && !s->predrifted) {
            s->oom = 0;
            rc = sf__fail(s->errmsg, SF_ENOMEM, "sf_sim: break log could not grow at step %llu",
                          (unsigned long long)s->steps);
            break;
        }
        if (s->out_dir && (rc = sf__sim_output_step(s)) != SF_OK) break;
        if (s->progress && s->steps % s->progress_every == 0 &&
            (sf__sim_publish(s), report(s, total, run ? s->opt.t_max : 0)) != 0) {
            rc = sf__fail(s->errmsg, SF_ECANCELED, "sf_sim: canceled by the progress callback at step %llu",
                          (unsigned long long)s->steps);
            break;
        }
    }
    atomic_store(&s->stop, 0);
    sf__sim_publish(s); /* the caller's positions, whatever the outcome */
    return rc;
}

int sf_sim_step(sf_sim_t *s, uint64_t n)
{
    if (!s) return sf__fail(NULL, SF_EINVAL, "sf_sim_step: sim is NULL");
    return advance(s, n, 0);
}

int sf_sim_run(sf_sim_t *s)
{
    if (!s) return sf__fail(NULL, SF_EINVAL, "sf_sim_run: sim is NULL");
    return advance(s, 0, 1);
}

void sf__sim_energy(const sf_sim_t *s, sf_sim_energy *e)
{
    double kin = 0, el = 0, hg = 0, wl = 0, dm = 0;
    for (uint32_t i = 0; i < s->n; i++) {
        const double *v = s->v + 3 * i;
        kin += 0.5 * s->m[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (s->dloss) dm += s->dloss[i];
        double pen = s->z_wall - SF_X(s, i)[2];
        if (s->kwall > 0 && pen > 0) wl += 0.5 * s->kwall * s->m[i] * pen * pen;
    }
    for (uint32_t q = 0; q < s->ne; q++) {
        if (SF_SK(s, q) == 0) continue;
        double r;
        spring_strain(s, q, &r);
        el += 0.5 * SF_SK(s, q) * (r - SF_SL0(s, q)) * (r - SF_SL0(s, q));
    }
    for (uint32_t h = 0; h < s->nh; h++) {
        if (!s->h_on[h]) continue;
        double d = hinge_theta(s, h) - s->hth0[h];
        hg += 0.5 * s->hk[h] * d * d;
    }
    e->flags = 0;
    e->kinetic = kin;
    e->elastic = el;
    e->hinge = hg;
    e->wall = wl;
    e->pressure_work = s->w_press;
    e->damped = dm;
    e->broken = s->e_broken;
    e->input = s->e_input;
    e->balance_error = kin + el + hg + wl + dm + s->e_broken - s->e_input - s->w_press;
}
