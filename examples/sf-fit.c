/* sf-fit: maximum-likelihood power law (and cut-off) fit of a column of masses.
 * Usage: sf-fit MASSES.csv [--discrete] [--xmin auto|X] [--bootstrap N] [--seed S]
 * MASSES.csv holds one value per line, with an optional header line.
 * Prints one JSON line: tau, tau_err, xmin, n_tail, ks, p_value, tau_cut, m_star. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shellfrag.h"

static int usage(void)
{
    fprintf(stderr, "usage: sf-fit MASSES.csv [--discrete] [--xmin auto|X] [--bootstrap N] "
                    "[--seed S]\n");
    return 2;
}

static int fail(const char *what, int rc)
{
    fprintf(stderr, "sf-fit: %s: %s: %s\n", what, sf_strerror(rc), sf_last_error());
    return 1;
}

/* Read one number per line; a first line that is not a number is a header. */
static double *read_values(const char *path, size_t *n_out)
{
    FILE *f = fopen(path, "r");
    char line[256];
    size_t n = 0, cap = 1024, lineno = 0;
    double *v;
    if (!f) return NULL;
    v = malloc(cap * sizeof *v);
    while (v && fgets(line, sizeof line, f)) {
        char *end;
        double x;
        lineno++;
        x = strtod(line, &end);
        if (end == line) {
            if (lineno == 1) continue; /* header */
            if (line[0] == '\n' || line[0] == '\r') continue;
            fprintf(stderr, "sf-fit: %s:%lu: not a number\n", path, (unsigned long)lineno);
            free(v);
            v = NULL;
            break;
        }
        if (n == cap) {
            double *nv = realloc(v, 2 * cap * sizeof *v);
            if (!nv) {
                free(v);
                v = NULL;
                break;
            }
            v = nv;
            cap *= 2;
        }
        v[n++] = x;
    }
    fclose(f);
    *n_out = n;
    return v;
}

static void json_number(const char *key, double x, int last)
{
    if (x == x && x - x == 0) printf("\"%s\":%.10g%s", key, x, last ? "" : ",");
    else printf("\"%s\":null%s", key, last ? "" : ",");
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    sf_powerlaw_options o;
    sf_powerlaw_fit fit;
    sf_cutoff_fit cut;
    double *x;
    size_t n = 0;
    int i, rc, have_cut;
    char *end;

    rc = SF_POWERLAW_OPTIONS_DEFAULT(&o);
    if (rc) return fail("options", rc);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--discrete") == 0) {
            o.discrete = 1;
        } else if (strcmp(argv[i], "--xmin") == 0 && i + 1 < argc) {
            i++;
            if (strcmp(argv[i], "auto") == 0) o.xmin = 0;
            else {
                o.xmin = strtod(argv[i], &end);
                if (*end || !(o.xmin > 0)) return usage();
            }
        } else if (strcmp(argv[i], "--bootstrap") == 0 && i + 1 < argc) {
            long b = strtol(argv[++i], &end, 10);
            if (*end || b < 0 || b > 1000000) return usage();
            o.n_bootstrap = (uint32_t)b;
        } else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
            o.seed = (uint64_t)strtoull(argv[++i], &end, 10);
            if (*end) return usage();
        } else if (argv[i][0] == '-' || path) {
            return usage();
        } else {
            path = argv[i];
        }
    }
    if (!path) return usage();
    x = read_values(path, &n);
    if (!x) {
        fprintf(stderr, "sf-fit: cannot read %s\n", path);
        return 1;
    }
    memset(&fit, 0, sizeof fit);
    fit.struct_size = sizeof fit;
    rc = sf_stats_fit_powerlaw(x, n, &o, &fit);
    if (rc) {
        free(x);
        return fail("power-law fit", rc);
    }
    memset(&cut, 0, sizeof cut);
    cut.struct_size = sizeof cut;
    /* the cut-off fit may legitimately find no cut-off: report null then */
    have_cut = sf_stats_fit_cutoff(x, n, fit.xmin, &cut) == SF_OK;
    free(x);
    printf("{\"n\":%lu,\"discrete\":%s,", (unsigned long)fit.n, o.discrete ? "true" : "false");
    json_number("tau", fit.tau, 0);
    json_number("tau_err", fit.tau_err, 0);
    json_number("xmin", fit.xmin, 0);
    printf("\"n_tail\":%lu,", (unsigned long)fit.n_tail);
    json_number("ks", fit.ks, 0);
    if (fit.p_value < 0) printf("\"p_value\":null,");
    else json_number("p_value", fit.p_value, 0);
    json_number("tau_cut", have_cut ? cut.tau : 0.0 / 0.0, 0);
    json_number("tau_cut_err", have_cut ? cut.tau_err : 0.0 / 0.0, 0);
    json_number("m_star", have_cut ? cut.m_star : 0.0 / 0.0, 0);
    json_number("m_star_err", have_cut ? cut.m_star_err : 0.0 / 0.0, 1);
    printf("}\n");
    return 0;
}
