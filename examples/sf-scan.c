/*
 * sf-scan: fragment analysis of a scanned image (the experiments' pipeline, paper 2.2).
 * usage: sf-scan IMAGE [--threshold T|otsu] [--invert] [--min-size PX]
 *                [--connectivity 4|8] [--labels OUT.png] [--out DIR]
 * Prints one JSON line; --out DIR writes DIR/fragments.csv (DIR is created if needed).
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "shellfrag.h"

static int usage(void)
{
    fprintf(stderr, "usage: sf-scan IMAGE [--threshold T|otsu] [--invert] [--min-size PX]\n"
                    "               [--connectivity 4|8] [--labels OUT.png] [--out DIR]\n");
    return 2;
}

static int fail(const char *what, int rc)
{
    fprintf(stderr, "sf-scan: %s: %s: %s\n", what, sf_strerror(rc), sf_last_error());
    return 1;
}

/* A number as JSON (null for NaN: an exponent that could not be fitted). */
static void jnum(const char *key, double v, int last)
{
    if (isfinite(v))
        printf("\"%s\":%.6g%s", key, v, last ? "" : ",");
    else
        printf("\"%s\":null%s", key, last ? "" : ",");
}

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (*s == 0 || *end != 0 || v < lo || v > hi) return 0;
    *out = v;
    return 1;
}

int main(int argc, char **argv)
{
    const char *image = NULL, *labels = NULL, *outdir = NULL;
    sf_image_options o;
    int rc = SF_IMAGE_OPTIONS_DEFAULT(&o);
    if (rc) return fail("options", rc);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        long n;
        if (!strcmp(a, "--invert")) {
            o.invert = 1;
        } else if (!strcmp(a, "--threshold") && v) {
            if (!strcmp(v, "otsu"))
                o.threshold = SF_IMAGE_THRESHOLD_OTSU;
            else if (parse_long(v, 0, 65535, &n))
                o.threshold = (int32_t)n;
            else
                return usage();
            i++;
        } else if (!strcmp(a, "--min-size") && v && parse_long(v, 1, 2147483647L, &n)) {
            o.min_size = (uint64_t)n;
            i++;
        } else if (!strcmp(a, "--connectivity") && v && parse_long(v, 4, 8, &n) && (n == 4 || n == 8)) {
            o.connectivity = (uint32_t)n;
            i++;
        } else if (!strcmp(a, "--labels") && v) {
            labels = v;
            o.keep_labels = 1;
            i++;
        } else if (!strcmp(a, "--out") && v) {
            outdir = v;
            i++;
        } else if (a[0] != '-' && !image) {
            image = a;
        } else {
            return usage();
        }
    }
    if (!image) return usage();
    sf_image_scan_t *scan = NULL;
    rc = sf_image_scan_file(&scan, image, &o);
    if (rc) return fail(image, rc);
    sf_image_summary s;
    s.struct_size = sizeof s;
    rc = sf_image_scan_get_summary(scan, &s);
    if (!rc && labels) {
        rc = sf_image_scan_write_labels_png(scan, labels);
        if (rc) fail(labels, rc);
    }
    if (!rc && outdir) {
        char path[4096];
        mkdir(outdir, 0777); /* an existing directory is fine; a real problem shows below */
        snprintf(path, sizeof path, "%s/fragments.csv", outdir);
        rc = sf_image_scan_write_csv(scan, path);
        if (rc) fail(path, rc);
    }
    if (!rc) {
        printf("{\"image\":\"%s\",\"width\":%u,\"height\":%u,\"threshold\":%d,\"connectivity\":%u,"
               "\"fragments\":%llu,\"dust\":%llu,\"border_fragments\":%llu,",
               image, s.width, s.height, s.threshold, s.connectivity,
               (unsigned long long)s.fragments, (unsigned long long)s.dust,
               (unsigned long long)s.border_fragments);
        jnum("mass_fraction", s.mass_fraction, 0);
        jnum("tau", s.tau, 0);
        jnum("tau_err", s.tau_err, 0);
        jnum("alpha", s.alpha, 0);
        jnum("alpha_err", s.alpha_err, 0);
        jnum("beta", s.beta, 0);
        jnum("beta_err", s.beta_err, 0);
        jnum("wall_s", s.wall_s, 1);
        printf("}\n");
    }
    sf_image_scan_free(scan);
    return rc ? 1 : 0;
}
