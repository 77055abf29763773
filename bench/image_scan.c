/*
 * Our side of bench_image.sh: stream a PGM through sf_image_scan_file (the picture is
 * never held in memory) and report time, fragments and peak RSS as one JSON line.
 * usage: image_scan IMAGE.pgm [THRESHOLD|otsu]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "shellfrag.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: image_scan IMAGE.pgm [THRESHOLD|otsu]\n");
        return 2;
    }
    sf_image_options o;
    int rc = SF_IMAGE_OPTIONS_DEFAULT(&o);
    if (rc) return 1;
    o.threshold = argc > 2 && strcmp(argv[2], "otsu") ? atoi(argv[2]) : SF_IMAGE_THRESHOLD_OTSU;
    o.min_size = 1;
    struct rusage ru0;
    getrusage(RUSAGE_SELF, &ru0);
    double t0 = now();
    sf_image_scan_t *sc = NULL;
    rc = sf_image_scan_file(&sc, argv[1], &o);
    double t1 = now();
    if (rc) {
        fprintf(stderr, "image_scan: %s: %s\n", sf_strerror(rc), sf_last_error());
        return 1;
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    sf_image_summary s = {.struct_size = sizeof s};
    rc = sf_image_scan_get_summary(sc, &s);
    if (rc) return 1;
    size_t n;
    double *m = NULL;
    rc = sf_image_scan_copy_column(sc, SF_IMAGE_COL_MASS, NULL, 0, &n);
    m = malloc((n ? n : 1) * sizeof *m);
    rc = sf_image_scan_copy_column(sc, SF_IMAGE_COL_MASS, m, n, &n);
    double big = 0;
    for (size_t i = 0; i < n; i++) big = m[i] > big ? m[i] : big;
    printf("{\"width\":%u,\"height\":%u,\"fragments\":%llu,\"largest\":%.0f,\"threshold\":%d,"
           "\"wall_s\":%.4f,\"peak_rss_kb\":%ld,\"start_rss_kb\":%ld}\n",
           s.width, s.height, (unsigned long long)s.fragments, big, s.threshold, t1 - t0,
           ru.ru_maxrss, ru0.ru_maxrss);
    free(m);
    sf_image_scan_free(sc);
    return 0;
}
