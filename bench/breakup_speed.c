/* Speed and memory of sf_breakup: best of `reps` runs, one JSON line.
 * usage: breakup_speed MODE(full|stream) THREADS N0 [G] [P] [R] [REPS] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "shellfrag.h"

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: breakup_speed full|stream THREADS N0 [G] [P] [R] [REPS]\n");
        return 2;
    }
    sf_breakup_options o;
    int rc = SF_BREAKUP_OPTIONS_DEFAULT(&o);
    if (rc) return 1;
    o.mode = strcmp(argv[1], "stream") ? SF_BREAKUP_MODE_FULL : SF_BREAKUP_MODE_STREAM;
    o.n_threads = atoi(argv[2]);
    o.n_initial = strtoull(argv[3], NULL, 10);
    if (argc > 4) o.generations = (uint32_t)atoi(argv[4]);
    if (argc > 5) o.p = atof(argv[5]);
    if (argc > 6) o.aspect_ratio = atof(argv[6]);
    int reps = argc > 7 ? atoi(argv[7]) : 3;
    o.max_memory = (uint64_t)4 << 30;
    double best = 1e300, best_cpu = 1e300, tau = 0;
    unsigned long long n = 0;
    size_t bytes = 0;
    for (int k = 0; k < reps; k++) {
        sf_breakup_t *bk = NULL;
        sf_breakup_results r;
        r.struct_size = sizeof r;
        struct timespec c0, c1;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
        if ((rc = sf_breakup_create(&bk, &o)) || (rc = sf_breakup_run(bk)) ||
            (rc = sf_breakup_get_results(bk, &r))) {
            fprintf(stderr, "breakup_speed: %s: %s\n", sf_strerror(rc), sf_last_error());
            sf_breakup_free(bk);
            return 1;
        }
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
        double cpu = (double)(c1.tv_sec - c0.tv_sec) + 1e-9 * (double)(c1.tv_nsec - c0.tv_nsec);
        if (cpu < best_cpu) best_cpu = cpu;
        if (r.wall_seconds < best) best = r.wall_seconds;
        n = (unsigned long long)r.n_fragments;
        tau = r.tau;
        bytes = sf_breakup_memory_bytes(bk);
        sf_breakup_free(bk);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("{\"impl\":\"libshellfrag\",\"mode\":\"%s\",\"threads\":%d,\"fragments\":%llu,"
           "\"wall_s\":%.4f,\"fragments_per_s\":%.4g,\"cpu_s\":%.4f,\"fragments_per_cpu_s\":%.4g,\"tau\":%.5f,\"handle_bytes\":%zu,"
           "\"handle_bytes_per_fragment\":%.3f,\"peak_rss_mb\":%.1f}\n",
           argv[1], o.n_threads, n, best, (double)n / best, best_cpu, (double)n / best_cpu, tau, bytes, (double)bytes / (double)n,
           (double)ru.ru_maxrss / 1024.0);
    return 0;
}
