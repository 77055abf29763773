/* sf-breakup: run the binary break-up model (Fig. 5 of the paper), print one JSON line
 * and optionally write the three plot tables as CSV files into a directory. */
#include <stdio.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

#include "shellfrag.h"

static int usage(void)
{
    fprintf(stderr, "usage: sf-breakup [--p P] [--r R] [--generations G] [--initial N0] "
                    "[--seed S] [--threads T] [--equal-sides] [--fixed-mass] [--stream] "
                    "[--rg-window MIN MAX] [--out DIR]\n");
    return 2;
}

static int fail(const char *what, int rc)
{
    fprintf(stderr, "sf-breakup: %s: %s: %s\n", what, sf_strerror(rc), sf_last_error());
    return 1;
}

static int parse_double(const char *s, double *v)
{
    char *end;
    *v = strtod(s, &end);
    return *s && !*end;
}

/* Write one table as CSV (with a header line) through a temporary file and rename. */
static int write_table(const sf_breakup_t *bk, int32_t which, const char *dir, const char *name,
                       const char *header)
{
    size_t rows = 0;
    int rc = sf_breakup_copy_table(bk, which, NULL, 0, &rows);
    if (rc != SF_OK && rc != SF_ERANGE) return fail("copy table", rc);
    double *t = malloc((rows ? rows : 1) * SF_BREAKUP_TABLE_COLS * sizeof *t);
    if (!t) return fail("copy table", SF_ENOMEM);
    rc = sf_breakup_copy_table(bk, which, t, rows, &rows);
    if (rc) {
        free(t);
        return fail("copy table", rc);
    }
    char path[4096], tmp[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()); /* unique per process */
    FILE *f = fopen(tmp, "w");
    if (!f) {
        free(t);
        fprintf(stderr, "sf-breakup: cannot write %s\n", tmp);
        return 1;
    }
    fprintf(f, "%s\n", header);
    for (size_t r = 0; r < rows; r++) {
        const double *x = t + r * SF_BREAKUP_TABLE_COLS;
        if (x[3] > 0) fprintf(f, "%.10g,%.10g,%.10g,%.0f,%.10g\n", x[0], x[1], x[2], x[3], x[4]);
    }
    free(t);
    if (fclose(f) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "sf-breakup: cannot write %s\n", path);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    sf_breakup_options o;
    int rc = SF_BREAKUP_OPTIONS_DEFAULT(&o);
    if (rc) return fail("options", rc);
    const char *out = NULL;
    for (int k = 1; k < argc; k++) {
        const char *a = argv[k];
        double v = 0;
        int has = k + 1 < argc && parse_double(argv[k + 1], &v);
        if (!strcmp(a, "--stream")) o.mode = SF_BREAKUP_MODE_STREAM;
        else if (!strcmp(a, "--equal-sides")) o.side_rule = SF_BREAKUP_SIDE_EQUAL;
        else if (!strcmp(a, "--fixed-mass")) o.initial_mass = SF_BREAKUP_MASS_FIXED;
        else if (!strcmp(a, "--out") && k + 1 < argc) out = argv[++k];
        else if (!strcmp(a, "--rg-window") && has && k + 2 < argc &&
                 parse_double(argv[k + 2], &o.fit_rg_max)) {
            o.fit_rg_min = v;
            k += 2;
        } else if (!has) return usage();
        else if (!strcmp(a, "--p")) o.p = v, k++;
        else if (!strcmp(a, "--r")) o.aspect_ratio = v, k++;
        else if (!strcmp(a, "--generations") && v >= 0 && v <= 1000) o.generations = (uint32_t)v, k++;
        else if (!strcmp(a, "--initial") && v >= 0 && v <= 1e18) o.n_initial = (uint64_t)v, k++;
        else if (!strcmp(a, "--seed") && v >= 0 && v <= 1e18) o.seed = (uint64_t)v, k++;
        else if (!strcmp(a, "--threads") && v >= 0 && v <= 4096) o.n_threads = (int32_t)v, k++;
        else return usage();
    }
    sf_breakup_t *bk = NULL;
    if ((rc = sf_breakup_create(&bk, &o))) return fail("create", rc);
    if ((rc = sf_breakup_run(bk))) {
        fprintf(stderr, "sf-breakup: run: %s: %s\n", sf_strerror(rc), sf_breakup_errmsg(bk));
        sf_breakup_free(bk);
        return 1;
    }
    sf_breakup_results r;
    r.struct_size = sizeof r;
    if ((rc = sf_breakup_get_results(bk, &r))) {
        sf_breakup_free(bk);
        return fail("results", rc);
    }
    int bad = 0;
    if (out) {
        bad |= write_table(bk, SF_BREAKUP_TABLE_MASS, out, "mass_distribution.csv",
                           "# F(m): m_lo,m_hi,m_center,count,F");
        bad |= write_table(bk, SF_BREAKUP_TABLE_MEAN_MASS, out, "mean_mass_rg.csv",
                           "# <m>(R_g): rg_lo,rg_hi,rg_center,count,mean_mass");
        bad |= write_table(bk, SF_BREAKUP_TABLE_S, out, "shape_factor.csv",
                           "# f(S): s_lo,s_hi,s_center,count,f");
    }
    printf("{\"fragments\":%llu,\"initial\":%llu,\"generations\":%u,\"mode\":\"%s\"",
           (unsigned long long)r.n_fragments, (unsigned long long)r.n_initial, o.generations,
           o.mode == SF_BREAKUP_MODE_STREAM ? "stream" : "full");
    const char *keys[] = {"p", "r", "tau", "tau_err", "tau_theory", "alpha", "alpha_err",
                          "beta_small_s", "beta_large_s", "mass_initial", "mass_final", "wall_s"};
    const double vals[] = {o.p, o.aspect_ratio, r.tau, r.tau_err, r.tau_theory, r.alpha_shape,
                           r.alpha_shape_err, r.beta_small_s, r.beta_large_s, r.mass_initial,
                           r.mass_final, r.wall_seconds};
    for (size_t k = 0; k < sizeof vals / sizeof *vals; k++) {
        if (vals[k] == vals[k] && vals[k] - vals[k] == 0) /* finite; else JSON null */
            printf(",\"%s\":%.10g", keys[k], vals[k]);
        else
            printf(",\"%s\":null", keys[k]);
    }
    printf("}\n");
    sf_breakup_free(bk);
    return bad ? 1 : 0;
}
