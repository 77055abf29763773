/* Two threads against one, interleaved in one process so that all see the same machine
 * (the reference VM's two cores change speed within minutes: runs a minute apart are
 * not comparable). Three simulations of the same network: one thread pinned to core 0,
 * one thread pinned to core 1, two threads; they take turns of STEPS steps, CHUNKS
 * turns each, undamped impact (the LAMMPS comparison's case).
 *
 * usage: sim_threads N STEPS CHUNKS V0
 * One JSON line: ns per spring per step of each (wall time), 2t against the faster
 * one-thread core, the ideal 1 + fast/slow for cores of these speeds, and whether the
 * three end bitwise equal (they must: results do not depend on the thread count). */
#define _GNU_SOURCE
#include <sched.h>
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

/* this (the master) thread on core c, or on both cores (c < 0) */
static void pin(int c)
{
    cpu_set_t set;
    CPU_ZERO(&set);
    if (c >= 0) CPU_SET(c, &set);
    else { CPU_SET(0, &set); CPU_SET(1, &set); }
    (void)sched_setaffinity(0, sizeof set, &set);
}

int main(int argc, char **argv)
{
    if (argc != 5) { fprintf(stderr, "usage: sim_threads N STEPS CHUNKS V0\n"); return 2; }
    const unsigned n = (unsigned)atoi(argv[1]), steps = (unsigned)atoi(argv[2]);
    const int chunks = atoi(argv[3]);
    const double v0 = atof(argv[4]);
    sf_mesh_options mo;
    if (SF_MESH_OPTIONS_DEFAULT(&mo) != SF_OK) return 1;
    mo.n_points = n;
    mo.seed = 1;
    sf_mesh_t *m = NULL;
    if (sf_mesh_create(&m, &mo) != SF_OK) { fprintf(stderr, "%s\n", sf_last_error()); return 1; }
    sf_sim_options o;
    if (SF_SIM_OPTIONS_DEFAULT(&o) != SF_OK) return 1;
    o.v0 = v0;
    o.zeta = 0;
    sf_sim_t *s[3] = {NULL, NULL, NULL};
    for (int k = 0; k < 3; k++) {
        o.threads = k == 2 ? 2 : 1;
        if (sf_sim_create(&s[k], m, &o) != SF_OK) { fprintf(stderr, "%s\n", sf_last_error()); return 1; }
    }
    /* the two-thread team's worker is created now, with both cores allowed */
    pin(-1);
    if (sf_sim_step(s[2], 1) != SF_OK || sf_sim_step(s[0], 1) != SF_OK || sf_sim_step(s[1], 1) != SF_OK)
        return 1;
    double t[3] = {0, 0, 0};
    for (int c = 0; c < chunks; c++)
        for (int k = 0; k < 3; k++) {
            pin(k < 2 ? k : 0); /* two threads: the master on core 0, the worker free */
            const double t0 = now();
            if (sf_sim_step(s[k], steps) != SF_OK) { fprintf(stderr, "%s\n", sf_sim_errmsg(s[k])); return 1; }
            t[k] += now() - t0;
        }
    const size_t nn = sf_sim_n_nodes(s[0]), ne = sf_sim_n_springs(s[0]);
    const int same = memcmp(sf_sim_positions(s[0], NULL), sf_sim_positions(s[1], NULL), 24 * nn) == 0 &&
                     memcmp(sf_sim_positions(s[0], NULL), sf_sim_positions(s[2], NULL), 24 * nn) == 0;
    double ns[3];
    for (int k = 0; k < 3; k++) ns[k] = 1e9 * t[k] / ((double)chunks * steps * (double)ne);
    const double fast = ns[0] < ns[1] ? ns[0] : ns[1], slow = ns[0] < ns[1] ? ns[1] : ns[0];
    printf("{\"nodes\":%zu,\"springs\":%zu,\"broken\":%zu,\"ns_1t_core0\":%.4g,\"ns_1t_core1\":%.4g,"
           "\"ns_2t\":%.4g,\"speedup_2t\":%.3f,\"ideal_2t\":%.3f,\"bitwise_equal\":%s}\n",
           nn, ne, sf_sim_n_broken(s[2]), ns[0], ns[1], ns[2], fast / ns[2], 1 + fast / slow,
           same ? "true" : "false");
    for (int k = 0; k < 3; k++) sf_sim_free(s[k]);
    sf_mesh_free(m);
    return same ? 0 : 1;
}
