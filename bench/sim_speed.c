/* The spring step of sf_sim against a plain scalar velocity-Verlet loop on the same
 * network (perf-anchors 5.2 "scatter+int": springs in row order, forces scattered),
 * interleaved in one process so that both see the same machine load.
 *
 * usage: sim_speed N STEPS REPS THREADS V0
 * One JSON line: ns per spring per step of ours and of the plain loop (median and best
 * of REPS), their ratio, and whether the final positions are bitwise equal (they must
 * be: the library sums each node's forces in the same order as the plain loop; with
 * V0 large enough to break springs the plain loop, which never breaks, diverges). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "shellfrag.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU time of the process: on a shared machine the wall clock also counts the time
 * other jobs hold the core; with one thread this is the time we ran. */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct plain {
    size_t n, ne;
    uint32_t *i, *j;    /* springs sorted by (i, j), i < j */
    double *k, *l0;
    double *x, *v, *f, *inv_m;
    double dt;
} plain;

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static void plain_forces(plain *p)
{
    memset(p->f, 0, sizeof *p->f * 3 * p->n);
    for (size_t q = 0; q < p->ne; q++) {
        const uint32_t i = p->i[q], j = p->j[q];
        const double dx = p->x[3 * j] - p->x[3 * i], dy = p->x[3 * j + 1] - p->x[3 * i + 1],
                     dz = p->x[3 * j + 2] - p->x[3 * i + 2];
        const double r = sqrt(dx * dx + dy * dy + dz * dz);
        const double g = p->k[q] * (r - p->l0[q]) / r;
        p->f[3 * i] += g * dx; p->f[3 * i + 1] += g * dy; p->f[3 * i + 2] += g * dz;
        p->f[3 * j] -= g * dx; p->f[3 * j + 1] -= g * dy; p->f[3 * j + 2] -= g * dz;
    }
}

static void plain_steps(plain *p, uint64_t steps)
{
    const double h = 0.5 * p->dt;
    for (uint64_t t = 0; t < steps; t++) {
        for (size_t a = 0; a < 3 * p->n; a++) {
            p->v[a] += h * p->inv_m[a / 3] * p->f[a];
            p->x[a] += p->dt * p->v[a];
        }
        plain_forces(p);
        for (size_t a = 0; a < 3 * p->n; a++) p->v[a] += h * p->inv_m[a / 3] * p->f[a];
    }
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: sim_speed N STEPS REPS THREADS V0\n");
        return 2;
    }
    const uint32_t N = (uint32_t)strtoul(argv[1], NULL, 10);
    const uint64_t K = strtoull(argv[2], NULL, 10);
    const int R = atoi(argv[3]);
    const uint32_t T = (uint32_t)strtoul(argv[4], NULL, 10);
    const double v0 = strtod(argv[5], NULL);
    if (N < 100 || K < 1 || R < 1 || R > 100) {
        fprintf(stderr, "sim_speed: need N >= 100, STEPS >= 1, 1 <= REPS <= 100\n");
        return 2;
    }
    sf_mesh_options mo;
    sf_mesh_t *m = NULL;
    int rc = SF_MESH_OPTIONS_DEFAULT(&mo);
    mo.n_points = N;
    mo.seed = 1;
    if (rc || (rc = sf_mesh_create(&m, &mo))) {
        fprintf(stderr, "sim_speed: %s: %s\n", sf_strerror(rc), sf_last_error());
        return 1;
    }
    sf_sim_options o;
    if ((rc = SF_SIM_OPTIONS_DEFAULT(&o))) return 1;
    o.zeta = 0;
    o.v0 = v0;
    o.threads = T;
    sf_sim_t *s = NULL;
    if ((rc = sf_sim_create(&s, m, &o))) {
        fprintf(stderr, "sim_speed: %s: %s\n", sf_strerror(rc), sf_last_error());
        return 1;
    }
    /* the plain loop on the simulation's own network (stiffness recovered from the
     * mesh as the library computes it: uniform cross-section k = E h wbar / l0) */
    size_t n, ne;
    const uint32_t *sp = sf_mesh_springs(m, &ne);
    const double *l0 = sf_mesh_spring_lengths(m, NULL), *w = sf_mesh_spring_dual_lengths(m, NULL);
    const double *x0 = sf_mesh_vertices(m, &n), *mass = sf_sim_masses(s, NULL);
    double *v0s = malloc(sizeof *v0s * 3 * n);
    uint64_t *key = malloc(sizeof *key * 2 * ne);
    plain p = {.n = n, .ne = ne, .dt = sf_sim_dt(s)};
    p.i = malloc(sizeof *p.i * ne); p.j = malloc(sizeof *p.j * ne);
    p.k = malloc(sizeof *p.k * ne); p.l0 = malloc(sizeof *p.l0 * ne);
    p.x = malloc(sizeof *p.x * 3 * n); p.v = malloc(sizeof *p.v * 3 * n);
    p.f = malloc(sizeof *p.f * 3 * n); p.inv_m = malloc(sizeof *p.inv_m * n);
    if (!v0s || !key || !p.i || !p.j || !p.k || !p.l0 || !p.x || !p.v || !p.f || !p.inv_m) return 1;
    memcpy(v0s, sf_sim_velocities(s, NULL), sizeof *v0s * 3 * n);
    double wbar = 0;
    for (size_t e = 0; e < ne; e++) wbar += w[e];
    wbar /= (double)ne;
    for (size_t e = 0; e < ne; e++) {
        uint32_t a = sp[2 * e], b = sp[2 * e + 1];
        key[2 * e] = ((uint64_t)(a < b ? a : b) << 32) | (a < b ? b : a);
        key[2 * e + 1] = e;
    }
    qsort(key, ne, 2 * sizeof *key, cmp_u64);
    for (size_t q = 0; q < ne; q++) {
        size_t e = key[2 * q + 1];
        p.i[q] = (uint32_t)(key[2 * q] >> 32);
        p.j[q] = (uint32_t)key[2 * q];
        p.k[q] = o.young * o.thickness * wbar / l0[e];
        p.l0[q] = l0[e];
    }
    for (size_t i = 0; i < n; i++) p.inv_m[i] = 1.0 / mass[i];
    double *t_ours = malloc(sizeof(double) * (size_t)R), *t_plain = malloc(sizeof(double) * (size_t)R);
    double *c_ours = malloc(sizeof(double) * (size_t)R), *c_plain = malloc(sizeof(double) * (size_t)R);
    int same = 1;
    for (int r = 0; r < R; r++) {
        sf_sim_t *c = NULL;
        if ((rc = sf_sim_create(&c, m, &o))) return 1;
        double t0 = now(), c0 = cpu_now();
        if ((rc = sf_sim_step(c, K))) {
            fprintf(stderr, "sim_speed: %s: %s\n", sf_strerror(rc), sf_sim_errmsg(c));
            return 1;
        }
        t_ours[r] = now() - t0;
        c_ours[r] = cpu_now() - c0;
        memcpy(p.x, x0, sizeof *p.x * 3 * n);
        memcpy(p.v, v0s, sizeof *p.v * 3 * n);
        plain_forces(&p);
        t0 = now();
        c0 = cpu_now();
        plain_steps(&p, K);
        t_plain[r] = now() - t0;
        c_plain[r] = cpu_now() - c0;
        same = same && memcmp(p.x, sf_sim_positions(c, NULL), sizeof *p.x * 3 * n) == 0;
        if (r == R - 1)
            printf("{\"nodes\":%zu,\"springs\":%zu,\"steps\":%llu,\"threads\":%u,\"v0\":%g,"
                   "\"broken\":%zu,",
                   n, ne, (unsigned long long)K, T, v0, sf_sim_n_broken(c));
        sf_sim_free(c);
    }
    const double scale = 1e9 / ((double)K * (double)ne);
    double best_o = t_ours[0], best_p = t_plain[0];
    for (int r = 0; r < R; r++) {
        if (t_ours[r] < best_o) best_o = t_ours[r];
        if (t_plain[r] < best_p) best_p = t_plain[r];
    }
    qsort(t_ours, (size_t)R, sizeof(double), cmp_d);
    qsort(t_plain, (size_t)R, sizeof(double), cmp_d);
    qsort(c_ours, (size_t)R, sizeof(double), cmp_d);
    qsort(c_plain, (size_t)R, sizeof(double), cmp_d);
    printf("\"ours_ns_median\":%.3f,\"ours_ns_best\":%.3f,\"plain_ns_median\":%.3f,"
           "\"plain_ns_best\":%.3f,\"plain_over_ours\":%.2f,\"ours_cpu_ns_median\":%.3f,"
           "\"plain_cpu_ns_median\":%.3f,\"bitwise_equal\":%s}\n",
           scale * t_ours[R / 2], scale * best_o, scale * t_plain[R / 2], scale * best_p,
           t_plain[R / 2] / t_ours[R / 2], scale * c_ours[R / 2], scale * c_plain[R / 2],
           same ? "true" : "false");
    sf_sim_free(s);
    sf_mesh_free(m);
    free(v0s); free(key); free(t_ours); free(t_plain); free(c_ours); free(c_plain);
    free(p.i); free(p.j); free(p.k); free(p.l0); free(p.x); free(p.v); free(p.f); free(p.inv_m);
    return 0;
}
