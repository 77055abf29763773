/* Benchmark of sf_frags and sf_stats: fragments of a 10^6-node triangular lattice with
 * a fraction of broken edges, and the MLE power-law fit with x_min scan of 10^6 values.
 * Usage: stats_bench [side] [n_samples]; prints one JSON line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "shellfrag.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static uint64_t mix(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static double u01(uint64_t k) { return ((double)(mix(k) >> 11) + 0.5) * 0x1.0p-53; }

int main(int argc, char **argv)
{
    size_t side = argc > 1 ? (size_t)atol(argv[1]) : 1000;
    size_t ns = argc > 2 ? (size_t)atol(argv[2]) : 1000000;
    size_t n = side * side, ne = 0;
    double *m = malloc(n * sizeof *m), *x = malloc(3 * n * sizeof *x);
    uint32_t *e = malloc(6 * n * sizeof *e);
    uint8_t *br = malloc(3 * n);
    if (!m || !x || !e || !br) return 1;
    for (size_t j = 0; j < side; j++)
        for (size_t i = 0; i < side; i++) {
            size_t id = j * side + i;
            m[id] = 1.0;
            x[3 * id] = (double)i + 0.5 * (double)j;
            x[3 * id + 1] = 0.8660254037844386 * (double)j;
            x[3 * id + 2] = 0;
            /* triangular lattice: right, up, up-right neighbours */
            if (i + 1 < side) { e[2 * ne] = (uint32_t)id; e[2 * ne + 1] = (uint32_t)(id + 1); ne++; }
            if (j + 1 < side) { e[2 * ne] = (uint32_t)id; e[2 * ne + 1] = (uint32_t)(id + side); ne++; }
            if (i + 1 < side && j + 1 < side) { e[2 * ne] = (uint32_t)(id + 1); e[2 * ne + 1] = (uint32_t)(id + side); ne++; }
        }
    /* 0.7 broken: above the bond-percolation threshold of the triangular lattice
     * (1 - 0.347), so there are many fragments of all sizes */
    for (size_t k = 0; k < ne; k++) br[k] = u01(k) < 0.7;
    sf_frags_t *fr = NULL;
    double t0 = now();
    int rc = sf_frags_create_graph(&fr, n, m, x, NULL, NULL, ne, e, br, NULL, NULL);
    double t_frags = now() - t0;
    if (rc) { fprintf(stderr, "%s: %s\n", sf_strerror(rc), sf_last_error()); return 1; }
    size_t nf = sf_frags_count(fr);
    sf_frags_free(fr);

    double *s = malloc(ns * sizeof *s);
    for (size_t i = 0; i < ns; i++) s[i] = pow(u01(1000000007ULL + i), -1.0 / 0.5);
    sf_powerlaw_options o;
    sf_powerlaw_fit f;
    if (SF_POWERLAW_OPTIONS_DEFAULT(&o)) return 1;
    f.struct_size = sizeof f;
    t0 = now();
    rc = sf_stats_fit_powerlaw(s, ns, &o, &f);
    double t_mle = now() - t0;
    if (rc) { fprintf(stderr, "%s: %s\n", sf_strerror(rc), sf_last_error()); return 1; }
    printf("{\"nodes\":%zu,\"edges\":%zu,\"fragments\":%zu,\"frags_s\":%.4f,\"samples\":%zu,"
           "\"mle_s\":%.4f,\"tau\":%.5f,\"xmin\":%.5g,\"candidates\":%u}\n",
           n, ne, nf, t_frags, ns, t_mle, f.tau, f.xmin, o.max_candidates);
    free(s); free(m); free(x); free(e); free(br);
    return 0;
}
