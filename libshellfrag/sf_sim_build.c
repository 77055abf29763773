/* Building a simulation: network validation, row order, triangle order, thresholds,
 * hinges, time step, thread blocks, initial loads. Shared by sf_sim_create(), sf_sim_create_network() and
 * sf_sim_load(). */
#include <omp.h>
#include <stdlib.h>

#include "sf_sim_internal.h"

static int cmp_pair(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

void sf_sim_free(sf_sim_t *s)
{
    if (!s) return;
    if (s->team_sync) {
        pthread_cond_destroy(&s->team_cv);
        pthread_mutex_destroy(&s->team_mu);
    }
    void *p[] = {s->node_arena, s->xpub, s->defer, s->fd, s->m, s->x0, s->dloss, s->row, s->sp, s->sg,
                 s->k0, s->eps_th, s->c, s->int_of, s->cand, s->broken, s->hinge_of, s->sp_tri,
                 s->tri, s->tri_sp, s->tri_on, s->tri_wc, s->whead, s->vol_c, s->sp_on, s->hv, s->hs, s->hk, s->hth0, s->h_on, s->hcand, s->blk,
                 s->in_sp, s->icand, s->cross, s->rem, s->ex, s->in_g, s->claim, s->flag, s->log, s->fresh_sp, s->fresh_h, s->out_dir, s->pvd_times, s->pvd_steps};
    for (int b = 0; s->blk && b < s->nblocks; b++) free(s->blk[b].bk);
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++) free(p[i]);
    sf__sim_pbound_free(&s->pb);
    free(s);
}

/* Spring id in row order of the pair (a, b), or UINT32_MAX. */
static uint32_t find_spring(const sf_sim_t *s, uint32_t a, uint32_t b)
{
    uint32_t i = a < b ? a : b, j = a < b ? b : a;
    for (uint32_t q = s->row[i]; q < s->row[i + 1]; q++)
        if (s->sp[q].j == j) return q;
    return UINT32_MAX;
}

/* The network's triangles into s->tri ordered by their lowest vertex (stable: in the
 * given order among those with the same one), vertices as given (their winding).
 * Why: the pressure loops walk the triangles in this order and read and write the
 * vertices' rows; in the mesh's order (Qhull's facets) a fifth of the steps from one
 * triangle to the next jumped by more than 64 nodes. In node order they walk the [n][4]
 * arrays as the spring loops do, and each thread block's triangles (by lowest vertex,
 * sf_sim_balance.c) are a contiguous range. In one process taking turns (N = 23,000,
 * dashpots, p0 = 0.003): one thread 4-8% faster, two threads 14-18%. */
static int triangles_in_node_order(sf_sim_t *s, const uint32_t *tri, uint32_t nt)
{
    uint32_t *start = calloc((size_t)s->n + 1, sizeof *start);
    if (!start) return SF_ENOMEM;
    for (uint32_t t = 0; t < nt; t++) start[sf__min3(tri + 3 * (size_t)t) + 1]++;
    for (uint32_t i = 0; i < s->n; i++) start[i + 1] += start[i];
    for (uint32_t t = 0; t < nt; t++) {
        const uint32_t d = start[sf__min3(tri + 3 * (size_t)t)]++;
        memcpy(s->tri + 3 * (size_t)d, tri + 3 * (size_t)t, sizeof *s->tri * 3);
    }
    free(start);
    return SF_OK;
}

/* Threshold of spring `ext` from the counter-based RNG (independent of order/threads). */
static double threshold(const sf_sim_options *o, uint32_t ext)
{
    double u = sf__u01(sf__mix64(o->seed * 0x9e3779b97f4a7c15ULL + ext));
    switch (o->threshold_rule) {
    case SF_THRESHOLD_UNIFORM: return o->eps_c * (1.0 + o->threshold_width * (2.0 * u - 1.0));
    case SF_THRESHOLD_WEIBULL: return o->eps_c * pow(-log(1.0 - u), 1.0 / o->weibull_modulus);
    default: return o->eps_c;
    }
}

static int build_hinges(sf_sim_t *s)
{
    uint32_t *t1 = malloc(sizeof *t1 * s->ne), *t2 = malloc(sizeof *t2 * s->ne);
    s->sp_tri = malloc(sizeof *s->sp_tri * 2 * s->ne);
    if (!t1 || !t2 || !s->sp_tri) { free(t1); free(t2); return SF_ENOMEM; }
    for (uint32_t q = 0; q < s->ne; q++) t1[q] = t2[q] = UINT32_MAX;
    for (uint32_t t = 0; t < s->nt; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t q = s->tri_sp[3 * t + e];
            if (t1[q] == UINT32_MAX) t1[q] = t; else t2[q] = t;
        }
    uint32_t nh = 0;
    for (uint32_t q = 0; q < s->ne; q++) nh += (t2[q] != UINT32_MAX);
    s->nh = nh;
    s->hv = malloc(sizeof *s->hv * 4 * (nh ? nh : 1));
    s->hs = malloc(sizeof *s->hs * (nh ? nh : 1));
    s->hk = malloc(sizeof *s->hk * (nh ? nh : 1));
    s->hth0 = malloc(sizeof *s->hth0 * (nh ? nh : 1));
    s->h_on = malloc(nh ? nh : 1);
    s->hcand = malloc(sizeof *s->hcand * (nh ? nh : 1));
    s->hinge_of = malloc(sizeof *s->hinge_of * s->ne);
    if (!s->hv || !s->hs || !s->hk || !s->hth0 || !s->h_on || !s->hcand || !s->hinge_of) {
        free(t1); free(t2); return SF_ENOMEM;
    }
    const double D = s->opt.bend_scale * 3.0 * s->opt.young * pow(s->opt.thickness, 3) / 32.0;
    uint32_t h = 0;
    for (uint32_t q = 0; q < s->ne; q++) {
        s->hinge_of[q] = UINT32_MAX;
        if (t2[q] == UINT32_MAX) continue;
        const uint32_t *A = s->tri + 3 * t1[q], *B = s->tri + 3 * t2[q];
        uint32_t i = SF_SI(s, q), j = s->sp[q].j, a = i, b = j, c = 0, d = 0;
        /* orient the edge as it runs in triangle A (a -> b), c its third vertex */
        for (int e = 0; e < 3; e++) {
            if (A[e] == i && A[(e + 1) % 3] == j) { a = i; b = j; c = A[(e + 2) % 3]; }
            if (A[e] == j && A[(e + 1) % 3] == i) { a = j; b = i; c = A[(e + 2) % 3]; }
        }
        for (int e = 0; e < 3; e++)
            if (B[e] != i && B[e] != j) d = B[e];
        uint32_t *hv = s->hv + 4 * h;
        hv[0] = a; hv[1] = b; hv[2] = c; hv[3] = d;
        double g[4][3];
        s->hth0[h] = sf__hinge_angle(SF_X(s, a), SF_X(s, b), SF_X(s, c), SF_X(s, d), g[0],
                                     g[1], g[2], g[3]);
        double l = SF_SL0(s, q), area = 0;
        for (int w = 0; w < 2; w++) {
            const uint32_t *T = w ? B : A;
            const double *p = SF_X(s, T[0]), *p1 = SF_X(s, T[1]), *p2 = SF_X(s, T[2]);
            double u[3] = {p1[0] - p[0], p1[1] - p[1], p1[2] - p[2]};
            double v[3] = {p2[0] - p[0], p2[1] - p[1], p2[2] - p[2]};
            double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2],
                   cz = u[0] * v[1] - u[1] * v[0];
            area += 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
        }
        s->hk[h] = area > 0 ? 3.0 * D * l * l / area : 0.0;
        s->hs[h] = q;
        s->h_on[h] = 1;
        s->hinge_of[q] = h;
        h++;
    }
    for (uint32_t q = 0; q < s->ne; q++) { s->sp_tri[2 * q] = t1[q]; s->sp_tri[2 * q + 1] = t2[q]; }
    free(t1);
    free(t2);
    return SF_OK;
}

/* omega_max^2 from springs, hinges and wall, then the damped stability limit. */
static void time_step_limit(sf_sim_t *s)
{
    double w2 = 0;
    for (uint32_t q = 0; q < s->ne; q++) {
        double a = SF_SK(s, q) * (s->inv_m[SF_SI(s, q)] + s->inv_m[s->sp[q].j]);
        if (a > w2) w2 = a;
    }
    double w2h = 0;
    for (uint32_t h = 0; h < s->nh; h++) {
        const uint32_t *hv = s->hv + 4 * h;
        double g[4][3], a = 0;
        sf__hinge_angle(SF_X(s, hv[0]), SF_X(s, hv[1]), SF_X(s, hv[2]), SF_X(s, hv[3]),
                        g[0], g[1], g[2], g[3]);
        for (int v = 0; v < 4; v++)
            a += (g[v][0] * g[v][0] + g[v][1] * g[v][1] + g[v][2] * g[v][2]) * s->inv_m[hv[v]];
        a *= s->hk[h];
        if (a > w2h) w2h = a;
    }
    s->kwall = 0;
    if (s->opt.wall) s->kwall = s->opt.wall_stiffness > 0 ? s->opt.wall_stiffness : 0.25 * w2;
    double w = sqrt(w2 + w2h + s->kwall);
    /* central differences with damping ratio z are stable for omega dt <= 2(sqrt(1+z^2)-z) */
    double z = s->opt.zeta + (w > 0 ? s->opt.gamma / (2.0 * w) : 0);
    s->dt_limit = w > 0 ? 2.0 / w * (sqrt(1.0 + z * z) - z) : INFINITY;
}

void sf__sim_springs_changed(sf_sim_t *s)
{
    if (s->sp_on)
        for (uint32_t q = 0; q < s->ne; q++) s->sp_on[q] = SF_SK(s, q) > 0;
}

static int thread_count(const sf_sim_t *s)
{
    int T = (int)s->opt.threads;
    if (T <= 0) { /* auto: a thread per 30,000 springs; fewer do not pay for the barriers */
        T = omp_get_max_threads();
        if ((uint32_t)T > s->ne / 30000u) T = (int)(s->ne / 30000u);
    }
    if (T < 1) T = 1;
    if ((uint32_t)T > s->n) T = (int)s->n;
    return T;
}

static int make_blocks(sf_sim_t *s)
{
    /* any partition gives the same sums (sf_sim_step.c), so the block count is free */
    s->nblocks = s->nthreads;
    s->blk = aligned_alloc(64, sizeof *s->blk * (size_t)s->nblocks);
    if (s->blk) memset(s->blk, 0, sizeof *s->blk * (size_t)s->nblocks);
    s->claim = malloc(sizeof *s->claim * 3 * (size_t)s->nthreads);
    s->flag = aligned_alloc(64, sizeof *s->flag * ((size_t)s->nthreads + 2));
    s->defer = calloc(s->n, 1);
    if (!s->blk || !s->claim || !s->flag || !s->defer) return SF_ENOMEM;
    for (int i = 0; i < 3 * s->nthreads; i++) atomic_init(&s->claim[i], 0);
    for (int t = 0; t < s->nthreads + 2; t++) atomic_init(&s->flag[t].seq, 0);
    atomic_init(&s->team_sleepers, 0);
    if (pthread_mutex_init(&s->team_mu, NULL)) return SF_ENOMEM;
    if (pthread_cond_init(&s->team_cv, NULL)) {
        pthread_mutex_destroy(&s->team_mu);
        return SF_ENOMEM;
    }
    s->team_sync = 1;
    return sf__sim_partition_equal(s);
}

/* Ghosts (sf_sim_ghost.c) with threads and the AVX2 kernels: the slots for
 * the equal partition's and half as many again (the boundaries move with the cores'
 * speeds; a partition that needs more is not taken, sf__sim_balance), and 4 (n + gcap)
 * must fit the kernels' 32-bit indices. */
static int ghost_capacity(sf_sim_t *s)
{
    s->ghosts = s->simd && s->nthreads > 1;
    if (!s->ghosts) return SF_OK;
    s->nblocks = s->nthreads;
    uint32_t *bnd = malloc(sizeof *bnd * ((size_t)s->nblocks + 1));
    uint64_t *keys = NULL;
    uint32_t nk = 0;
    int rc = bnd ? SF_OK : SF_ENOMEM;
    uint32_t *cross = NULL, m = 0;
    if (rc == SF_OK) {
        sf__sim_equal_bounds(s, bnd);
        cross = sf__sim_cross_springs(s, bnd, &m);
        rc = cross ? sf__sim_ghost_keys(s, bnd, cross, m, &keys, &nk) : SF_ENOMEM;
    }
    free(cross);
    free(bnd);
    free(keys);
    if (rc) return rc;
    const uint64_t cap = (uint64_t)nk + nk / 2 + 64u * (uint64_t)s->nblocks;
    if ((uint64_t)s->n + 3 * cap >= (1u << 30)) { /* ghost slots and two staging halves */
        s->ghosts = 0;
        return SF_OK;
    }
    s->gcap = (uint32_t)cap;
    s->ex = malloc(sizeof *s->ex * s->gcap);
    if (!s->ex) return SF_ENOMEM;
    return SF_OK;
}

/* The arrays the step streams through (x, xn, v, f, inv_m) in one allocation, each
 * starting at a different offset within a 4 KiB page. Separately allocated large
 * arrays all start at the same page offset, so x[i], v[i] and f[i] share their low 12
 * address bits and loads can wait behind unrelated stores ("4K aliasing"). (Transparent
 * huge pages for it and the spring records, madvise on 2 MiB aligned memory, N = 10^6:
 * one thread 1.6% slower, two 1.4% faster, within the noise; not kept.) x, xn and f
 * are 32-byte aligned for the SIMD kernel. xn is x itself with one thread and with
 * ghosts (s->xn): only threads without ghosts need the second buffer. With ghosts x
 * has s->gcap ghost slots and two staging halves after the n nodes, f the ghost slots
 * (sf_sim_ghost.c), and with the dashpots v too, as x (s->vgh): so a far end's velocity
 * is at the same index as its position, own node or ghost, with no test (the damped
 * kernel with ghosts: N = 23,000, two threads, ~11% more CPU in it than with one
 * thread before). */
static int node_arena(sf_sim_t *s)
{
    const size_t n = s->n, g = s->gcap;
    const int xn = s->nthreads > 1 && !s->ghosts, vg = s->ghosts && s->c;
    const size_t len[5] = {4 * (n + 3 * g), xn ? 4 * n : 0, 3 * (n + (vg ? 3 * g : 0)),
                           4 * (n + g), n};
    size_t off[5], total = 0;
    for (int a = 0; a < 5; a++) {
        total = (total + 4095) / 4096 * 4096 + (size_t)a * 832; /* 832 = 13 * 64 */
        off[a] = total;
        total += sizeof(double) * len[a];
    }
    char *base = aligned_alloc(4096, (total + 4095) / 4096 * 4096);
    if (!base) return SF_ENOMEM;
    memset(base, 0, total);
    s->node_arena = base;
    s->x = (double *)(base + off[0]);
    s->xn = xn ? (double *)(base + off[1]) : s->x;
    s->v = (double *)(base + off[2]);
    s->vgh = vg ? s->v + 3 * n : NULL;
    s->f = (double *)(base + off[3]);
    s->inv_m = (double *)(base + off[4]);
    return SF_OK;
}

/* 1 if the triangles form a closed oriented surface: every spring is an edge of exactly
 * two triangles, which run along it in opposite directions (then the pressure work is
 * the change of the enclosed volume: sf_sim_step.c, tri_pressure); 0 if not, -1 out of
 * memory. */
static int closed_surface(const sf_sim_t *s)
{
    uint8_t *up = calloc(s->ne ? s->ne : 1, 1), *down = calloc(s->ne ? s->ne : 1, 1);
    int closed = up && down;
    for (size_t k = 0; closed && k < 3 * (size_t)s->nt; k++) {
        const uint32_t a = s->tri[k], b = s->tri[k - k % 3 + (k + 1) % 3], q = s->tri_sp[k];
        uint8_t *c = a < b ? up + q : down + q;
        closed = ++*c == 1;
    }
    for (uint32_t q = 0; closed && q < s->ne; q++) closed = up[q] && down[q];
    const int rc = up && down ? closed : -1;
    free(up);
    free(down);
    return rc;
}

#define ALLOC(p, count) \
    do { if (!((p) = calloc((count) != 0 ? (count) : 1, sizeof *(p)))) goto nomem; } while (0)

int sf__sim_build(sf_sim_t **out, const sf__net *net, const sf_sim_options *opt)
{
    *out = NULL;
    uint64_t *key = NULL;
    int rc = SF_OK;
    /* aligned: the fields thread 0 writes every step have cache lines of their own
     * (sizeof is a multiple of the alignment) */
    sf_sim_t *s = aligned_alloc(_Alignof(sf_sim_t), sizeof *s);
    if (!s) return sf__fail(NULL, SF_ENOMEM, "sf_sim: out of memory");
    memset(s, 0, sizeof *s);
    s->opt = *opt;
    s->p0_third = opt->p0 / 3.0;
    atomic_init(&s->stop, 0);
    const uint32_t n = net->n, ne = net->ne, nt = net->nt;
    s->n = n; s->ne = ne; s->nt = nt;
    s->nthreads = thread_count(s);
    ALLOC(s->xpub, 3 * (size_t)n); ALLOC(s->x0, 3 * (size_t)n); ALLOC(s->m, n);
    ALLOC(s->row, (size_t)n + 1); ALLOC(s->sp, ne);
    s->sg = aligned_alloc(64, sizeof *s->sg * SF__SGROUPS(ne));
    if (!s->sg) goto nomem;
    memset(s->sg, 0, sizeof *s->sg * SF__SGROUPS(ne));
    ALLOC(s->k0, ne); ALLOC(s->eps_th, ne);
    ALLOC(s->int_of, ne); ALLOC(s->cand, ne); ALLOC(s->broken, ne);
    ALLOC(key, ne);
    memcpy(s->xpub, net->x, sizeof *s->x * 3 * n);
    memcpy(s->x0, net->x, sizeof *s->x * 3 * n);
    for (uint32_t i = 0; i < n; i++) s->m[i] = net->m[i];
    /* row order: sort (min, max, ext) keys; the ext index rides in a side array */
    for (uint32_t e = 0; e < ne; e++) {
        uint32_t a = net->springs[2 * e], b = net->springs[2 * e + 1];
        uint32_t i = a < b ? a : b, j = a < b ? b : a;
        key[e] = ((uint64_t)i << 32) | j;
    }
    {
        /* stable order by pair: sort (pair, ext) packed as two arrays via index sort */
        uint64_t *tmp = malloc(sizeof *tmp * 2 * (ne ? ne : 1));
        if (!tmp) goto nomem;
        for (uint32_t e = 0; e < ne; e++) { tmp[2 * e] = key[e]; tmp[2 * e + 1] = e; }
        qsort(tmp, ne, 2 * sizeof *tmp, cmp_pair);
        for (uint32_t q = 0; q < ne; q++) {
            uint32_t e = (uint32_t)tmp[2 * q + 1];
            if (q > 0 && tmp[2 * q] == tmp[2 * q - 2]) {
                unsigned first = (unsigned)tmp[2 * q - 1];
                free(tmp);
                rc = sf__fail(NULL, SF_EINVAL, "springs %u and %u join the same nodes", first,
                              (unsigned)e);
                goto fail;
            }
            const uint32_t i = (uint32_t)(tmp[2 * q] >> 32);
            s->sp[q].j = (uint32_t)tmp[2 * q];
            s->sp[q].ext = e;
            s->sg[q / 4].e4[2 * (q % 4)] = 4 * i; /* SF_SI */
            s->sg[q / 4].e4[2 * (q % 4) + 1] = 4 * s->sp[q].j;
            s->int_of[e] = q;
            const double *xi = net->x + 3 * i, *xj = net->x + 3 * s->sp[q].j;
            double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
            SF_SL0(s, q) = net->l0 ? net->l0[e] : sqrt(dx * dx + dy * dy + dz * dz);
            SF_SK(s, q) = s->k0[q] = net->k[e];
            s->eps_th[q] = net->eps ? net->eps[e] : threshold(opt, e);
            SF_SLC(s, q) = SF_SL0(s, q) * (1.0 + s->eps_th[q]);
        }
        free(tmp);
    }
    free(key);
    key = NULL;
    /* one threshold for all (the common rule, or a checkpoint of it): stored once */
    s->eps_common = ne ? s->eps_th[0] : opt->eps_c;
    {
        uint32_t q = 1;
        while (q < ne && s->eps_th[q] == s->eps_common) q++;
        if (q >= ne) {
            free(s->eps_th);
            s->eps_th = NULL;
        }
    }
    for (uint32_t q = 0; q < ne; q++) s->row[SF_SI(s, q) + 1]++;
    for (uint32_t i = 0; i < n; i++) s->row[i + 1] += s->row[i];
    /* the node arrays, sized by the ghost slots, which depend on the rows */
    s->simd = sf__sim_have_avx2() && n < (1u << 30); /* 4 j fits 32 bits */
    if (opt->zeta > 0) ALLOC(s->c, ne);
    if (ghost_capacity(s) || node_arena(s)) goto nomem;
    sf__sim_unpublish(s);
    for (uint32_t i = 0; i < n; i++) s->inv_m[i] = 1.0 / net->m[i];
    for (uint32_t q = 0; q < ne; q++)
        if (!(SF_SL0(s, q) > 0)) {
            rc = sf__fail(NULL, SF_EINVAL, "spring %u: rest length %g, need > 0", s->sp[q].ext,
                     SF_SL0(s, q));
            goto fail;
        }
    if (opt->zeta > 0) {
        for (uint32_t q = 0; q < ne; q++) {
            double mi = s->m[SF_SI(s, q)], mj = s->m[s->sp[q].j];
            s->c[q] = opt->zeta * 2.0 * sqrt(SF_SK(s, q) * mi * mj / (mi + mj));
        }
    }
    if (opt->zeta > 0 || opt->gamma > 0) { /* [n][4], as f; the loss of each node */
        ALLOC(s->fd, 4 * ((size_t)n + s->gcap)); /* as f: with ghost slots */
        ALLOC(s->dloss, n);
    }
    if (nt) {
        ALLOC(s->tri, 3 * (size_t)nt); ALLOC(s->tri_sp, 3 * (size_t)nt); ALLOC(s->tri_on, nt);
        if (triangles_in_node_order(s, net->tri, nt) != SF_OK) goto nomem;
        for (uint32_t t = 0; t < nt; t++) {
            s->tri_on[t] = 1;
            for (int e = 0; e < 3; e++) {
                uint32_t q = find_spring(s, s->tri[3 * t + e], s->tri[3 * t + (e + 1) % 3]);
                if (q == UINT32_MAX) {
                    rc = sf__fail(NULL, SF_EINVAL, "triangle %u: edge (%u, %u) is not a spring", t,
                             s->tri[3 * t + e], s->tri[3 * t + (e + 1) % 3]);
                    goto fail;
                }
                s->tri_sp[3 * t + e] = q;
            }
        }
    }
    if (opt->p0 > 0) {
        if (!nt) { rc = sf__fail(NULL, SF_EINVAL, "p0=%g needs triangles (network has none)", opt->p0); goto fail; }
        ALLOC(s->sp_on, ne);
        const int closed = closed_surface(s);
        if (closed < 0) goto nomem;
        if (closed) ALLOC(s->vol_c, SF__WORK_CHUNKS(nt));
        if (s->nthreads > 1) { /* the threads' pressure passes (sf_sim_pbound.c) */
            ALLOC(s->tri_wc, 2 * (size_t)SF__WORK_CHUNKS(nt));
            ALLOC(s->whead, (size_t)s->nthreads * 2 * SF__WORK_CHUNK);
        }
    }
    if (opt->bending) {
        if (!nt) { rc = sf__fail(NULL, SF_EINVAL, "bending=1 needs triangles (network has none)"); goto fail; }
        if (build_hinges(s)) goto nomem;
    }
    time_step_limit(s);
    if (opt->dt > 0) {
        if (opt->dt > s->dt_limit) {
            rc = sf__fail(NULL, SF_EUNSTABLE, "dt=%g above the stability limit 2/omega_max=%g",
                     opt->dt, s->dt_limit);
            goto fail;
        }
        s->dt = opt->dt;
    } else {
        s->dt = opt->dt_safety * s->dt_limit;
    }
    if (!(s->dt > 0) || !sf__finite(s->dt)) {
        rc = sf__fail(NULL, SF_EINVAL, "no finite stable time step (dt=%g)", s->dt);
        goto fail;
    }
    double R = opt->radius > 0 ? opt->radius : net->radius;
    if (!(R > 0)) {
        double sum = 0;
        for (uint32_t i = 0; i < n; i++)
            sum += sqrt(s->xpub[3 * i] * s->xpub[3 * i] + s->xpub[3 * i + 1] * s->xpub[3 * i + 1] +
                        s->xpub[3 * i + 2] * s->xpub[3 * i + 2]);
        R = sum / n;
    }
    s->radius = R;
    /* Runaway bound: no physical motion takes a node a million shell sizes away, while a
     * diverging state (e.g. pressure on the ever larger triangles between separated
     * fragments, which grows with their area) passes it some steps before overflowing. */
    {
        double ext = R;
        for (uint32_t i = 0; i < 3 * n; i++)
            if (fabs(s->xpub[i]) > ext) ext = fabs(s->xpub[i]);
        s->x_limit = 1e6 * ext;
    }
    s->omega_b = sqrt(2.0 * opt->young / opt->density) / R;
    {
        double Tb = 2.0 * M_PI / s->omega_b;
        if (!(s->opt.quiet_time > 0)) s->opt.quiet_time = 3.0 * Tb;
        if (!(s->opt.t_max > 0)) s->opt.t_max = 10.0 * Tb;
    }
    if (make_blocks(s)) goto nomem;
    /* initial loads */
    s->z_wall = INFINITY;
    for (uint32_t i = 0; i < n; i++) {
        double *xi = SF_X(s, i), r = sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
        if (r > 0)
            for (int d = 0; d < 3; d++) s->v[3 * i + d] = opt->v0 * xi[d] / r;
        if (opt->wall) s->v[3 * i + 2] -= opt->wall_speed;
        if (xi[2] < s->z_wall) s->z_wall = xi[2];
    }
    s->z_wall = opt->wall ? s->z_wall - opt->wall_gap : -INFINITY;
    s->fused_ok = !s->nh && !(opt->p0 > 0);
    s->fuse_unloaded = 1;
    s->kick_ahead = 1;
    s->own_breaks = 1;
    s->bk_max = UINT32_MAX;
    s->prefetch = n >= SF__PREFETCH_ALL_NODES ? 2 : n >= SF__PREFETCH_NODES;
    /* see SF__KICK_CHUNK: with threads only the dashpots' loop below the prefetch size */
    s->kick_chunk = s->nthreads == 1 || (s->c && n < SF__PREFETCH_NODES) ? SF__KICK_CHUNK
                                                                          : UINT32_MAX;
    s->balance_window = SF__BALANCE_FIRST;
    s->compact_min = SF__COMPACT_MIN;
    s->t_last_break = 0;
    sf__sim_springs_changed(s);
    sf__sim_compute_forces(s, 0);
    sf__sim_unload_fresh(s);
    s->forces_valid = 1;
    {
        sf_sim_energy e = {.struct_size = sizeof e};
        sf__sim_energy(s, &e);
        s->e_input = e.kinetic + e.elastic + e.hinge + e.wall + e.broken;
    }
    *out = s;
    return SF_OK;
nomem:
    rc = sf__fail(NULL, SF_ENOMEM, "sf_sim: out of memory (%u nodes, %u springs)", n, ne);
fail:
    free(key);
    sf_sim_free(s);
    return rc;
}
