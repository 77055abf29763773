/* Mesh benchmark driver: on the points of a raw float64 [N][3] file, times the bare
 * Qhull hull (qh_new_qhull "qhull Qt" in-process, as given) and our whole mesh
 * (sf_mesh_create_from_points: validation, Hilbert order, hull, every derived array).
 * Prints one line: "n qhull_s mesh_s bytes_per_node qhull_cpu_s mesh_cpu_s" (best of
 * REPS interleaved runs each; CPU time is less disturbed by other jobs on the machine). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <libqhull_r/qhull_ra.h>

#include "shellfrag.h"

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
static double now(void) { return clock_s(CLOCK_MONOTONIC); }
static double cpu(void) { return clock_s(CLOCK_PROCESS_CPUTIME_ID); }

static double bare_qhull(double *xyz, size_t n, double *cpu_s)
{
    qhT qh_storage;
    qhT *qh = &qh_storage;
    FILE *errf = fopen("/dev/null", "w");
    qh_zero(qh, errf);
    double t0 = now(), c0 = cpu();
    int exitcode = qh_new_qhull(qh, 3, (int)n, xyz, False, "qhull Qt", NULL, errf);
    double t = now() - t0;
    *cpu_s = cpu() - c0;
    int facets = qh->num_facets;
    qh_freeqhull(qh, !qh_ALL);
    int curlong, totlong;
    qh_memfreeshort(qh, &curlong, &totlong);
    fclose(errf);
    if (exitcode || (size_t)facets != 2 * n - 4) {
        fprintf(stderr, "qhull: exit %d, %d facets\n", exitcode, facets);
        exit(1);
    }
    return t;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: mesh_bench POINTS.f64 REPS\n");
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) { perror(argv[1]); return 1; }
    fseek(f, 0, SEEK_END);
    size_t n = (size_t)ftell(f) / (3 * sizeof(double));
    rewind(f);
    double *xyz = malloc(3 * n * sizeof *xyz);
    if (!xyz || fread(xyz, 3 * sizeof(double), n, f) != n) { fprintf(stderr, "read failed\n"); return 1; }
    fclose(f);
    int reps = atoi(argv[2]);
    double tq = 1e300, tm = 1e300, cq = 1e300, cm = 1e300;
    size_t bytes = 0;
    for (int r = 0; r < reps; r++) {
        double c;
        double t = bare_qhull(xyz, n, &c);
        if (t < tq) tq = t;
        if (c < cq) cq = c;
        sf_mesh_t *m = NULL;
        double t0 = now(), c0 = cpu();
        int rc = sf_mesh_create_from_points(&m, xyz, n, NULL);
        t = now() - t0;
        c = cpu() - c0;
        if (c < cm) cm = c;
        if (rc) {
            fprintf(stderr, "sf_mesh_create_from_points: %s: %s\n", sf_strerror(rc), sf_last_error());
            return 1;
        }
        if (t < tm) tm = t;
        bytes = sf_mesh_memory_bytes(m);
        sf_mesh_free(m);
    }
    printf("%zu %.6f %.6f %.1f %.6f %.6f\n", n, tq, tm, (double)bytes / (double)n, cq, cm);
    free(xyz);
    return 0;
}
