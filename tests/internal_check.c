/*
 * Check suite for library internals that the public API cannot reach: the thread-block
 * partition (sf_sim_balance.c) with its ghost slots (sf_sim_ghost.c) and triangle lists,
 * the sharing out of blocks (sf_sim_step.c), the compaction of broken springs
 * (sf_sim_compact.c), the kernels
 * against each other and their prefetches (sf_sim_kernel_avx2.c). Linked against the static library, whose hidden
 * symbols an executable can still link to. Run by `make check-c`.
 */
#include <check.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sf_sim_internal.h"
#include "shellfrag/sf_mesh.h"

static sf_mesh_t *mesh_n(uint32_t n, uint64_t seed)
{
    sf_mesh_options mo;
    ck_assert_int_eq(SF_MESH_OPTIONS_DEFAULT(&mo), SF_OK);
    mo.n_points = n;
    mo.seed = seed;
    sf_mesh_t *m = NULL;
    ck_assert_int_eq(sf_mesh_create(&m, &mo), SF_OK);
    return m;
}

static sf_sim_t *sim_n(const sf_mesh_t *m, uint32_t threads, double zeta)
{
    sf_sim_options o;
    ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
    o.v0 = 0.05;
    o.zeta = zeta;
    o.threads = threads;
    sf_sim_t *s = NULL;
    ck_assert_int_eq(sf_sim_create(&s, m, &o), SF_OK);
    return s;
}

/* Whether node i is in rem[lo, hi). */
/* The row of an intact spring q (< row[n]): the node i with row[i] <= q < row[i + 1]. */
static uint32_t row_of(const sf_sim_t *s, uint32_t q)
{
    uint32_t lo = 0, hi = s->n - 1;
    while (lo < hi) {
        const uint32_t mid = lo + (hi - lo + 1) / 2;
        if (s->row[mid] <= q) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}

static int listed(const sf_sim_t *s, uint32_t lo, uint32_t hi, uint32_t i)
{
    for (uint32_t p = lo; p < hi; p++)
        if (s->rem[p] == i) return 1;
    return 0;
}

/* The cross springs, the incoming springs of every block and its other-block nodes (the
 * prefetch list: at least the nodes of other blocks it reads; after a compaction it may
 * hold more until the next re-partition), recomputed by brute force from the springs
 * in the rows. */
static void assert_partition_consistent(const sf_sim_t *s)
{
    ck_assert_uint_eq(s->blk[0].lo, 0);
    ck_assert_uint_eq(s->blk[s->nblocks - 1].hi, s->n);
    uint32_t k = 0;
    for (int b = 0; b < s->nblocks; b++)
        for (uint32_t q = s->row[s->blk[b].lo]; q < s->row[s->blk[b].hi]; q++)
            if (s->sp[q].j >= s->blk[b].hi) {
                ck_assert_uint_lt(k, s->n_cross);
                ck_assert_uint_eq(s->cross[k++], q);
            }
    ck_assert_uint_eq(k, s->n_cross);
    k = 0;
    for (int b = 0; b < s->nblocks; b++) {
        const sf__block *B = s->blk + b;
        ck_assert_uint_lt(B->lo, B->hi);
        if (b > 0) ck_assert_uint_eq(B->lo, s->blk[b - 1].hi);
        ck_assert_uint_eq(B->in_lo, k);
        for (uint32_t q = 0; q < s->row[s->n]; q++) /* not the tail (sf_sim_compact.c) */
            if (SF_SI(s, q) < B->lo && s->sp[q].j >= B->lo && s->sp[q].j < B->hi) {
                ck_assert_uint_lt(k, B->in_hi);
                ck_assert_uint_eq(s->in_sp[k++], q);
            }
        ck_assert_uint_eq(B->in_hi, k);
        if (s->ghosts) continue; /* assert_ghosts_consistent */
        for (uint32_t p = B->rem_lo; p < B->rem_hi; p++)
            ck_assert(s->rem[p] < B->lo || s->rem[p] >= B->hi);
        for (uint32_t q = 0; q < s->row[s->n]; q++) {
            const uint32_t i = SF_SI(s, q), j = s->sp[q].j;
            if (i >= B->lo && i < B->hi && j >= B->hi) ck_assert(listed(s, B->rem_lo, B->rem_hi, j));
            if (j >= B->lo && j < B->hi && i < B->lo) ck_assert(listed(s, B->rem_lo, B->rem_hi, i));
        }
    }
}

/* Ghost slot n + g of block B holds node i: g is B's, one export copies i there, and
 * the slot's position is i's, bit for bit (between calls nothing is staged: the last
 * step of a call does not drift ahead). */
static void assert_ghost_of(const sf_sim_t *s, const sf__block *B, uint32_t g4, uint32_t i)
{
    ck_assert_uint_eq(g4 % 4, 0);
    const uint32_t g = g4 / 4 - s->n;
    ck_assert_uint_ge(g, B->g_lo);
    ck_assert_uint_lt(g, B->g_hi);
    uint32_t copies = 0;
    for (uint32_t p = 0; p < s->ng; p++) copies += s->ex[p] == ((uint64_t)i << 32 | (s->n + g));
    ck_assert_uint_eq(copies, 1);
    ck_assert(!s->ghosts_staged);
    ck_assert(memcmp(SF_X(s, s->n + g), SF_X(s, i), 32) == 0);
}

/* With ghosts (sf_sim_ghost.c): every block reads its own nodes and its ghosts only,
 * each ghost holds the current position of the node it copies, each block's exports
 * are its own nodes', and the slots are used once each. */
static void assert_ghosts_consistent(const sf_sim_t *s)
{
    ck_assert(s->ghosts);
    uint32_t used = 0;
    for (int b = 0; b < s->nblocks; b++) {
        const sf__block *B = s->blk + b;
        ck_assert_uint_eq(B->g_lo, used);
        used = B->g_hi;
        for (uint32_t q = s->row[B->lo]; q < s->row[B->hi]; q++) {
            const uint32_t j = s->sp[q].j, j4 = s->sg[q >> 2].e4[2 * (q & 3) + 1];
            ck_assert_uint_eq(SF_SI(s, q), row_of(s, q)); /* i's entry is never a ghost slot */
            if (j < B->hi) ck_assert_uint_eq(j4, 4 * j);
            else assert_ghost_of(s, B, j4, j);
        }
        for (uint32_t p = B->in_lo; p < B->in_hi; p++) assert_ghost_of(s, B, s->in_g[p], SF_SI(s, s->in_sp[p]));
        for (uint32_t p = B->ex_lo; p < B->ex_hi; p++) {
            const uint32_t i = (uint32_t)(s->ex[p] >> 32);
            ck_assert(i >= B->lo && i < B->hi);
        }
        if (b > 0) ck_assert_uint_eq(B->ex_lo, s->blk[b - 1].ex_hi);
    }
    ck_assert_uint_eq(used, s->ng);
    ck_assert_uint_le(s->ng, s->gcap);
    ck_assert_uint_eq(s->blk[s->nblocks - 1].ex_hi, s->ng);
}

/* Re-partition s at random bounds (nonempty blocks, at most 3) from the LCG state *rng. */
static void random_partition(sf_sim_t *s, uint64_t *rng)
{
    const uint32_t T = (uint32_t)s->nblocks;
    uint32_t bnd[4] = {0};
    ck_assert_uint_le(T, 3);
    bnd[T] = s->n;
    for (uint32_t t = 1; t < T; t++) {
        *rng = *rng * 6364136223846793005ULL + 1442695040888963407ULL;
        const uint32_t room = s->n - (T - t) - bnd[t - 1] - 1;
        bnd[t] = bnd[t - 1] + 1 + (uint32_t)((*rng >> 33) % (room + 1));
    }
    ck_assert_int_eq(sf__sim_partition(s, bnd), SF_OK);
}

/* Both runs broke springs, the same ones, and ended at the same positions; frees them. */
static void assert_same_and_free(sf_sim_t *a, sf_sim_t *b, sf_mesh_t *m)
{
    ck_assert_uint_gt(sf_sim_n_broken(a), 0);
    ck_assert_uint_eq(sf_sim_n_broken(a), sf_sim_n_broken(b));
    ck_assert(memcmp(sf_sim_positions(a, NULL), sf_sim_positions(b, NULL), 24 * a->n) == 0);
    ck_assert(memcmp(sf_sim_broken(a, NULL), sf_sim_broken(b, NULL), a->ne) == 0);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}

/* Re-partitioning between any two calls changes no bit: 2 and 3 threads (fused kick
 * with the drift ahead; damped, without) against one thread. */
START_TEST(any_partition_same_bits)
{
    const uint32_t T = 2 + (uint32_t)(_i & 1);
    const double zeta = _i < 2 ? 0.0 : 0.5;
    sf_mesh_t *m = mesh_n(3000, 31);
    sf_sim_t *a = sim_n(m, 1, zeta), *b = sim_n(m, T, zeta);
    ck_assert_int_eq(b->nblocks, (int)T);
    uint64_t rng = 12345;
    uint32_t par_seen = 0;
    for (int call = 0; call < 12; call++) {
        /* 24 or 25 drifts ahead: the calls end with either staging half next */
        ck_assert_int_eq(sf_sim_step(a, 25 + (call & 1)), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, 25 + (call & 1)), SF_OK);
        par_seen |= 1u << b->spar;
        if (b->ghosts) assert_ghosts_consistent(b); /* the steps kept them current */
        random_partition(b, &rng);
        assert_partition_consistent(b);
        ck_assert_int_eq(b->ghosts, !!sf__sim_have_avx2());
        ck_assert(!b->ghosts || (zeta > 0) == (b->vgh != NULL));
        if (b->ghosts) assert_ghosts_consistent(b);
    }
    ck_assert(!b->ghosts || par_seen == 3);
    ck_assert(memcmp(sf_sim_velocities(a, NULL), sf_sim_velocities(b, NULL), 24 * a->n) == 0);
    assert_same_and_free(a, b, m);
}
END_TEST

/* The block holding node i (a linear search: the tests' few blocks). */
static int block_index(const sf_sim_t *s, uint32_t i)
{
    int b = 0;
    while (i >= s->blk[b].hi) b++;
    return b;
}

/* The threaded pressure's tables (sf_sim_pbound.c) against their definition: a boundary
 * node has a triangle whose lowest vertex is in an earlier block; a boundary triangle
 * has a boundary vertex (mask: which) and a slot, ascending, in its block's slot range;
 * each boundary node lists the slots of all its triangles in ascending order. */
static void assert_pbound_consistent(const sf_sim_t *s)
{
    const sf__pbound *pb = &s->pb;
    uint8_t *flag = calloc(s->n, 1);
    uint32_t *count = calloc(s->n, sizeof *count);
    ck_assert(flag && count);
    for (uint32_t t = 0; t < s->nt; t++) {
        const uint32_t *v = s->tri + 3 * (size_t)t;
        for (int e = 0; e < 3; e++) {
            flag[v[e]] |= block_index(s, sf__min3(v)) != block_index(s, v[e]);
            count[v[e]]++;
        }
    }
    uint32_t k = 0, p = 0;
    for (uint32_t i = 0; i < s->n; i++) {
        if (!flag[i]) continue;
        ck_assert_uint_lt(k, pb->nbn);
        ck_assert_uint_eq(pb->node[k], i);
        ck_assert_uint_eq(pb->row[k + 1] - pb->row[k], count[i]);
        for (uint32_t r = pb->row[k]; r < pb->row[k + 1]; r++) {
            if (r > pb->row[k]) ck_assert_uint_gt(pb->slot[r], pb->slot[r - 1]);
            const uint32_t *v = s->tri + 3 * (size_t)pb->tri[pb->slot[r]];
            ck_assert(v[0] == i || v[1] == i || v[2] == i);
        }
        k++;
    }
    ck_assert_uint_eq(k, pb->nbn);
    for (uint32_t t = 0; t < s->nt; t++) {
        const uint32_t *v = s->tri + 3 * (size_t)t;
        const unsigned mask = flag[v[0]] | flag[v[1]] << 1 | flag[v[2]] << 2;
        if (!mask) continue;
        ck_assert_uint_lt(p, pb->nbt);
        ck_assert_uint_eq(pb->tri[p], t);
        ck_assert_uint_eq(pb->mask[p], mask);
        const sf__block *B = s->blk + block_index(s, sf__min3(v));
        ck_assert(p >= B->bt_lo && p < B->bt_hi);
        p++;
    }
    ck_assert_uint_eq(p, pb->nbt);
    free(flag);
    free(count);
}

/* The triangles are in the order of their lowest vertex, so with pressure and threads
 * each block computes a range of them, those of its lowest vertices: every triangle
 * once, in its block; random re-partitions change no bit against one thread (undamped
 * and damped, 2 and 3 threads; with bending too, whose hinge forces come before the
 * pressure in every f_n). */
START_TEST(pressure_triangles_by_block)
{
    const uint32_t T = 2 + (uint32_t)(_i & 1);
    sf_mesh_t *m = mesh_n(3000, 53);
    sf_sim_t *a = NULL, *b = NULL;
    for (uint32_t k = 0; k < 2; k++) {
        sf_sim_options o;
        ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
        o.p0 = 0.1; /* membrane strain P R / (2 E h) = 0.05, above eps_c: it breaks */
        o.pressure_mode = SF_PRESSURE_INTACT;
        o.zeta = (_i & 2) ? 0.5 : 0.0;
        if (_i >= 4) {
            o.bending = 1;
            o.thickness = 0.05;
        }
        o.threads = k ? T : 1;
        ck_assert_int_eq(sf_sim_create(k ? &b : &a, m, &o), SF_OK);
    }
    ck_assert_ptr_nonnull(b->tri_wc);
    for (uint32_t t = 1; t < b->nt; t++) /* in the order of the lowest vertex */
        ck_assert_uint_le(sf__min3(b->tri + 3 * (size_t)(t - 1)), sf__min3(b->tri + 3 * (size_t)t));
    uint64_t rng = 777;
    for (int call = 0; call < 8; call++) {
        ck_assert_int_eq(sf_sim_step(a, 40), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, 40), SF_OK);
        random_partition(b, &rng);
        uint32_t seen = 0;
        for (int k = 0; k < b->nblocks; k++) {
            const sf__block *B = b->blk + k;
            ck_assert_uint_eq(B->t_lo, seen);
            for (uint32_t t = B->t_lo; t < B->t_hi; t++) {
                const uint32_t lo = sf__min3(b->tri + 3 * (size_t)t);
                ck_assert(lo >= B->lo && lo < B->hi);
            }
            seen = B->t_hi;
        }
        ck_assert_uint_eq(seen, b->nt);
        assert_pbound_consistent(b);
    }
    ck_assert_uint_gt(sf_sim_n_broken(a), 0);
    ck_assert_uint_eq(sf_sim_n_broken(a), sf_sim_n_broken(b));
    ck_assert(memcmp(sf_sim_positions(a, NULL), sf_sim_positions(b, NULL), 24 * a->n) == 0);
    ck_assert(memcmp(sf_sim_velocities(a, NULL), sf_sim_velocities(b, NULL), 24 * a->n) == 0);
    sf_sim_energy ea = {.struct_size = sizeof ea}, eb = {.struct_size = sizeof eb};
    ck_assert_int_eq(sf_sim_get_energy(a, &ea), SF_OK);
    ck_assert_int_eq(sf_sim_get_energy(b, &eb), SF_OK);
    ck_assert(ea.pressure_work == eb.pressure_work);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}
END_TEST

static void temp_file(char *path, size_t size)
{
    const char *dir = getenv("TMPDIR");
    snprintf(path, size, "%s/sf-internal-XXXXXX", dir ? dir : "/tmp");
    const int fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    close(fd);
}

/* A copy of s through a checkpoint file (sf_sim_save, sf_sim_load). */
static sf_sim_t *saved_and_loaded(const sf_sim_t *s)
{
    char path[512];
    temp_file(path, sizeof path);
    ck_assert_int_eq(sf_sim_save(s, path), SF_OK);
    sf_sim_t *c = NULL;
    ck_assert_int_eq(sf_sim_load(&c, path), SF_OK);
    unlink(path);
    return c;
}

/* The volume enclosed by the triangles at the sim's positions. */
static double enclosed_volume(const sf_sim_t *s)
{
    const double *x = sf_sim_positions(s, NULL);
    double v = 0;
    for (uint32_t t = 0; t < s->nt; t++) {
        const double *a = x + 3 * s->tri[3 * t], *b = x + 3 * s->tri[3 * t + 1];
        const double *c = x + 3 * s->tri[3 * t + 2];
        v += (a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
              a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
    }
    return v;
}

/* On a closed surface loaded alike at both ends of every step the pressure work comes
 * from the change of the enclosed volume (vol_c, tri_pressure): it agrees with the sum
 * of the triangles' swept volumes (the same run with vol_c removed) to rounding, and in
 * mode all with P0 (V - V0) from the positions; the trajectories are the same bits.
 * Modes all, intact (breaking: from the first break on the volume less what the
 * unloaded triangles swept, then the swept volumes), pulse (ending within the run); one
 * and two threads. */
START_TEST(pressure_work_from_volume)
{
    const int mode = _i % 3;
    sf_mesh_t *m = mesh_n(2000, 67);
    sf_sim_options o;
    ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
    o.pressure_mode = mode == 0 ? SF_PRESSURE_ALL : mode == 1 ? SF_PRESSURE_INTACT
                                                               : SF_PRESSURE_PULSE;
    o.p0 = mode == 1 ? 0.1 : 0.01; /* intact: membrane strain 0.05, it breaks */
    o.pulse_duration = 0.05;
    o.zeta = 0.0;
    o.threads = 1 + _i / 3;
    sf_sim_t *a = NULL, *b = NULL;
    ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
    ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    ck_assert_ptr_nonnull(a->vol_c); /* the mesh is a closed surface */
    free(b->vol_c);
    b->vol_c = NULL;
    const double v0 = enclosed_volume(a);
    for (int call = 0; call < 6; call++) {
        ck_assert_int_eq(sf_sim_step(a, 50), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, 50), SF_OK);
        sf_sim_energy ea = {.struct_size = sizeof ea}, eb = {.struct_size = sizeof eb};
        ck_assert_int_eq(sf_sim_get_energy(a, &ea), SF_OK);
        ck_assert_int_eq(sf_sim_get_energy(b, &eb), SF_OK);
        ck_assert(eb.pressure_work > 0);
        ck_assert_double_eq_tol(ea.pressure_work, eb.pressure_work, 1e-11 * eb.pressure_work);
        if (mode == 0) {
            const double dv = o.p0 * (enclosed_volume(a) - v0);
            ck_assert_double_eq_tol(ea.pressure_work, dv, 1e-10 * dv);
        }
        ck_assert(memcmp(sf_sim_positions(a, NULL), sf_sim_positions(b, NULL), 24 * a->n) == 0);
    }
    if (mode == 1) ck_assert_uint_gt(sf_sim_n_broken(a), 0);
    if (mode == 2) ck_assert(sf_sim_time(a) > o.pulse_duration);
    if (mode == 0) { /* a checkpoint resumes with the volume's sums of its positions */
        sf_sim_t *c = saved_and_loaded(a);
        ck_assert_int_eq(sf_sim_step(a, 50), SF_OK);
        ck_assert_int_eq(sf_sim_step(c, 50), SF_OK);
        sf_sim_energy ea = {.struct_size = sizeof ea}, ec = {.struct_size = sizeof ec};
        ck_assert_int_eq(sf_sim_get_energy(a, &ea), SF_OK);
        ck_assert_int_eq(sf_sim_get_energy(c, &ec), SF_OK);
        ck_assert(ea.pressure_work == ec.pressure_work);
        sf_sim_free(c);
    }
    ck_assert(!a->press_vol || mode == 0); /* the loads stopped being alike, or ended */
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}
END_TEST

/* In mode intact after the first breaks, while few triangles are unloaded, the work is
 * the volume's change less what the unloaded triangles swept (press_mixed): it agrees
 * with the swept volumes of the loaded ones (the same run with vol_c removed) to
 * rounding at every call, through the first few hundred breaks and on into the swept
 * volumes; the trajectories are the same bits; at the end a triangle is loaded just when
 * its three springs were intact at the last evaluation. One and two threads. */
/* The default options with pressure P0 in the given mode, dashpots zeta, threads. */
static sf_sim_options pressure_options(int mode, double p0, double zeta, int threads)
{
    sf_sim_options o;
    ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
    o.pressure_mode = mode;
    o.p0 = p0;
    o.zeta = zeta;
    o.threads = threads;
    return o;
}

START_TEST(pressure_work_intact_after_breaks)
{
    sf_mesh_t *m = mesh_n(2000, 67);
    const sf_sim_options o = pressure_options(SF_PRESSURE_INTACT, 0.1, 0.0, 1 + _i);
    sf_sim_t *a = NULL, *b = NULL;
    ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
    ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    free(b->vol_c);
    b->vol_c = NULL;
    int mixed_calls = 0;
    size_t most_mixed = 0;
    while (4 * sf_sim_n_broken(a) <= 2 * (size_t)a->nt) {
        const size_t before = sf_sim_n_broken(a);
        ck_assert_int_eq(sf_sim_step(a, 4), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, 4), SF_OK);
        sf_sim_energy ea = {.struct_size = sizeof ea}, eb = {.struct_size = sizeof eb};
        ck_assert_int_eq(sf_sim_get_energy(a, &ea), SF_OK);
        ck_assert_int_eq(sf_sim_get_energy(b, &eb), SF_OK);
        ck_assert_double_eq_tol(ea.pressure_work, eb.pressure_work, 1e-11 * eb.pressure_work);
        ck_assert(memcmp(sf_sim_positions(a, NULL), sf_sim_positions(b, NULL), 24 * a->n) == 0);
        if (a->press_mixed && sf_sim_n_broken(a) > 0) {
            mixed_calls++;
            most_mixed = sf_sim_n_broken(a);
            if (mixed_calls == 2) { /* an evaluation with no step: the volume of all */
                double *x = malloc(24 * (size_t)a->n);
                ck_assert_ptr_nonnull(x);
                memcpy(x, sf_sim_positions(a, NULL), 24 * (size_t)a->n);
                ck_assert_int_eq(sf_sim_set_positions(a, x, a->n), SF_OK);
                ck_assert_int_eq(sf_sim_set_positions(b, x, b->n), SF_OK);
                free(x);
            }
        }
        /* the last step's rule, with its count between these two */
        if (4 * sf_sim_n_broken(a) <= a->nt) ck_assert(a->press_vol);
        if (4 * before > a->nt) ck_assert(!a->press_vol);
    }
    ck_assert_int_ge(mixed_calls, 3);
    ck_assert_uint_ge(most_mixed, 400); /* of the 999 the rule allows */
    /* loaded at the last evaluation: its three springs intact then (the last step's
     * breaks came after it) */
    const size_t nb = sf_sim_n_broken(a);
    sf_sim_break *log = malloc(sizeof *log * nb);
    uint8_t *was_intact = malloc(a->ne);
    ck_assert(log && was_intact);
    size_t n_log = 0;
    ck_assert_int_eq(sf_sim_copy_breaks(a, log, nb, &n_log), SF_OK);
    ck_assert_uint_eq(n_log, nb);
    for (uint32_t q = 0; q < a->ne; q++) was_intact[q] = SF_SK(a, q) > 0;
    for (size_t k = 0; k < nb; k++)
        if (log[k].step == sf_sim_steps(a)) was_intact[a->int_of[log[k].spring]] = 1;
    for (uint32_t t = 0; t < a->nt; t++) {
        const uint32_t *q = a->tri_sp + 3 * (size_t)t;
        ck_assert_int_eq(a->tri_on[t], was_intact[q[0]] && was_intact[q[1]] && was_intact[q[2]]);
    }
    free(was_intact);
    free(log);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}
END_TEST

/* Two simulations in bitwise the same state: positions, velocities, broken springs, the
 * ledger. */
static void assert_same_state(sf_sim_t *a, sf_sim_t *b)
{
    ck_assert(memcmp(sf_sim_positions(a, NULL), sf_sim_positions(b, NULL), 24 * a->n) == 0);
    ck_assert(memcmp(sf_sim_velocities(a, NULL), sf_sim_velocities(b, NULL), 24 * a->n) == 0);
    ck_assert_uint_eq(sf_sim_n_broken(a), sf_sim_n_broken(b));
    sf_sim_energy ea = {.struct_size = sizeof ea}, eb = {.struct_size = sizeof eb};
    ck_assert_int_eq(sf_sim_get_energy(a, &ea), SF_OK);
    ck_assert_int_eq(sf_sim_get_energy(b, &eb), SF_OK);
    ck_assert(memcmp(&ea, &eb, sizeof ea) == 0);
}

/* Once a pulse has ended no triangle is loaded: the steps skip the triangles and fuse
 * their kick (and drift ahead) as without pressure. Bitwise the unfused steps
 * (fuse_unloaded = 0): positions, velocities, broken springs, the ledger; springs break
 * during the pulse and after it; one and two threads, with and without dashpots; the
 * steps after the pulse are the fused ones (fused_steps). */
START_TEST(pulse_ended_fuses)
{
    sf_mesh_t *m = mesh_n(3000, 71);
    const double zeta = (_i >> 1) ? 0.5 : 0.0;
    sf_sim_options o = pressure_options(SF_PRESSURE_PULSE, 0.1, zeta, 1 + (_i & 1));
    o.pulse_duration = 0.6; /* the springs start breaking at about 0.45 */
    sf_sim_t *a = NULL, *b = NULL;
    ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
    ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    b->fuse_unloaded = 0;
    size_t broken_at_end = 0;
    uint64_t steps_at_end = 0;
    for (int call = 0; call < 10; call++) {
        ck_assert_int_eq(sf_sim_step(a, 60), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, 60), SF_OK);
        assert_same_state(a, b);
        if (!steps_at_end && a->press_none) {
            broken_at_end = sf_sim_n_broken(a);
            steps_at_end = sf_sim_steps(a);
        }
    }
    ck_assert(a->press_none);
    /* a fused its steps after the pulse (all but the first and each call's last) where
     * its kernels can (dashpots with threads need the ghosts: AVX2), b never */
    ck_assert_uint_eq(b->fused_steps, 0);
    if (!a->c || a->nblocks == 1 || a->ghosts)
        ck_assert_uint_gt(a->fused_steps, (sf_sim_steps(a) - steps_at_end) / 2);
    ck_assert_uint_le(a->fused_steps, sf_sim_steps(a) - steps_at_end + 60);
    ck_assert_uint_gt(broken_at_end, 0);                  /* breaks in the pulse, */
    ck_assert_uint_gt(sf_sim_n_broken(a), broken_at_end); /* and after it */
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}
END_TEST

/* Steps whose kick waits for all forces (pressure, viscous damping, the wall) do the
 * next step's first half kick and drift in their kick pass (block_kick_ahead): bitwise
 * the separate passes (kick_ahead = 0): positions, velocities, broken springs, the
 * ledger, with springs breaking (their endpoints drift after the breaks); one and two
 * threads, with and without dashpots; every step of a call but its last drifts ahead. */
START_TEST(kick_ahead_same_bits)
{
    sf_mesh_t *m = mesh_n(3000, 73);
    const int kind = _i >> 2;
    sf_sim_options o = pressure_options(SF_PRESSURE_INTACT, 0.1, (_i >> 1 & 1) ? 0.5 : 0.0,
                                        1 + (_i & 1));
    if (kind > 0) { /* impact instead: viscous damping, or the wall */
        o.p0 = 0;
        o.v0 = 0.1;
        if (kind == 1) o.gamma = 0.05;
        else { o.wall = 1; o.wall_speed = 0.1; }
    }
    sf_sim_t *a = NULL, *b = NULL;
    ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
    ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    b->kick_ahead = 0;
    const int calls = 8, steps = 80;
    for (int call = 0; call < calls; call++) {
        ck_assert_int_eq(sf_sim_step(a, steps), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, steps), SF_OK);
        assert_same_state(a, b);
    }
    ck_assert_uint_gt(sf_sim_n_broken(a), 0);
    ck_assert_uint_eq(a->fused_steps + b->fused_steps, 0);
    ck_assert_uint_eq(a->ahead_steps, (uint64_t)calls * (steps - 1));
    ck_assert_uint_eq(b->ahead_steps, 0);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}
END_TEST

/* The break logs of two simulations, bitwise alike. */
static void assert_same_log(const sf_sim_t *a, const sf_sim_t *b)
{
    const size_t nb = sf_sim_n_broken(a);
    sf_sim_break *la = malloc(sizeof *la * (nb + 1)), *lb = malloc(sizeof *lb * (nb + 1));
    ck_assert(la && lb);
    size_t na = 0, nbb = 0;
    ck_assert_int_eq(sf_sim_copy_breaks(a, la, nb, &na), SF_OK);
    ck_assert_int_eq(sf_sim_copy_breaks(b, lb, nb, &nbb), SF_OK);
    ck_assert_uint_eq(na, nb);
    ck_assert_uint_eq(nbb, nb);
    ck_assert(memcmp(la, lb, sizeof *la * nb) == 0);
    free(la);
    free(lb);
}

/* With threads (and ghosts) each block's thread unloads and drifts its nodes after the
 * breaks of a step that drifts ahead, and thread 0 books them (sf_sim_breaks.c):
 * bitwise the serial way (own_breaks = 0) and one thread: positions, velocities, broken
 * springs, the ledger, the break log; two and three threads, with and without dashpots,
 * with thread 0 doing every block's share (bk_max = 0, as when a block's buffer cannot
 * grow); a slow impact and one that breaks most springs at once. */
START_TEST(own_breaks_same_bits)
{
    sf_mesh_t *m = mesh_n(3000, 79);
    sf_sim_options o;
    ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
    /* 0.1: breaks over many steps; 1: most springs at once (a node's unloads then come
     * from both its incoming and its own candidates) */
    o.v0 = _i >> 3 ? 1.0 : 0.1;
    o.zeta = (_i >> 1 & 1) ? 0.5 : 0.0;
    o.threads = 2 + (_i & 1);
    sf_sim_t *a = NULL, *b = NULL, *c = NULL;
    ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
    ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    o.threads = 1;
    ck_assert_int_eq(sf_sim_create(&c, m, &o), SF_OK);
    b->own_breaks = 0;
    if (_i >> 2 & 1) a->bk_max = 0;
    const int calls = 8, steps = 60;
    for (int call = 0; call < calls; call++) {
        ck_assert_int_eq(sf_sim_step(a, steps), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, steps), SF_OK);
        ck_assert_int_eq(sf_sim_step(c, steps), SF_OK);
        assert_same_state(a, b);
        assert_same_state(a, c);
    }
    ck_assert_uint_gt(sf_sim_n_broken(a), 100);
    assert_same_log(a, b);
    assert_same_log(a, c);
    /* every step of a call but its last drifts ahead */
    if (a->ghosts) ck_assert_uint_eq(a->own_steps, (uint64_t)calls * (steps - 1));
    ck_assert_uint_eq(b->own_steps + c->own_steps, 0);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_sim_free(c);
    sf_mesh_free(m);
}
END_TEST

/* The volume form of the pressure work needs a closed oriented surface: a tetrahedron's
 * four outward faces are one (the work then P0 (V - V0), and the swept volumes' sum to
 * rounding), three of them are not, nor are four faces with one turned inward (both:
 * the swept volumes). */
START_TEST(pressure_volume_needs_closed_surface)
{
    const double x[12] = {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1}, mass[4] = {1, 1, 1, 1};
    const uint32_t sp[12] = {0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3};
    const double k[6] = {1, 1, 1, 1, 1, 1};
    uint32_t tri[12] = {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2};
    for (int f = 0; f < 4; f++) { /* outward winding: (b - a) x (c - a) away from 0 */
        uint32_t *v = tri + 3 * f;
        const double *a = x + 3 * v[0], *b = x + 3 * v[1], *c = x + 3 * v[2];
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                             u[0] * w[1] - u[1] * w[0]};
        if (n[0] * (a[0] + b[0] + c[0]) + n[1] * (a[1] + b[1] + c[1]) +
                n[2] * (a[2] + b[2] + c[2]) < 0) {
            const uint32_t tmp = v[1];
            v[1] = v[2];
            v[2] = tmp;
        }
    }
    for (int variant = 0; variant < 3; variant++) {
        uint32_t tr[12];
        memcpy(tr, tri, sizeof tr);
        if (variant == 2) { /* the last face inward */
            const uint32_t tmp = tr[10];
            tr[10] = tr[11];
            tr[11] = tmp;
        }
        sf_sim_network net = {.struct_size = sizeof net, .n_nodes = 4, .n_springs = 6,
                              .n_triangles = variant == 1 ? 3 : 4, .positions = x,
                              .masses = mass, .springs = sp, .stiffness = k,
                              .triangles = tr};
        sf_sim_options o;
        ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
        o.p0 = 0.01;
        o.pressure_mode = SF_PRESSURE_ALL;
        o.eps_c = 5; /* no break */
        sf_sim_t *s = NULL;
        ck_assert_int_eq(sf_sim_create_network(&s, &net, &o), SF_OK);
        ck_assert_int_eq(s->vol_c != NULL, variant == 0);
        const double v0 = enclosed_volume(s);
        ck_assert_int_eq(sf_sim_step(s, 200), SF_OK);
        sf_sim_energy e = {.struct_size = sizeof e};
        ck_assert_int_eq(sf_sim_get_energy(s, &e), SF_OK);
        if (variant == 0) { /* and the swept volumes' sum: the same to rounding */
            const double dv = o.p0 * (enclosed_volume(s) - v0);
            ck_assert(dv > 0);
            ck_assert_double_eq_tol(e.pressure_work, dv, 1e-10 * dv);
            sf_sim_t *b = NULL;
            ck_assert_int_eq(sf_sim_create_network(&b, &net, &o), SF_OK);
            free(b->vol_c);
            b->vol_c = NULL;
            ck_assert_int_eq(sf_sim_step(b, 200), SF_OK);
            sf_sim_energy eb = {.struct_size = sizeof eb};
            ck_assert_int_eq(sf_sim_get_energy(b, &eb), SF_OK);
            ck_assert_double_eq_tol(e.pressure_work, eb.pressure_work, 1e-11 * dv);
            ck_assert(memcmp(sf_sim_positions(s, NULL), sf_sim_positions(b, NULL), 96) == 0);
            sf_sim_free(b);
        }
        sf_sim_free(s);
    }
}
END_TEST

/* Called from inside a parallel region (nested ones inactive), a two-thread simulation
 * gets a team of one thread, which then takes both blocks through the shared counters
 * (take_block): the same bits as with one thread. */
START_TEST(team_of_one_same_bits)
{
    sf_mesh_t *m = mesh_n(3000, 41);
    sf_sim_t *a = sim_n(m, 1, 0.0), *b = sim_n(m, 2, 0.0);
    ck_assert_int_eq(sf_sim_step(a, 300), SF_OK);
    int rc = -1, team = 0;
    omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
#pragma omp single
    {
#pragma omp parallel num_threads(2)
#pragma omp single
        team = omp_get_num_threads();
        rc = sf_sim_step(b, 300);
    }
    ck_assert_int_eq(team, 1);
    ck_assert_int_eq(rc, SF_OK);
    assert_same_and_free(a, b, m);
}
END_TEST

/* The far-end prefetches (on from SF__PREFETCH_NODES nodes) read the spring ends ahead
 * within the arrays (run under ASan in CI) and change no bit: forced on (two lanes, all
 * four) for a small network, undamped and damped, one and two threads. */
START_TEST(prefetch_same_bits)
{
    const double zeta = (_i & 2) ? 0.5 : 0.0;
    const uint32_t T = 1 + (uint32_t)(_i & 1);
    sf_mesh_t *m = mesh_n(3000, 43);
    sf_sim_t *a = sim_n(m, T, zeta), *b = sim_n(m, T, zeta);
    ck_assert(!a->prefetch);
    b->prefetch = 1 + (_i >> 2);
    ck_assert_int_eq(sf_sim_step(a, 300), SF_OK);
    ck_assert_int_eq(sf_sim_step(b, 300), SF_OK);
    assert_same_and_free(a, b, m);
}
END_TEST

/* The SIMD kernels give the bits of the scalar loops: simd lowered from what the build
 * chose (1: AVX2) to 0 (scalar) in a one-thread run (with threads the scalar loops
 * need the second position buffer, which a build with ghosts does not make: the
 * scalar-only CI build runs them with threads), against the kernels with one and two
 * threads, fused kick with the drift ahead, undamped and damped, with the default
 * kick chunks (two per block at most here) and with chunks of 8 springs (_i 4-7: a
 * kick after almost every row); and with pressure (_i >= 8: the AVX2 triangles, on
 * one thread in pressure_scatter, on two in pressure_tris; modes ALL and INTACT). */
START_TEST(kernels_same_bits)
{
    const double zeta = (_i & 2) ? 0.5 : 0.0;
    const uint32_t T = 1 + (uint32_t)(_i & 1);
    const int pressure = _i >= 8;
    /* with pressure an odd node count: 2 n - 4 triangles, not a multiple of four, so
     * the scalar loop does the last two after the AVX2 ones (tri_pressure4) */
    sf_mesh_t *m = mesh_n(pressure ? 3001 : 3000, 47);
    sf_sim_t *a = NULL, *b = NULL;
    if (pressure) {
        sf_sim_options o;
        ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
        o.p0 = 0.1; /* membrane strain 0.05: it breaks */
        o.pressure_mode = (_i & 4) ? SF_PRESSURE_INTACT : SF_PRESSURE_ALL;
        o.zeta = zeta;
        o.threads = 1;
        ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
        o.threads = T;
        ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    } else {
        a = sim_n(m, 1, zeta);
        b = sim_n(m, T, zeta);
    }
    if (!b->simd) { /* no AVX2 on this CPU: nothing to compare */
        sf_sim_free(a);
        sf_sim_free(b);
        sf_mesh_free(m);
        return;
    }
    a->simd = 0; /* as on a CPU without AVX2: the scalar loops */
    if (_i >= 4 && !pressure) b->kick_chunk = 8;
    ck_assert_int_eq(sf_sim_step(a, 300), SF_OK);
    ck_assert_int_eq(sf_sim_step(b, 300), SF_OK);
    ck_assert(memcmp(sf_sim_velocities(a, NULL), sf_sim_velocities(b, NULL), 24 * a->n) == 0);
    if (pressure) { /* the work by chunks of triangles: scalar and AVX2, 1 and 2 threads */
        sf_sim_energy ea = {.struct_size = sizeof ea}, eb = {.struct_size = sizeof eb};
        ck_assert_int_eq(sf_sim_get_energy(a, &ea), SF_OK);
        ck_assert_int_eq(sf_sim_get_energy(b, &eb), SF_OK);
        ck_assert(ea.pressure_work != 0 && ea.pressure_work == eb.pressure_work);
    }
    assert_same_and_free(a, b, m);
}
END_TEST

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* sf__sort_u64 against qsort: keys with all 64 bits random, with equal high bits (the
 * skipped digits), with repeats, and the empty and one-key cases. */
START_TEST(sort_u64_matches_qsort)
{
    enum { N = 5000 };
    uint64_t *a = malloc(sizeof *a * N), *b = malloc(sizeof *b * N), r = 12345;
    ck_assert(a && b);
    const size_t sizes[] = {0, 1, 2, 37, N};
    for (size_t z = 0; z < sizeof sizes / sizeof *sizes; z++) {
        const size_t n = sizes[z];
        for (size_t k = 0; k < n; k++) {
            r = r * 6364136223846793005ULL + 1442695040888963407ULL;
            a[k] = _i == 0 ? r : _i == 1 ? (r >> 40) | 7ULL << 32 : (r >> 60);
            b[k] = a[k];
        }
        ck_assert_int_eq(sf__sort_u64(a, n), SF_OK);
        if (n) qsort(b, n, sizeof *b, cmp_u64);
        ck_assert(n == 0 || memcmp(a, b, sizeof *a * n) == 0);
    }
    free(a);
    free(b);
}
END_TEST

/* The balance checks come after 8, 16 and 32 steps, then every 50. */
START_TEST(balance_windows_grow)
{
    sf_mesh_t *m = mesh_n(3000, 37);
    sf_sim_t *s = sim_n(m, 2, 0.0);
    const uint32_t expect[5] = {SF__BALANCE_FIRST, 16, 32, SF__BALANCE_EVERY, SF__BALANCE_EVERY};
    for (int w = 0; w < 4; w++) {
        ck_assert_uint_eq(s->balance_window, expect[w]);
        for (uint32_t k = 0; k < expect[w]; k++) {
            ck_assert_uint_eq(s->balance_window, expect[w]); /* no check before the window ends */
            sf__sim_balance(s);
        }
        ck_assert_uint_eq(s->balance_window, expect[w + 1]);
    }
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

/* A window of the steady balance: each step's busy times b0, b1 (seconds). */
static void balance_window(sf_sim_t *s, double b0, double b1)
{
    for (int k = 0; k < SF__BALANCE_EVERY; k++) {
        s->blk[0].busy = b0;
        s->blk[1].busy = b1;
        sf__sim_balance(s);
    }
}

/* A block whose thread took twice as long per spring gets fewer springs: halfway from
 * the equal split (1/2 of the springs) to the split the speeds ask for (1/3); and only
 * when the imbalance costs more than a re-partition. */
START_TEST(balance_follows_speeds)
{
    sf_mesh_t *m = mesh_n(3000, 37);
    sf_sim_t *s = sim_n(m, 2, 0.0);
    ck_assert_uint_eq(s->balance_window, SF__BALANCE_FIRST);
    s->balance_window = SF__BALANCE_EVERY; /* the steady window (after the first ones) */
    const double ne = (double)s->ne;
    ck_assert_double_eq_tol((double)s->row[s->blk[1].lo], 0.5 * ne, 0.01 * ne);
    for (int k = 0; k < SF__BALANCE_EVERY; k++) {
        const double w0 = (double)s->row[s->blk[0].hi], w1 = ne - w0;
        s->blk[0].busy = 2e-9 * w0; /* 2 ns per spring */
        s->blk[1].busy = 1e-9 * w1;
        sf__sim_balance(s);
    }
    ck_assert_double_eq_tol((double)s->row[s->blk[1].lo], 5.0 / 12.0 * ne, 0.01 * ne);
    ck_assert(s->blk[0].busy == 0 && s->blk[1].busy == 0);
    assert_partition_consistent(s);
    /* balanced (both blocks took the same time): no move */
    const uint32_t lo1 = s->blk[1].lo;
    for (int k = 0; k < SF__BALANCE_EVERY; k++) {
        s->blk[0].busy = s->blk[1].busy = 1e-4;
        sf__sim_balance(s);
    }
    ck_assert_uint_eq(s->blk[1].lo, lo1);
    /* one block half again as slow as the other: no move while the waits it caused
     * since the last move are worth less than the last re-partition took (a window's
     * are worth an eighth of it), nor while the slow block changes; a move once they
     * are worth more */
    const double cost = s->part_cost;
    ck_assert(cost > 0);
    for (int w = 0; w < 20; w++)
        balance_window(s, (w & 1) ? cost : 1.5 * cost, (w & 1) ? 1.5 * cost : cost);
    ck_assert_uint_eq(s->blk[1].lo, lo1);
    for (int w = 0; w < 7; w++) balance_window(s, cost, 1.5 * cost);
    ck_assert_uint_eq(s->blk[1].lo, lo1);
    for (int w = 0; w < 2; w++) balance_window(s, cost, 1.5 * cost);
    ck_assert_uint_gt(s->blk[1].lo, lo1); /* fewer springs for block 1 */
    assert_partition_consistent(s);
    /* worth more in one window: a move at once */
    const uint32_t lo2 = s->blk[1].lo;
    balance_window(s, 150 * s->part_cost, 100 * s->part_cost);
    ck_assert_uint_lt(s->blk[1].lo, lo2);
    assert_partition_consistent(s);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

/* A break log that could not grow (s->oom, set where an allocation failed) ends the
 * steps at the next one that did not drift ahead, also in a long undamped call whose
 * steps all drift ahead: the call fails after one more step (1 and 2 threads), and the
 * state goes on. */
START_TEST(full_break_log_stops_within_a_step)
{
    sf_mesh_t *m = mesh_n(1500, 47);
    sf_sim_t *s = sim_n(m, 1 + (uint32_t)_i, 0.0);
    ck_assert_int_eq(sf_sim_step(s, 10), SF_OK);
    s->oom = 1;
    ck_assert_int_eq(sf_sim_step(s, 100), SF_ENOMEM);
    ck_assert_uint_eq(sf_sim_steps(s), 11);
    ck_assert_ptr_nonnull(strstr(sf_sim_errmsg(s), "break log"));
    ck_assert_int_eq(sf_sim_step(s, 10), SF_OK);
    ck_assert_uint_eq(sf_sim_steps(s), 21);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST


/* A new empty file's path under $TMPDIR (or /tmp) in path[size]. */

/* Spring q joins nodes a and b. */
static void assert_joins(const sf_sim_t *s, uint32_t q, uint32_t a, uint32_t b)
{
    ck_assert_uint_lt(q, s->ne);
    ck_assert_uint_eq(SF_SI(s, q), a < b ? a : b);
    ck_assert_uint_eq(s->sp[q].j, a < b ? b : a);
}

/* A compaction now (sf_sim_compact.c; between calls, as between steps, nothing is
 * pending), then: the rows hold the intact springs in (i, j) order, the tail the broken
 * ones as broken records (k = 0, lcrit = +inf, in-place ends); every id held elsewhere
 * names the same spring as before: int_of, the triangles' springs, the hinges',
 * per-spring arrays that follow their spring; the balance window starts anew. */
static void assert_springs_consistent(const sf_sim_t *s);
static void compact_and_check(sf_sim_t *s)
{
    const int moves = s->n_broken > s->ne - s->row[s->n];
    ck_assert_int_eq(sf__sim_compact(s), SF_OK);
    if (moves) { /* and a new balance window: the busy times were for other springs */
        ck_assert_uint_eq(s->balance_steps, 0);
        for (int b = 0; b < s->nblocks; b++) ck_assert(s->blk[b].busy == 0);
    }
    ck_assert_uint_eq(s->ne - s->row[s->n], s->n_broken); /* all broken ones in the tail */
    assert_springs_consistent(s);
}

/* At any time between calls: the rows hold springs in (i, j) order, the tail broken
 * ones as broken records (k = 0, lcrit = +inf, in-place ends); every id held elsewhere
 * names the spring it should (int_of, the triangles', the hinges'); the partition and
 * its ghosts fit the rows. */
static void assert_springs_consistent(const sf_sim_t *s)
{
    const uint32_t active = s->row[s->n];
    ck_assert_uint_eq(s->row[0], 0);
    for (uint32_t i = 0; i < s->n; i++) {
        ck_assert_uint_le(s->row[i], s->row[i + 1]);
        for (uint32_t q = s->row[i]; q < s->row[i + 1]; q++) {
            ck_assert_uint_eq(SF_SI(s, q), i);
            ck_assert_uint_gt(s->sp[q].j, q > s->row[i] ? s->sp[q - 1].j : i);
        }
    }
    for (uint32_t q = 0; q < s->ne; q++) {
        const int broken = s->broken[s->sp[q].ext];
        if (q >= active) ck_assert(broken);
        ck_assert_uint_eq(s->int_of[s->sp[q].ext], q);
        if (s->sp_on) ck_assert_int_eq(s->sp_on[q], !broken);
        if (!broken) continue;
        ck_assert(SF_SK(s, q) == 0 && SF_SLC(s, q) == INFINITY);
        if (s->c) ck_assert(s->c[q] == 0);
        if (q < active) continue; /* in the rows: a cross spring's far end may be a ghost */
        ck_assert_uint_lt(SF_SI(s, q), s->sp[q].j); /* in-place ends, i < j */
        ck_assert_uint_eq(s->sg[q >> 2].e4[2 * (q & 3) + 1], 4 * s->sp[q].j);
    }
    for (uint32_t t = 0; t < s->nt; t++)
        for (int e = 0; e < 3; e++)
            assert_joins(s, s->tri_sp[3 * t + e], s->tri[3 * t + e], s->tri[3 * t + (e + 1) % 3]);
    for (uint32_t h = 0; h < s->nh; h++) {
        assert_joins(s, s->hs[h], s->hv[4 * h], s->hv[4 * h + 1]);
        ck_assert_uint_eq(s->hinge_of[s->hs[h]], h);
        for (int w = 0; w < 2; w++) {
            const uint32_t t = s->sp_tri[2 * s->hs[h] + w], *T = s->tri + 3 * t;
            ck_assert_uint_lt(t, s->nt);
            for (int v = 0; v < 2; v++) {
                const uint32_t a = s->hv[4 * h + v];
                ck_assert(T[0] == a || T[1] == a || T[2] == a);
            }
        }
    }
    assert_partition_consistent(s);
    if (s->ghosts) assert_ghosts_consistent(s);
}

/* The broken springs leave the rows without changing a bit: runs that compact when
 * due (compact_min 1: the share of the rows' springs alone decides; with threads the
 * blocks' threads move their springs) and between every other call against runs that
 * never do, one, two and three threads, undamped and damped, plain, with hinges
 * (bending, the combined criterion), with pressure on the intact triangles; the
 * invariants after each call, also with a re-partition in between. */
START_TEST(compaction_same_bits)
{
    const uint32_t T = _i < 12 ? 1 + (uint32_t)(_i & 1) : 3;
    const double zeta = (_i & 2) ? 0.5 : 0.0;
    const int variant = (_i % 12) >> 2; /* 0 plain, 1 bending, 2 pressure */
    sf_mesh_t *m = mesh_n(2000, 53);
    sf_sim_options o;
    ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
    o.v0 = variant == 2 ? 0.0 : 0.06;
    o.zeta = zeta;
    o.threads = T;
    o.threshold_rule = SF_THRESHOLD_UNIFORM;
    if (variant == 1) {
        o.bending = 1;
        o.thickness = 0.05;
        o.theta_c = 0.05;
    }
    if (variant == 2) {
        o.p0 = 0.1; /* membrane strain 0.05: it breaks */
        o.pressure_mode = SF_PRESSURE_INTACT;
    }
    sf_sim_t *a = NULL, *b = NULL;
    ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
    ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    a->compact_min = UINT32_MAX;
    b->compact_min = 1;
    uint64_t rng = 777;
    int due_seen = 0; /* a compaction before any of ours */
    for (int call = 0; call < 10; call++) {
        ck_assert_int_eq(sf_sim_step(a, 60), SF_OK);
        ck_assert_int_eq(sf_sim_step(b, 60), SF_OK);
        ck_assert_uint_eq(a->row[a->n], a->ne);
        due_seen |= b->row[b->n] < b->ne;
        assert_springs_consistent(b); /* as the steps' compactions (by block) left it */
        if (call & 1) compact_and_check(b); /* also between the due ones */
        if (call == 4 && T > 1) random_partition(b, &rng);
    }
    ck_assert(due_seen);
    compact_and_check(b);
    sf_sim_energy ea = {.struct_size = sizeof ea}, eb = {.struct_size = sizeof eb};
    ck_assert_int_eq(sf_sim_get_energy(a, &ea), SF_OK);
    ck_assert_int_eq(sf_sim_get_energy(b, &eb), SF_OK);
    ck_assert(memcmp(&ea, &eb, sizeof ea) == 0);
    ck_assert(memcmp(sf_sim_velocities(a, NULL), sf_sim_velocities(b, NULL), 24 * a->n) == 0);
    const size_t nl = sf_sim_n_broken(a);
    sf_sim_break *la = calloc(nl + 1, sizeof *la), *lb = calloc(nl + 1, sizeof *lb);
    size_t ka = 0, kb = 0;
    ck_assert_int_eq(sf_sim_copy_breaks(a, la, nl + 1, &ka), SF_OK);
    ck_assert_int_eq(sf_sim_copy_breaks(b, lb, nl + 1, &kb), SF_OK);
    ck_assert_uint_eq(ka, kb);
    ck_assert(memcmp(la, lb, sizeof *la * ka) == 0);
    free(la);
    free(lb);
    assert_same_and_free(a, b, m);
}
END_TEST

/* A checkpoint of a compacted state resumes bitwise (the loaded one has its broken
 * springs in the rows until it compacts), also against a run that never compacts. */
START_TEST(compaction_checkpoint_resumes)
{
    sf_mesh_t *m = mesh_n(2000, 59);
    sf_sim_t *a = sim_n(m, 1 + (uint32_t)_i, 0.0), *c = sim_n(m, 1 + (uint32_t)_i, 0.0);
    a->compact_min = 1;
    c->compact_min = UINT32_MAX;
    ck_assert_int_eq(sf_sim_step(a, 300), SF_OK);
    ck_assert_int_eq(sf_sim_step(c, 300), SF_OK);
    ck_assert_uint_lt(a->row[a->n], a->ne); /* it compacted when due */
    compact_and_check(a);
    sf_sim_t *b = saved_and_loaded(a);
    ck_assert_uint_eq(b->row[b->n], b->ne);
    b->compact_min = 1;
    ck_assert_int_eq(sf_sim_step(a, 200), SF_OK);
    ck_assert_int_eq(sf_sim_step(b, 200), SF_OK);
    ck_assert_int_eq(sf_sim_step(c, 200), SF_OK);
    ck_assert_uint_lt(b->row[b->n], b->ne);
    compact_and_check(b);
    ck_assert(memcmp(sf_sim_positions(a, NULL), sf_sim_positions(c, NULL), 24 * a->n) == 0);
    sf_sim_free(c);
    ck_assert(memcmp(sf_sim_velocities(a, NULL), sf_sim_velocities(b, NULL), 24 * a->n) == 0);
    assert_same_and_free(a, b, m);
}
END_TEST

/* One threshold for all (the common rule, the default) is stored once, per-spring ones
 * (a uniform band) per spring; a checkpoint of a common one loads as common. */
START_TEST(common_threshold_stored_once)
{
    sf_mesh_t *m = mesh_n(1000, 61);
    sf_sim_options o;
    ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
    o.v0 = 0.05;
    sf_sim_t *a = NULL, *b = NULL, *c = NULL;
    ck_assert_int_eq(sf_sim_create(&a, m, &o), SF_OK);
    ck_assert_ptr_null(a->eps_th);
    ck_assert(a->eps_common == o.eps_c);
    o.threshold_rule = SF_THRESHOLD_UNIFORM;
    ck_assert_int_eq(sf_sim_create(&b, m, &o), SF_OK);
    ck_assert_ptr_nonnull(b->eps_th);
    ck_assert_uint_eq(sf_sim_memory_bytes(b) - sf_sim_memory_bytes(a), 8 * (size_t)a->ne);
    char path[512];
    temp_file(path, sizeof path);
    ck_assert_int_eq(sf_sim_step(a, 50), SF_OK);
    ck_assert_int_eq(sf_sim_save(a, path), SF_OK);
    ck_assert_int_eq(sf_sim_load(&c, path), SF_OK);
    unlink(path);
    ck_assert_ptr_null(c->eps_th);
    ck_assert(c->eps_common == o.eps_c);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_sim_free(c);
    sf_mesh_free(m);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("internal");
    TCase *c = tcase_create("partition");
    tcase_set_timeout(c, 120);
    tcase_add_loop_test(c, any_partition_same_bits, 0, 4);
    tcase_add_loop_test(c, pressure_triangles_by_block, 0, 6);
    tcase_add_loop_test(c, pressure_work_from_volume, 0, 6);
    tcase_add_loop_test(c, pressure_work_intact_after_breaks, 0, 2);
    tcase_add_loop_test(c, pulse_ended_fuses, 0, 4);
    tcase_add_loop_test(c, kick_ahead_same_bits, 0, 12);
    tcase_add_loop_test(c, own_breaks_same_bits, 0, 16);
    tcase_add_test(c, pressure_volume_needs_closed_surface);
    tcase_add_test(c, balance_follows_speeds);
    tcase_add_test(c, balance_windows_grow);
    tcase_add_loop_test(c, sort_u64_matches_qsort, 0, 3);
    tcase_add_test(c, team_of_one_same_bits);
    tcase_add_loop_test(c, prefetch_same_bits, 0, 8);
    tcase_add_loop_test(c, kernels_same_bits, 0, 16);
    tcase_add_loop_test(c, full_break_log_stops_within_a_step, 0, 2);
    tcase_add_loop_test(c, compaction_same_bits, 0, 16);
    tcase_add_loop_test(c, compaction_checkpoint_resumes, 0, 2);
    tcase_add_test(c, common_threshold_stored_once);
    suite_add_tcase(su, c);
    SRunner *r = srunner_create(su);
    srunner_run_all(r, CK_NORMAL);
    const int failed = srunner_ntests_failed(r);
    srunner_free(r);
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
